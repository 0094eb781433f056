"""The README's layout is true and complete: its chain is the one test_layers enforces, its table names
every module of the package."""

from __future__ import annotations

import re
from pathlib import Path

from test_layers import LAYERS

ROOT = Path(__file__).resolve().parents[1]
CONVENTIONS = LAYERS[: LAYERS.index("model")]


def _layout() -> str:
    text = (ROOT / "README.md").read_text()
    return text.split("\n## Layout\n", 1)[1].split("\n## ", 1)[0]


def test_the_readme_s_layer_chain_is_the_enforced_one():
    chain = _layout().split("\nconventions (", 1)[1].split(".\n", 1)[0]
    conventions, rest = chain.split(")", 1)
    assert re.findall(r"`(\w+)`", conventions) == CONVENTIONS
    assert re.findall(r"`(\w+)`", rest) == LAYERS[len(CONVENTIONS) :]


def test_the_readme_s_table_names_every_module():
    rows = [line for line in _layout().splitlines() if line.startswith("| `scara_cpa_ros/")]
    package = ROOT / "scara_cpa_ros"
    missing = []
    for path in sorted(package.rglob("*.py")):
        if path.name == "__init__.py":
            continue
        part = path.relative_to(package).parts
        if len(part) == 1:
            found = any(f"`{path.name}`" in row or f"`scara_cpa_ros/{path.name}`" in row for row in rows)
        else:
            found = any(row.split("|")[1].strip().startswith(f"`scara_cpa_ros/{part[0]}/") and f"`{path.name}`" in row
                        for row in rows)  # fmt: skip
        if not found:
            missing.append(str(path.relative_to(package)))
    assert missing == []

"""The docs are true: the architecture's layer chain is the one test_layers enforces and its table names every
module of the package; every relative link of the README, docs/ and msg_docs/ resolves, anchors included."""

from __future__ import annotations

import re
from pathlib import Path

from test_layers import LAYERS

ROOT = Path(__file__).resolve().parents[1]
CONVENTIONS = LAYERS[: LAYERS.index("model")]


def _layout() -> str:
    text = (ROOT / "docs" / "architecture.md").read_text()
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


def _anchors(markdown: str) -> set[str]:
    """The anchors of a Markdown file's headings, as GitHub makes them."""
    titles = re.findall(r"^#+ (.+)$", markdown, flags=re.MULTILINE)
    return {re.sub(r"[^\w\- ]", "", t.strip().lower()).replace(" ", "-") for t in titles}


def test_every_relative_link_of_the_docs_resolves():
    pages = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md")),
             *sorted((ROOT / "msg_docs").glob("*.md"))]  # fmt: skip
    broken = []
    for page in pages:
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.DOTALL)
        for target in re.findall(r"\]\(([^)\s]+)\)", text):
            if re.match(r"[a-z]+:", target):
                continue  # http(s), mailto: not ours to check here
            path, _, anchor = target.partition("#")
            linked = (page.parent / path).resolve() if path else page
            if not linked.exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
            elif anchor and linked.suffix == ".md" and anchor not in _anchors(linked.read_text()):
                broken.append(f"{page.relative_to(ROOT)}: {target} (no such heading)")
    assert broken == []


def _options() -> dict[str, set[str]]:
    """Each scara-cpa command (and `bag <tool>`, `registry <tool>`) to its option strings."""
    import argparse

    from scara_cpa_ros.cli.main import build_parser

    def walk(parser: argparse.ArgumentParser, prefix: str, out: dict[str, set[str]]) -> None:
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                for name, sub in action.choices.items():
                    out[f"{prefix}{name}"] = {o for a in sub._actions for o in a.option_strings}
                    walk(sub, f"{prefix}{name} ", out)

    commands: dict[str, set[str]] = {}
    walk(build_parser(), "", commands)
    return commands


def test_every_command_and_option_the_docs_show_exists():
    """Each `scara-cpa ...` line of the README and the guides names a command and options that exist."""
    commands = _options()
    wrong = []
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = page.read_text()
        code = "\n".join(re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.DOTALL) + re.findall(r"`([^`\n]+)`", text))
        for line in re.findall(r"scara-cpa ([a-z][\w-]*(?: [a-z][\w-]*)?)([^`\n|#]*)", code):
            words, rest = line
            name = words if words in commands else words.split()[0]
            if name not in commands:
                wrong.append(f"{page.name}: scara-cpa {words}")
                continue
            for option in re.findall(r"(?<![\w-])(--[a-z][\w-]*)", rest):
                if option not in commands[name] and option != "--help":
                    wrong.append(f"{page.name}: scara-cpa {name} {option}")
    assert wrong == []

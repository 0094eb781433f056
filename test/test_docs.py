"""msg_docs says every node parameter: an outside user writes their launch files from it alone."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
NODES = ["scara_sim", "tracker_sim", "sequencer", "recorder", "identification", "player", "compensator"]


def _declared(node: str) -> set[str]:
    """The parameter names a node declares: keys of its defaults tables and declare_parameter's names."""
    tree = ast.parse((ROOT / "scara_cpa_ros" / "nodes" / f"{node}.py").read_text())
    names = set()
    for item in ast.walk(tree):
        if isinstance(item, ast.Assign) and any(getattr(t, "id", "") in ("DEFAULTS", "defaults") for t in item.targets):
            if isinstance(item.value, ast.Dict):
                names |= {k.value for k in item.value.keys if isinstance(k, ast.Constant)}
        if isinstance(item, ast.AugAssign) and getattr(item.target, "id", "") == "defaults":
            if isinstance(item.value, ast.Dict):
                names |= {k.value for k in item.value.keys if isinstance(k, ast.Constant)}
        if isinstance(item, ast.Call) and getattr(item.func, "attr", "") == "declare_parameter":
            names.add(item.args[0].value)
    return names


@pytest.mark.parametrize("node", NODES)
def test_every_parameter_of_every_node_is_documented(node):
    docs = (ROOT / "msg_docs" / "topics.md").read_text()
    section = docs.split(f"### {node}\n", 1)[1].split("\n### ", 1)[0].split("\n## ", 1)[0]
    declared = _declared(node)
    assert declared, node
    missing = sorted(name for name in declared if f"`{name}`" not in section)
    assert not missing, f"{node}: {missing} not in msg_docs/topics.md's section ### {node}"

"""msg_docs says every node parameter: an outside user writes their launch files from it alone."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest

from scara_cpa_ros.graph.parameters import NODE_PARAMETERS

ROOT = Path(__file__).resolve().parents[1]


def _declared(node: str) -> set[str]:
    """The parameter names a node declares: the fields of its parameter set (a mapping field, scara_sim's true
    geometry and joint errors, is a parameter per model name, documented by name)."""
    fields = dataclasses.fields(NODE_PARAMETERS[node])
    return {f.name for f in fields if f.name not in ("geometry", "joint_errors")}


@pytest.mark.parametrize("node", sorted(NODE_PARAMETERS))
def test_every_parameter_of_every_node_is_documented(node):
    docs = (ROOT / "msg_docs" / "topics.md").read_text()
    section = docs.split(f"### {node}\n", 1)[1].split("\n### ", 1)[0].split("\n## ", 1)[0]
    declared = _declared(node)
    assert declared, node
    missing = sorted(name for name in declared if f"`{name}`" not in section)
    assert not missing, f"{node}: {missing} not in msg_docs/topics.md's section ### {node}"


def test_every_node_declares_its_parameter_set():
    """Each node file reads its parameters through its set, so the two cannot drift apart."""
    for node, parameters in NODE_PARAMETERS.items():
        source = (ROOT / "scara_cpa_ros" / "nodes" / f"{node}.py").read_text()
        assert re.search(rf"self\.declare\(\s*{parameters.__name__}\(", source), node


def test_the_recorder_s_topics_are_documented_as_they_are():
    from scara_cpa_ros.graph.parameters import DEFAULT_TOPICS

    docs = (ROOT / "msg_docs" / "topics.md").read_text()
    row = next(line for line in docs.splitlines() if line.startswith("| `topics` | `/sequencer/plan`"))
    assert re.findall(r"`(/[^`]+)`", row.split(" | ")[1]) == DEFAULT_TOPICS


def test_the_drained_nodes_period_is_documented_as_it_is():
    from scara_cpa_ros.nodes.drained import DRAIN_PERIOD_S

    docs = (ROOT / "msg_docs" / "topics.md").read_text()
    assert f"every {DRAIN_PERIOD_S * 1000:g} ms the recorder takes every message" in " ".join(docs.split())

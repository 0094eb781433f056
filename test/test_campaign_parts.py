"""The campaign command's parts that decide, without a graph: which node is started again, and how."""

from __future__ import annotations

from pathlib import Path

import pytest

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.graph.parameters import SequencerParameters, given_items
from scara_cpa_ros.graph.restarts import MOST_RESTARTS, Restarts


def test_a_node_killed_is_started_again_where_it_can_pick_up():
    restarts = Restarts(Path("logs"), Path("cal.yaml"))
    assert restarts.after("recorder", -9) == {"resume": True}
    assert restarts.after("sequencer", -9) == {"autostart": True}
    assert restarts.after("scara_sim", 1) == {}


def test_a_node_that_refused_its_parameters_or_stops_too_often_is_not_started_again():
    restarts = Restarts(Path("logs"), Path("cal.yaml"))
    with pytest.raises(ScaraCpaError, match=r"node tracker_sim stopped \(exit code 2\) and cannot go on"):
        restarts.after("tracker_sim", 2)
    for _ in range(MOST_RESTARTS):
        restarts.after("scara_sim", -9)
    with pytest.raises(ScaraCpaError, match="killed by signal 9"):
        restarts.after("scara_sim", -9)
    with pytest.raises(ScaraCpaError, match=r"during the pose test: the calibration is kept in cal\.yaml"):
        restarts.after("verifier", -15)


def test_a_node_is_given_only_the_parameters_that_differ_from_its_defaults():
    parameters = SequencerParameters(plan_file="plan.yaml", autostart=False, dwell_s=0.01)
    assert dict(given_items(parameters)) == {"plan_file": "plan.yaml", "autostart": False, "dwell_s": 0.01}

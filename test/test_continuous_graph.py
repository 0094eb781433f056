"""A continuous campaign on the graph, through the user's command: the robot sweeps while the tracker
streams on a clock of its own; the offset and the calibration, live and from the bag alike."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from graph_helpers import assert_calibration_near_truth, run_campaign, run_scara_cpa, wait_for

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.cli.campaign_nodes import simulated_truth
from scara_cpa_ros.config import config_file
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.topics import JOINT_STATES, PLAN, SEQUENCER_SWEEP, TRACKER_STREAM

SEED = 3
OFFSET_MS = 3.7
_IDENTIFIED = re.compile(r"tracker clock offset: identified (-?[\d.]+) ms \(std ([\d.]+) ms\), simulated ([\d.]+) ms")


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    directory = tmp_path_factory.mktemp("continuous")
    run = run_campaign(directory, "swept", "--plan", config_file("paper_continuous_plan.yaml"), "--no-verify", "--seed",
                       SEED, "--tracker-clock-offset-ms", OFFSET_MS)  # fmt: skip
    return {"run": run, "bag": directory / "swept", "calibration": directory / "swept.calibration.yaml"}


@pytest.mark.timeout(300)
def test_the_live_campaign_identifies_the_clock_offset_and_a_calibration_near_the_truth(swept):
    match = _IDENTIFIED.search(swept["run"].stdout)
    assert match, swept["run"].stdout[-2000:]
    identified, std, simulated = (float(v) for v in match.groups())
    assert simulated == OFFSET_MS
    assert abs(identified - OFFSET_MS) <= max(0.1, 3 * std), (identified, std)
    document = yaml.safe_load(swept["calibration"].read_text())
    assert document["time_offset"]["unit"] == "s" and document["fit"]["points"] > 1000
    robot_path = shipped_robot_file(("revolute", "revolute"))
    truth = simulated_truth(read_robot(robot_path), robot_path, np.random.default_rng(SEED))
    plan, _ = read_plan(config_file("paper_continuous_plan.yaml"))
    # The stds count what the thousands of readings of a sweep share (the rest errors of the joints it holds
    # still) beside the tracker's noise: the parameters within 4 of them, as a stopped campaign's.
    assert_calibration_near_truth(document, truth, plan, k=4.0, mean_m=10e-6, max_m=20e-6)
    report = swept["bag"].with_name("swept.report.html").read_text()
    shown = re.search(r"tracker clock offset</td><td>(-?[\d.]+) ms", report)
    assert shown and abs(float(shown.group(1)) - OFFSET_MS) < 0.01 and "continuous sweep 2: joint 2" in report
    assert "Residuals against the joint, out and back (continuous sweeps)" in report


@pytest.mark.timeout(300)
def test_identify_and_export_of_the_bag_give_the_live_calibration(swept, tmp_path, domain):
    live = yaml.safe_load(swept["calibration"].read_text())
    # Every point names its reading's stamp, the continuous ones too (a quarantined one is named by it).
    recorded = read_campaign(swept["bag"])
    assert len(recorded.stamps) == len(recorded.points.sweep)
    run = run_scara_cpa("identify", swept["bag"], "--output", tmp_path / "bag.yaml", domain=domain, timeout=240)
    assert run.returncode == 0, run.stderr
    from_bag = yaml.safe_load((tmp_path / "bag.yaml").read_text())
    assert from_bag["fit"]["points"] == live["fit"]["points"]
    assert from_bag["time_offset"]["value"] == pytest.approx(live["time_offset"]["value"], abs=1e-9)
    run = run_scara_cpa("export", swept["bag"], tmp_path / "points.csv", domain=domain, timeout=240)
    assert run.returncode == 0, run.stderr
    header = Path(tmp_path / "points.csv").read_text().splitlines()[0]
    assert "dq1_" in header and "dq2_" in header, header
    run = run_scara_cpa(
        "identify", tmp_path / "points.csv", "--output", tmp_path / "csv.yaml", domain=domain, timeout=240
    )
    assert run.returncode == 0, run.stderr
    from_csv = yaml.safe_load((tmp_path / "csv.yaml").read_text())
    assert from_csv["time_offset"]["value"] == pytest.approx(live["time_offset"]["value"], abs=1e-7)


@pytest.mark.timeout(300)
def test_a_replay_of_the_bag_into_identification_gives_the_bag_s_calibration(swept, tmp_path, domain, graph):
    replayed = tmp_path / "replayed.calibration.yaml"
    graph.start("identification", {"output": str(replayed)})
    run = run_scara_cpa(
        "replay", swept["bag"], "--rate", "2", "--wait-for-subscribers", "20", "--domain-id", domain,
        "--topics", PLAN, JOINT_STATES, TRACKER_STREAM, SEQUENCER_SWEEP, domain=domain, timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert wait_for(replayed.exists, 30)
    live = yaml.safe_load(swept["calibration"].read_text())
    document = yaml.safe_load(replayed.read_text())
    assert document["fit"]["points"] == live["fit"]["points"]
    assert document["time_offset"]["value"] == pytest.approx(live["time_offset"]["value"], abs=1e-9)
    for name, entry in live["parameters"].items():
        # The same readings and joint states, summed in another order: equal far below their std.
        assert abs(document["parameters"][name]["value"] - entry["value"]) <= 1e-6 * (entry["std"] or 1.0), name

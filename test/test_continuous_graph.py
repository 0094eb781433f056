"""A continuous campaign on the graph, through the user's command: the robot sweeps while the tracker
streams on a clock of its own; the offset and the calibration, live and from the bag alike."""

from __future__ import annotations

import re
import signal
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from graph_helpers import (
    JOINT_ERRORS_OFF,
    ONCE_PLAN,
    assert_calibration_near_truth,
    assert_no_traceback,
    log_text,
    node_pid,
    node_processes,
    probe_node,
    run_campaign,
    run_scara_cpa,
    scara_cpa_process,
    wait_for,
)

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.bag.reader import BagReader
from scara_cpa_ros.cli.campaign_nodes import simulated_truth
from scara_cpa_ros.config import config_file
from scara_cpa_ros.identification.calibration_file import read_calibration_document
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sim.campaign import validation_plan
from scara_cpa_ros.sim.joint_errors import seeded
from scara_cpa_ros.topics import JOINT_STATES, PLAN, SEQUENCER_SWEEP, TRACKER_STREAM

SEED = 3
OFFSET_MS = 3.7
_IDENTIFIED = re.compile(r"tracker clock offset: identified (-?[\d.]+) ms \(std ([\d.]+) ms\), simulated ([\d.]+) ms")


@pytest.fixture(scope="module")
def swept(tmp_path_factory):
    directory = tmp_path_factory.mktemp("continuous")
    run = run_campaign(directory, "swept", "--plan", config_file("paper_continuous_plan.yaml"), "--no-verify", "--seed",
                       SEED, "--tracker-clock-offset-ms", OFFSET_MS, *JOINT_ERRORS_OFF)  # fmt: skip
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
    assert shown and abs(float(shown.group(1)) - OFFSET_MS) < 0.01 and "continuous sweep 13: joint 2" in report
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
        "replay", swept["bag"], "--rate", "1", "--wait-for-subscribers", "20", "--domain-id", domain,
        "--topics", PLAN, JOINT_STATES, TRACKER_STREAM, SEQUENCER_SWEEP, domain=domain, timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert wait_for(replayed.exists, 30)
    live = yaml.safe_load(swept["calibration"].read_text())
    document = yaml.safe_load(replayed.read_text())
    assert document["fit"]["points"] == live["fit"]["points"]
    assert document["time_offset"]["value"] == pytest.approx(live["time_offset"]["value"], abs=1e-9)
    for name, entry in live["parameters"].items():
        # The same readings and joint states, summed in another order: equal far below their std (seen: 2e-6 of
        # it with six sweeps a range; the bound is 1 %).
        assert abs(document["parameters"][name]["value"] - entry["value"]) <= 1e-4 * (entry["std"] or 1.0), name


@pytest.mark.timeout(600)
def test_a_campaign_interrupted_at_any_moment_stops_every_node_and_leaves_a_complete_bag_or_says_there_is_none(
    tmp_path, domain
):
    for after_s, sig in ((1, signal.SIGINT), (3, signal.SIGTERM), (6, signal.SIGINT), (10, signal.SIGTERM)):
        name = f"cut_{after_s}"
        args = ("campaign", "--plan", ONCE_PLAN, "--no-verify", "--bag-directory",
                tmp_path, "--name", name, "--domain-id", domain)  # fmt: skip
        with scara_cpa_process(*args, domain=domain, sigint_ignored=True) as process:
            time.sleep(after_s)
            process.send_signal(sig)
            _, err = process.communicate(timeout=120)
        bag = tmp_path / name
        assert "Traceback" not in err, err
        assert node_processes(domain) == [], after_s
        assert_no_traceback(tmp_path / f"{name}.logs")
        if process.returncode == 0:
            assert (bag / "metadata.yaml").exists(), after_s  # the campaign was over before the signal
            continue
        assert process.returncode == 130, (after_s, err)
        if bag.exists():
            assert f"the bag {bag} is complete" in err, err  # every node stopped, or after it was
            assert PLAN in BagReader(bag).topics  # complete and readable, however little it holds
        else:
            # Stopped after its nodes started, or before (while its robot was drawn, or its modules loaded).
            said = ("every node stopped; no bag was recorded", "interrupted before any node started; no bag was "
                    "recorded", "interrupted while starting: nothing was run, no bag was recorded")  # fmt: skip
            assert any(line in err for line in said), err
            assert "is complete" not in err


@pytest.mark.timeout(300)
def test_the_identification_node_stopped_while_its_identification_fails_says_so_once_and_ends_cleanly(
    tmp_path, domain, graph
):
    from sensor_msgs.msg import JointState, PointCloud2
    from std_msgs.msg import String

    from scara_cpa_ros.nodes.messages import stream_cloud, to_stamp
    from scara_cpa_ros.nodes.qos import LATCHED, STREAMED, TIED
    from scara_cpa_ros.sequencing import Event, SweepEvent, with_campaign_id

    graph.start("identification", {"method": "vector"})
    log = tmp_path / "logs" / "identification.log"
    with probe_node(domain) as probe:
        node = probe.node
        plan = node.create_publisher(String, PLAN, LATCHED)
        events = node.create_publisher(String, SEQUENCER_SWEEP, TIED)
        stream = node.create_publisher(PointCloud2, TRACKER_STREAM, STREAMED)
        states = node.create_publisher(JointState, JOINT_STATES, STREAMED)
        assert probe.spin_until(lambda: stream.get_subscription_count() and states.get_subscription_count(), 60)
        plan.publish(String(data=with_campaign_id(ONCE_PLAN.read_text(), "c")))
        now = node.get_clock().now().nanoseconds
        for sweep, joint in ((1, 1), (2, 2)):
            for event, stamp in ((Event.START, now), (Event.END, now + 1000)):
                events.publish(String(data=SweepEvent("c", sweep, joint, event, stamp).encode()))
        # Readings, but no joint state within a sweep: nothing can be paired, the identification fails.
        stream.publish(stream_cloud(now, np.zeros(3), np.ones((3, 3)), "laser_tracker"))

        def joint_state() -> None:
            state = JointState(name=["joint1", "joint2"], position=[0.0, 0.0])
            state.header.stamp = to_stamp(node.get_clock().now().nanoseconds + 10**10)
            states.publish(state)

        timer = node.create_timer(0.05, joint_state)
        assert probe.spin_until(lambda: "no calibration published" in log_text(log), 60), log_text(log)
        probe.spin(2.0)  # a joint state every 50 ms: none may identify the same points again
        node.destroy_timer(timer)
        for _ in range(50):
            joint_state()  # still coming as the node is stopped: its last drain takes them
        graph.stop()
    assert log_text(log).count("no calibration published") == 1, log_text(log)


@pytest.mark.timeout(400)
def test_a_sequencer_and_an_identification_node_killed_after_the_first_sweep_sweep_only_the_rest(tmp_path, domain):
    import os

    args = ("campaign", "--plan", ONCE_PLAN, "--no-verify", "--bag-directory", tmp_path,
            "--name", "killed", "--domain-id", domain, "--seed", SEED)  # fmt: skip
    out = []
    with scara_cpa_process(*args, domain=domain) as process:
        for line in process.stdout:
            out.append(line)
            if line.startswith("measured 1 of 2") and len([o for o in out if o.startswith("measured 1 of 2")]) == 1:
                for node in ("sequencer", "identification"):
                    os.kill(node_pid(domain, node), signal.SIGKILL)
        process.wait(60)
        err = process.stderr.read()
    text = "".join(out)
    assert process.returncode == 0, text + err
    for node in ("sequencer", "identification"):
        assert f"node {node} stopped (killed by signal 9): started it again" in text
    recorded = read_campaign(tmp_path / "killed")
    starts = [e.sweep for e in recorded.stream._events if e.event.value == "start"]
    # Swept whole before the kill: not again (but as often as the sequencer said it swept it again, a stream
    # stopped early on a loaded machine).
    lines = log_text(tmp_path / "killed.logs" / "sequencer.log").splitlines()
    again = sum("continuous sweep 1 of 2" in line and "sweeping it again" in line for line in lines)
    assert starts.count(1) == 1 + again, starts
    assert "recovered 0 tied points and" in log_text(tmp_path / "killed.logs" / "identification.log")
    live = yaml.safe_load((tmp_path / "killed.calibration.yaml").read_text())
    from_bag = recorded.points
    assert live["fit"]["points"] == len(from_bag)


@pytest.mark.timeout(600)
def test_an_arm_with_joint_errors_on_the_graph_is_identified_live_as_from_its_bag_and_misfit_without(
    tmp_path, scara_cpa
):
    """scara_sim with harmonic-drive errors (--sim-joint-errors): /joint_states the encoders', the target the
    output side's. The identification node fits the errors live (--joint-errors 3) as identify BAG does; the
    geometric fit of the same bag says it leaves structure against both joints. Measured (seed 4, against the
    simulator's own arm, its ripple included): 0.022 mm mean without the terms against 0.0049-0.0055 mm with,
    2u holding 72-89 % of the coordinates with them."""
    seed, plan = 4, Path(__file__).resolve().parent / "data" / "two_speeds_once_plan.yaml"
    run_campaign(tmp_path, "jointed", "--plan", plan, "--no-verify", "--seed", seed, "--sim-joint-errors",
                 "--joint-errors", "3", "--tracker-clock-offset-ms", OFFSET_MS)  # fmt: skip
    bag = tmp_path / "jointed"
    geometric = scara_cpa("identify", bag, "--joint-errors", "none", "--output", tmp_path / "geometric.yaml")
    misfit = [line for line in geometric.err.splitlines() if "leaves structure in the residuals" in line]
    assert [re.search(r"against joint (\d)", line).group(1) for line in misfit] == ["1", "2"], geometric.err
    assert scara_cpa("identify", bag, "--joint-errors", "3", "--output", tmp_path / "from_bag.yaml").code == 0
    live, from_bag = (read_calibration_document(tmp_path / n) for n in ("jointed.calibration.yaml", "from_bag.yaml"))
    assert set(live.model.parameters) == set(from_bag.model.parameters) and "lm2" in live.model.parameters
    for name, std in live.std.items():
        if std:
            assert abs(live.model.parameters.get(name, 0.0) - from_bag.model.parameters.get(name, 0.0)) <= 0.01 * std
    robot_path = shipped_robot_file(("revolute", "revolute"))
    robot = read_robot(robot_path)
    geometry = simulated_truth(robot, robot_path, np.random.default_rng(seed))
    arm = seeded(robot.joint_types, seed, robot.gear_ratios)  # the simulator's: its ripple too
    rng = np.random.default_rng(5)
    q = validation_plan(read_plan(plan)[0], 300, rng).q
    direction = np.sign(rng.uniform(-1.0, 1.0, q.shape))
    true = geometry.target_in_tracker(arm.output(q, direction * [j.lost_motion for j in arm.joints]))
    errors = {}
    for name in ("geometric.yaml", "jointed.calibration.yaml"):
        document = read_calibration_document(tmp_path / name)
        model = document.model
        error = model.target_in_tracker(model.approached(q, direction)) - true
        u = position_std(model, document.covariance, q, direction=direction)
        errors[name] = (float(np.linalg.norm(error, axis=1).mean()), float(np.mean(np.abs(error) <= 2 * u)))
    assert errors["jointed.calibration.yaml"][0] <= 0.3 * errors["geometric.yaml"][0], errors
    # Not the 95 % a stated u owes, at this seed: its lost motions come out 1.3-2.2 of their std short (with the
    # ripple or without it), and 2u held 72-89 % of the coordinates here; seeds 1-3 of the same campaign give
    # lost motions within 1.5 std and 91-100 %. Open in issue 28 (what a sweep's held joints do between its
    # rests, which out and back see at other times, is the first suspect); this bound keeps it from getting worse.
    assert errors["jointed.calibration.yaml"][1] >= 0.7, errors
    for k in (1, 2):
        assert abs(live.model.parameters[f"lm{k}"] - arm.joints[k - 1].lost_motion) <= 4 * live.std[f"lm{k}"]
    report = (tmp_path / "jointed.report.html").read_text()
    assert "Joint errors beyond geometry" in report and "error map" in report

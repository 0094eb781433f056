"""The ROS graph end to end: real nodes as processes, real Fast DDS on loopback, real MCAP bags.

Every test holds a ROS domain of its own, with localhost-only discovery, and ends what it started.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml
from graph_helpers import (
    JOINT_ERRORS_OFF,
    SHORT_PLAN,
    SPARSE_PLAN,
    SPARSE_STOPS,
    TIME_SCALE,
    assert_calibration_near_truth,
    node_processes,
    probe_node,
    read_until,
    read_until_measured,
    ros_environment,
    run_campaign,
    run_scara_cpa,
    scara_cpa_process,
    wait_for,
    wait_for_log,
    wait_for_recorder,
    wait_for_target_in_view,
)
from mcap.reader import make_reader
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.graph import NODES, end_process
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.robot.approach import REVERSAL_RAD
from scara_cpa_ros.sequencing.plan_file import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth
from scara_cpa_ros.sim.repeatability import simulated_repeatability
from scara_cpa_ros.stamps import stamp_ns
from scara_cpa_ros.topics import (
    CALIBRATION_RESULT,
    CALIBRATION_ROBOT_DESCRIPTION,
    DEFAULT_CONTROLLER,
    JOINT_STATES,
    PLAN,
    TRACKER_POINT,
    TRACKER_POINT_COVARIANCE,
    TRACKER_STREAM,
    VERIFICATION_RESULT,
    joint_trajectory_topic,
    stream_points,
    sweep_pose_topic,
    verification_pose_topic,
)
from scara_cpa_ros.verification import iso_positions

SEED = 5
VERIFY_CYCLES = 5
"""A shortened pose test (the standard's 30 cycles take minutes)."""
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope="module")
def live(tmp_path_factory):
    """One full campaign through the user's command: scara-cpa campaign."""
    directory = tmp_path_factory.mktemp("live")
    run = run_campaign(directory, "live", "--seed", SEED, "--time-scale", TIME_SCALE, "--verify-cycles", VERIFY_CYCLES,
                       *JOINT_ERRORS_OFF)  # fmt: skip
    return {"run": run, "bag": directory / "live", "calibration": directory / "live.calibration.yaml"}


def _bag_messages(bag: Path, topic: str):
    with Reader(bag) as reader:
        connections = [c for c in reader.connections if c.topic == topic]
        return [
            (timestamp, TYPESTORE.deserialize_cdr(raw, connection.msgtype))
            for connection, timestamp, raw in reader.messages(connections=connections)
        ]


def _stamp(message) -> int:
    return stamp_ns(message.header.stamp)


@pytest.mark.timeout(300)
def test_campaign_measures_every_planned_stop_exactly_once(live):
    plan = paper_plan()
    poses = [m for k in (1, 2) for _, m in _bag_messages(live["bag"], sweep_pose_topic(k))]
    poses.sort(key=_stamp)
    assert len(poses) == len(plan)
    assert len({_stamp(p) for p in poses}) == len(plan)
    np.testing.assert_allclose(np.array([p.position for p in poses]), plan.q, atol=1e-12)
    readings = {_stamp(m) for _, m in _bag_messages(live["bag"], TRACKER_POINT)}
    assert {_stamp(p) for p in poses} <= readings
    assert "calibration (method vector, 56 points)" in live["run"].stdout
    # Each tie says each joint's direction of approach: within a sweep, the swept joint's is not known, as its
    # overshoot (0.3 % of its 5-deg step) took its lost motion back by 0.35 mrad, beyond REVERSAL_RAD.
    approach = np.array([p.velocity for p in poses])
    assert set(approach.ravel()) <= {-1.0, 0.0, 1.0}
    for k in range(1, len(plan)):
        joint = plan.sweep[k] - 1
        step = abs(plan.q[k, joint] - plan.q[k - 1, joint])
        if plan.sweep[k] == plan.sweep[k - 1] and step > 0:
            assert 0.003 * step > REVERSAL_RAD and approach[k, joint] == 0.0, k
    recorded = read_campaign(live["bag"]).points.approach  # None where none is known: every side 0
    np.testing.assert_array_equal(np.zeros_like(approach) if recorded is None else recorded, approach)


@pytest.mark.timeout(300)
def test_bag_reads_back_with_rosbags_and_mcap(live):
    bag = live["bag"]
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert metadata["version"] == 9 and metadata["storage_identifier"] == "mcap"
    expected = {t["topic_metadata"]["name"]: t["message_count"] for t in metadata["topics_with_message_count"]}
    with Reader(bag) as reader:
        decoded = {}
        for connection, _, raw in reader.messages():
            TYPESTORE.deserialize_cdr(raw, connection.msgtype)
            decoded[connection.topic] = decoded.get(connection.topic, 0) + 1
        for connection in reader.connections:
            assert connection.digest == TYPESTORE.hash_rihs01(connection.msgtype)
    assert decoded == expected
    with (bag / "live.mcap").open("rb") as stream:
        reader = make_reader(stream)
        schemas = {s.name: s for s in reader.get_summary().schemas.values()}
        counted = {}
        for _, channel, _ in reader.iter_messages():
            counted[channel.topic] = counted.get(channel.topic, 0) + 1
    assert counted == expected
    assert schemas["geometry_msgs/msg/PointStamped"].encoding == "ros2msg"
    assert b"MSG: std_msgs/Header" in schemas["geometry_msgs/msg/PointStamped"].data
    assert expected[PLAN] == 1 and expected[CALIBRATION_RESULT] == 1
    assert expected[JOINT_STATES] > 100
    # Every reading the tracker says it published is in the bag.
    last_status = _bag_messages(bag, "/laser_tracker/status")[-1][1].status[0]
    published = int({kv.key: kv.value for kv in last_status.values}["readings"])
    assert expected[TRACKER_POINT] == published >= 56


@pytest.mark.timeout(300)
def test_the_campaign_commands_trajectories_and_publishes_the_calibrated_urdf(live, tmp_path):
    import yourdfpy

    trajectories = _bag_messages(live["bag"], joint_trajectory_topic(DEFAULT_CONTROLLER))
    assert len(trajectories) >= len(paper_plan())
    for _, trajectory in trajectories:
        (point,) = trajectory.points
        assert list(trajectory.joint_names) == ["joint1", "joint2"] and list(point.velocities) == [0.0, 0.0]
        assert point.time_from_start.sec * 1e9 + point.time_from_start.nanosec >= 0.05e9
    ((_, description),) = _bag_messages(live["bag"], CALIBRATION_ROBOT_DESCRIPTION)
    (tmp_path / "robot.urdf").write_text(description.data)
    urdf = yourdfpy.URDF.load(str(tmp_path / "robot.urdf"), load_meshes=False, build_scene_graph=True)
    model = decode_calibration(yaml.safe_load(live["calibration"].read_text()), str(live["calibration"])).model
    for q in np.deg2rad([[10.0, -40.0], [75.0, 20.0]]):
        urdf.update_cfg({"joint1": q[0], "joint2": q[1]})
        p_tracker_target = urdf.get_transform(frame_to="target", frame_from="laser_tracker")[:3, 3]
        np.testing.assert_allclose(p_tracker_target, model.target_in_tracker(q[None])[0], atol=1e-11)


@pytest.mark.timeout(300)
def test_identified_model_is_within_the_noise_of_the_truth(live):
    document = yaml.safe_load(live["calibration"].read_text())
    truth = defective(paper_truth(), np.random.default_rng(SEED))
    assert_calibration_near_truth(document, truth, paper_plan(), k=4.0, mean_m=10e-6, max_m=30e-6)


@pytest.mark.timeout(300)
def test_identify_bag_and_export_give_the_live_result(live, tmp_path, domain):
    live_document = yaml.safe_load(live["calibration"].read_text())
    run = run_scara_cpa("identify", live["bag"], "--json", domain=domain, timeout=60)
    assert run.returncode == 0, run.stderr
    from_bag = json.loads(run.stdout)
    for name, entry in live_document["parameters"].items():
        assert from_bag["parameters"][name]["value"] == entry["value"]
    csv = tmp_path / "points.csv"
    run = run_scara_cpa("export", live["bag"], csv, domain=domain, timeout=60)
    assert run.returncode == 0, run.stderr
    run = run_scara_cpa("identify", csv, "--json", domain=domain, timeout=60)
    from_csv = json.loads(run.stdout)
    for name, entry in live_document["parameters"].items():
        # The CSV keeps 1e-6 mm and 1e-6 deg: the same model to far below the noise.
        assert abs(from_csv["parameters"][name]["value"] - entry["value"]) < 1e-3 * (entry["std"] or 1.0), name


@pytest.mark.timeout(300)
def test_replay_into_identification_equals_live_and_latches_for_late_subscribers(live, tmp_path, domain, graph):
    from std_msgs.msg import String

    from scara_cpa_ros.nodes.qos import LATCHED

    replayed = tmp_path / "replayed.calibration.yaml"
    graph.start("identification", {"output": str(replayed)})
    # The readings' stated covariances too: they weight the fit (msg_docs/topics.md).
    topics = [PLAN, TRACKER_POINT, TRACKER_POINT_COVARIANCE, sweep_pose_topic(1), sweep_pose_topic(2)]
    run = run_scara_cpa(
        "replay", live["bag"], "--rate", "5", "--wait-for-subscribers", "20", "--domain-id", domain,
        "--topics", *topics, domain=domain, timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    assert wait_for(replayed.exists, 30)
    live_document = yaml.safe_load(live["calibration"].read_text())
    document = yaml.safe_load(replayed.read_text())
    for name, entry in live_document["parameters"].items():
        assert document["parameters"][name]["value"] == entry["value"], name
    # A subscriber that starts now, after the result was published, still gets it.
    received = []
    with probe_node(domain, "late_subscriber") as probe:
        on_result = lambda m: received.append(json.loads(m.data))  # noqa: E731
        probe.node.create_subscription(String, CALIBRATION_RESULT, on_result, LATCHED)
        assert probe.spin_until(lambda: bool(received), 20)
    assert received[0]["parameters"]["a1"]["value"] == live_document["parameters"]["a1"]["value"]


@pytest.mark.timeout(300)
def test_the_sequencer_never_measures_a_moving_robot(tmp_path, graph):
    """A slowly settling robot and no dwell at all: only the speed guard stands between the
    sequencer and a measurement on a moving robot."""
    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(SHORT_PLAN)
    threshold = 2e-3
    recorded = [JOINT_STATES, TRACKER_POINT, sweep_pose_topic(1)]
    graph.start("recorder", {"bag_directory": str(tmp_path), "bag_name": "guard", "topics": recorded})
    graph.start("scara_sim", {"settle_ratio": 0.05, "settle_time_constant_s": 0.4, "settle_frequency_hz": 3.0})
    graph.start("tracker_sim", {"beam_break_probability": 0.0})
    wait_for_recorder(tmp_path / "logs", [JOINT_STATES, TRACKER_POINT])
    parameters = {"plan_file": str(plan_file), "dwell_s": 0.0, "speed_threshold_rad_s": threshold}
    sequencer = graph.start("sequencer", parameters)
    log = tmp_path / "logs" / "sequencer.log"
    assert wait_for_log(log, "campaign complete", 120), log.read_text()
    graph.stop_node(sequencer)
    graph.stop()
    states = _bag_messages(tmp_path / "guard", JOINT_STATES)
    stamps = np.array([_stamp(m) for _, m in states])
    speeds = np.array([np.max(np.abs(m.velocity)) for _, m in states])
    poses = _bag_messages(tmp_path / "guard", sweep_pose_topic(1))
    assert len(poses) == 5
    moving_after_arrival = 0
    for _, pose in poses:
        t = _stamp(pose)
        # The joint states on both sides of the reading: below the threshold (the guard held).
        before, after = np.flatnonzero(stamps <= t)[-1], np.flatnonzero(stamps > t)[0]
        assert speeds[before] < threshold and speeds[after] < threshold
        # Within the second before, the robot was still oscillating above it: luck would have failed.
        recent = (stamps <= t) & (stamps > t - 1_000_000_000)
        moving_after_arrival += speeds[recent].max() > threshold
    assert moving_after_arrival == len(poses)


@pytest.mark.timeout(300)
def test_a_killed_recorder_leaves_a_bag_that_recovers(tmp_path, domain, graph):
    import time

    recorder = graph.start("recorder", {"bag_directory": str(tmp_path), "bag_name": "killed"})
    graph.start("scara_sim", {"time_scale": TIME_SCALE})
    graph.start("tracker_sim")
    wait_for_recorder(tmp_path / "logs", [JOINT_STATES, TRACKER_POINT])
    graph.start("sequencer")
    log = tmp_path / "logs" / "sequencer.log"
    assert wait_for_log(log, " measured", 120, count=15)
    recorder.process.send_signal(signal.SIGKILL)
    killed_at = time.time_ns()
    recorder.process.wait(10)
    graph.stop()
    bag = tmp_path / "killed"
    assert not (bag / "metadata.yaml").exists()
    run = run_scara_cpa("bag", "recover", bag, domain=domain, timeout=60)
    assert run.returncode == 0, run.stderr
    with Reader(bag) as reader:
        last = max(timestamp for _, timestamp, _ in reader.messages())
        poses = sum(c.msgcount for c in reader.connections if c.topic.startswith("/calibration/sweep_"))
    lost_s = (killed_at - last) / 1e9
    print(f"recorder SIGKILLed: the recovered bag ends {lost_s:.3f} s before the kill, {poses} tied poses")
    assert lost_s < 1.0
    # Every stop the sequencer measured more than a second before the kill is in the bag.
    measured_at = [
        float(line.split("]")[1].strip(" [")) for line in log.read_text().splitlines() if " measured" in line
    ]
    assert poses >= sum(t < killed_at / 1e9 - 1.0 for t in measured_at) >= 5
    campaign = read_campaign(bag)
    assert len(campaign.points) == poses


@pytest.mark.timeout(300)
@pytest.mark.parametrize("sigint_ignored", [False, True], ids=["from a terminal", "from a script"])
def test_ctrl_c_stops_every_node_and_leaves_a_complete_bag(tmp_path, domain, sigint_ignored):
    args = ("campaign", "--bag-directory", tmp_path, "--name", "interrupted", "--domain-id", domain, "--no-verify")
    with scara_cpa_process(*args, domain=domain, sigint_ignored=sigint_ignored) as process:
        read_until_measured(process, 5)
        assert len(node_processes(domain)) == 5
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert "interrupted: stopping every node" in err and "Traceback" not in err
    assert f"every node stopped; the bag {tmp_path / 'interrupted'} is complete" in err
    assert node_processes(domain) == []
    with Reader(tmp_path / "interrupted") as reader:
        assert reader.message_count > 0
        poses = sum(c.msgcount for c in reader.connections if c.topic.startswith("/calibration/sweep_"))
    assert poses >= 5


@pytest.mark.timeout(300)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_recording_recorder_stopped_by_a_signal_completes_its_bag(sig, tmp_path, graph):
    """A node ends on Ctrl-C or SIGTERM in its own thread: rclpy's handlers shut the context down from another,
    which raced the close (2 of 25 recorders stopped under load died of SIGSEGV, the bag without metadata)."""
    recorder = graph.start("recorder", {"bag_directory": str(tmp_path), "bag_name": "b", "topics": ["/joint_states"]})
    graph.start("scara_sim", {"time_scale": TIME_SCALE})
    wait_for_recorder(tmp_path / "logs", ["/joint_states"])
    time.sleep(0.5)
    recorder.process.send_signal(sig)
    assert recorder.process.wait(60) == 0
    assert (tmp_path / "b" / "metadata.yaml").exists()
    assert wait_for_log(tmp_path / "logs" / "recorder.log", "recorder: bag closed", 10)


# A stop signal while a node's modules import, where Python lets it out: in one of importlib's callbacks (a
# weakref's: an exception raised there is printed as 'ignored', with its traceback, and the import goes on).
_INTERRUPTED_NODE_IMPORT = """
import os, sys, time, types, weakref
import scara_cpa_ros.nodes.start as start

def import_module(name):
    class Lock: pass
    lock = Lock()
    def released(_ref):
        for sig in SIGNALS:
            os.kill(os.getpid(), sig)
        time.sleep(0.2)
    ref = weakref.ref(lock, released)
    del lock
    time.sleep(0.2)
    return types.SimpleNamespace(main=lambda: 0)

start.importlib = types.SimpleNamespace(import_module=import_module)
sys.argv[1:] = ["sequencer"]
raise SystemExit(start.main())
"""


@pytest.mark.timeout(120)
@pytest.mark.parametrize(
    "signals, code",
    [(["SIGINT"], 130), (["SIGTERM"], 143), (["SIGINT", "SIGTERM"], 130)],
    ids=["SIGINT", "SIGTERM", "two"],
)
def test_a_signal_while_a_node_s_modules_import_ends_it_quietly_once_they_have(signals, code, tmp_path):
    numbers = [int(getattr(signal, name)) for name in signals]
    (tmp_path / "interrupted_node.py").write_text(f"SIGNALS = {numbers}\n{_INTERRUPTED_NODE_IMPORT}")
    run = subprocess.run([sys.executable, "-m", "interrupted_node"], capture_output=True, text=True, timeout=60,
                         cwd=tmp_path)  # fmt: skip
    assert (run.returncode, run.stderr) == (code, "")


def test_a_node_with_a_bad_parameter_says_so_in_one_line(domain):
    run = subprocess.run(
        [sys.executable, "-m", "scara_cpa_ros.nodes.scara_sim", "--ros-args", "-p", "time_scale:=-1.0"],
        env=ros_environment(domain), capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        "scara_sim: error: parameter time_scale is -1.0, outside its range 0.001 to 1000; see msg_docs/topics.md for "
        "its parameters"
    ]


@pytest.mark.timeout(300)
def test_the_documented_subscriber_receives_the_calibration(tmp_path, domain, graph):
    docs = (Path(__file__).resolve().parents[1] / "msg_docs" / "topics.md").read_text()
    snippet = docs.split("```python\n", 1)[1].split("```", 1)[0]
    (tmp_path / "listener.py").write_text(snippet)
    bag = Path(__file__).resolve().parents[1] / "bags" / "paper_appendix_a"
    listener = None
    try:
        graph.start("identification", {"bag": str(bag), "method": "cpa"})
        listener = subprocess.Popen(
            [sys.executable, str(tmp_path / "listener.py")], env=ros_environment(domain),
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, stdin=subprocess.DEVNULL,
        )  # fmt: skip
        lines = []
        for line in listener.stdout:
            lines.append(line)
            if "a2 = " in line:
                break
        assert any("a1 = 0.3250" in line and "unit" not in line and " m (std" in line for line in lines), lines
    finally:
        if listener is not None:
            end_process(listener)


@pytest.mark.timeout(300)
def test_launch_runs_the_graph_until_ctrl_c(tmp_path, domain):
    plan = tmp_path / "plan.yaml"
    plan.write_text(SPARSE_PLAN)
    args = (
        "launch",
        "--plan",
        plan,
        "--bag-directory",
        tmp_path,
        "--name",
        "launched",
        "--domain-id",
        domain,
        "--time-scale",
        TIME_SCALE,
        "--no-verify",
    )
    with scara_cpa_process(*args, domain=domain) as process:
        read_until(process, "calibration published on /calibration/result")
        assert (tmp_path / "launched.calibration.yaml").exists()
        assert len(node_processes(domain)) == 5
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=60)
    assert process.returncode == 0 and "every node stopped" in err and "Traceback" not in err
    assert node_processes(domain) == []
    assert read_campaign(tmp_path / "launched").points.sweep.size == SPARSE_STOPS


@pytest.mark.timeout(300)
@pytest.mark.parametrize("name", ["paper_appendix_a", "paper_plan_campaign"])
def test_committed_bags_replay_into_identification(name, tmp_path, domain, graph):
    bag = Path(__file__).resolve().parents[1] / "bags" / name
    output = tmp_path / "replayed.yaml"
    graph.start("identification", {"output": str(output), "method": "cpa"})
    topics = [PLAN, TRACKER_POINT, sweep_pose_topic(1), sweep_pose_topic(2)]
    run = run_scara_cpa(
        "replay", bag, "--rate", "50", "--wait-for-subscribers", "20", "--domain-id", domain, "--topics", *topics,
        domain=domain, timeout=120,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    # The identification node subscribes to every topic at start: the replay did not wait its 20 s.
    assert "4 subscribers matched after" in run.stderr, run.stderr
    assert wait_for(output.exists, 30)
    graph.stop()
    offline = run_scara_cpa("identify", bag, "--method", "cpa", "--json", domain=domain, timeout=60)
    expected = json.loads(offline.stdout)["parameters"]
    replayed = yaml.safe_load(output.read_text())["parameters"]
    assert {k: v["value"] for k, v in replayed.items()} == {k: v["value"] for k, v in expected.items()}


@pytest.mark.timeout(300)
def test_the_sequencer_status_names_its_state_at_every_event(tmp_path, domain, graph):
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    from std_srvs.srv import Trigger

    from scara_cpa_ros.topics import SCARA_STATUS, SEQUENCER_START, SEQUENCER_STATUS

    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(SHORT_PLAN)
    graph.start("scara_sim", {"time_scale": TIME_SCALE})
    graph.start("tracker_sim", {"beam_break_probability": 0.0})
    statuses, robot_statuses = [], []
    every = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    with probe_node(domain, "status_client") as probe:
        probe.node.create_subscription(DiagnosticArray, SEQUENCER_STATUS, lambda m: statuses.extend(m.status), every)
        probe.node.create_subscription(DiagnosticArray, SCARA_STATUS, lambda m: robot_statuses.extend(m.status), 100)
        # The robot's status is not latched: heard only once the probe has discovered scara_sim (under load,
        # later than the sequencer's first moves).
        assert probe.spin_until(lambda: probe.node.count_publishers(SCARA_STATUS) > 0, 60)
        probe.spin(0.5)
        graph.start("sequencer", {"plan_file": str(plan_file), "autostart": False})
        # Matched once its latched status is in: only then started, so that no status is missed.
        assert probe.spin_until(lambda: bool(statuses), 60)
        start = probe.node.create_client(Trigger, SEQUENCER_START)
        assert probe.spin_until(start.service_is_ready, 30)
        # Asked again where its response was lost (ProbeNode.call): a started sequencer answers alike.
        answer = probe.call(start, Trigger.Request())
        assert answer is not None and answer.success
        done = lambda: any(kv.key == "state" and kv.value == "done" for s in statuses for kv in s.values)  # noqa: E731
        assert probe.spin_until(done, 120), [s.message for s in statuses]
    states = []
    for status in statuses:
        values = {kv.key: kv.value for kv in status.values}
        assert set(values) == {"state", "stop", "stops", "lost_readings", "eta_s"}
        assert status.message.startswith(values["state"] + ": "), (status.message, values)
        states.append(values["state"])
    changes = [s for i, s in enumerate(states) if i == 0 or s != states[i - 1]]
    # Every stop shows each of its states once at least: one status per change of state.
    assert changes.count("measuring") >= 5 and changes.count("reading") >= 5 and changes.count("moving") >= 5
    assert changes[-1] == "done"
    # The sequencer times each move at the joint limits: the robot follows every one without a warning.
    assert len(robot_statuses) >= 5 and all(r.level == DiagnosticStatus.OK for r in robot_statuses), robot_statuses


@pytest.mark.timeout(300)
def test_every_calibration_status_carries_the_documented_values(domain, graph):
    from diagnostic_msgs.msg import DiagnosticArray

    from scara_cpa_ros.nodes.qos import LATCHED
    from scara_cpa_ros.topics import CALIBRATION_STATUS

    bag = Path(__file__).resolve().parents[1] / "bags" / "paper_appendix_a"
    graph.start("identification", {"bag": str(bag), "method": "cpa"})
    statuses = []
    with probe_node(domain, "late_status_client") as probe:
        # A late subscriber: the latched status first, then the periodic ones (every second).
        probe.node.create_subscription(
            DiagnosticArray, CALIBRATION_STATUS, lambda m: statuses.extend(m.status), LATCHED
        )
        assert probe.spin_until(lambda: len(statuses) >= 3, 30)
    for status in statuses:
        values = {kv.key: kv.value for kv in status.values}
        assert set(values) == {"method", "state", "points", "stops", "quarantined", "readings_received",
                               "mean_residual_mm", "max_residual_mm", "joint_states_received"}, values  # fmt: skip
        # The paper's real arm leaves structure against each joint (test_lack_of_fit): a WARN each, then calibrated.
        assert status.message == "calibrated from 56 points" or "leaves structure in the residuals" in status.message
        assert values["points"] == "56" and values["quarantined"] == "0"
        assert 0.0 < float(values["mean_residual_mm"]) < float(values["max_residual_mm"]) < 0.2


@pytest.mark.parametrize(
    ("node", "parameter"),
    [
        ("sequencer", "dwell_s:=-1.0"),
        ("sequencer", "measure_retries:=-2"),
        ("tracker_sim", "beam_break_probability:=1.5"),
        ("scara_sim", "settle_ratio:=2.0"),
        ("recorder", "discovery_period_s:=0.0"),
        ("player", "rate:=0.0"),
        ("verifier", "cycles:=1"),
    ],
)
def test_an_out_of_range_parameter_stops_the_node_in_one_line(node, parameter, domain, tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", f"scara_cpa_ros.nodes.{node}", "--ros-args", "-p", parameter,
         "-p", f"bag_directory:={tmp_path}", "-p", "bag:=none"] if node in ("recorder", "player") else
        [sys.executable, "-m", f"scara_cpa_ros.nodes.{node}", "--ros-args", "-p", parameter],
        env=ros_environment(domain), capture_output=True, text=True, timeout=60, cwd=tmp_path,
    )  # fmt: skip
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1, run.stderr
    assert lines[0].startswith(f"{node}: error: ") and parameter.split(":=")[0] in lines[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("node", NODES)
def test_a_parameter_the_node_does_not_declare_stops_it_in_one_line(node, domain, tmp_path):
    """rclpy would ignore it: a misspelt key of a launch file would go unnoticed."""
    run = subprocess.run(
        [sys.executable, "-m", f"scara_cpa_ros.nodes.{node}", "--ros-args", "-p", "no_such_parameter:=1"],
        env=ros_environment(domain), capture_output=True, text=True, timeout=60, cwd=tmp_path,
    )  # fmt: skip
    lines = run.stderr.strip().splitlines()
    assert run.returncode == 2 and len(lines) == 1, run.stderr
    assert lines[0].startswith(f"{node}: error: parameter no_such_parameter is not one of this node's"), lines
    assert list(tmp_path.iterdir()) == []


@pytest.mark.timeout(120)
def test_the_sequencer_s_campaign_id_parameter_is_the_id_its_plan_carries(tmp_path, domain, graph):
    from rcl_interfaces.srv import GetParameters
    from std_msgs.msg import String

    from scara_cpa_ros.nodes.qos import LATCHED
    from scara_cpa_ros.sequencing import campaign_id_of

    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(SHORT_PLAN)
    graph.start("sequencer", {"plan_file": str(plan_file), "autostart": False})
    plans = []
    with probe_node(domain) as probe:
        probe.node.create_subscription(String, PLAN, lambda m: plans.append(m.data), LATCHED)
        client = probe.node.create_client(GetParameters, "/sequencer/get_parameters")
        assert probe.spin_until(lambda: plans and client.service_is_ready(), 60)
        response = probe.call(client, GetParameters.Request(names=["campaign_id"]))
    assert response is not None
    given = response.values[0].string_value
    assert given and given == campaign_id_of(plans[0])


@pytest.mark.timeout(300)
def test_the_pose_test_shows_the_compensated_robot_accurate_to_its_repeatability(live):
    """The shortened ISO 9283 pose test of the campaign: AP after compensation at the repeatability and
    tracker floor, five times better or more than before; RP the simulator's, before and after."""
    document = json.loads((live["bag"].parent / "live.verification.json").read_text())
    assert document["standard"] == "ISO 9283:1998" and document["cycles"] == VERIFY_CYCLES
    assert document["plane"] == "xy" and [p["name"] for p in document["positions"]] == ["P1", "P2", "P3", "P4", "P5"]
    truth = defective(paper_truth(), np.random.default_rng(SEED))
    q = iso_positions(read_robot(shipped_robot_file(("revolute", "revolute")))).q
    expected = simulated_repeatability(truth, q, VERIFY_CYCLES, True, np.random.default_rng(0), trials=40000) * 1e3
    # RP of few cycles spreads widely. A new test's figure falls outside the range of N simulated ones with a
    # chance of 2/(N+1): the twelve checks below fail a correct run once in some 1700 (the 0.05-99.95 % quantiles
    # of 4000 trials failed one run in 50 or 100).
    low, high = expected.min(axis=0), expected.max(axis=0)
    mean_low, mean_high = expected.mean(axis=1).min(), expected.mean(axis=1).max()
    print("\nposition  AP before  AP after (mm)   RP before  RP after  expected RP range (mm)")
    for k, entry in enumerate(document["positions"]):
        before, after = entry["before"], entry["after"]
        print(f"{entry['name']:<9} {before['ap_mm']:9.4f} {after['ap_mm']:9.4f}       {before['rp_mm']:9.4f} "
              f"{after['rp_mm']:9.4f}  {low[k]:.4f}-{high[k]:.4f}")  # fmt: skip
        assert len(entry["commanded_base_m"]) == 3
        assert after["ap_mm"] <= 0.03 and before["ap_mm"] >= 5 * after["ap_mm"]
        for figures in (before, after):
            assert low[k] <= figures["rp_mm"] <= high[k]
            assert figures["overshoot_mm"] >= 0 and figures["stabilization_time_s"] >= 0
            assert len(figures["attained_base_m"]) == VERIFY_CYCLES
    for reported in ("before", "after"):
        mean_rp = np.mean([entry[reported]["rp_mm"] for entry in document["positions"]])
        print(f"mean RP {reported}: {mean_rp:.4f} mm, expected {mean_low:.4f}-{mean_high:.4f} mm")
        assert mean_low <= mean_rp <= mean_high
    assert "ISO 9283:1998 pose test, 5 cycles" in live["run"].stdout
    assert "the simulator's repeatability through the tracker's noise gives RP" in live["run"].stdout
    stops = 1 + 5 * VERIFY_CYCLES
    for name in ("nominal", "compensated"):
        poses = _bag_messages(live["bag"], verification_pose_topic(name))
        assert len(poses) == stops
        readings = {_stamp(m) for _, m in _bag_messages(live["bag"], TRACKER_POINT)}
        assert {_stamp(m) for _, m in poses} <= readings
    assert len(_bag_messages(live["bag"], VERIFICATION_RESULT)) == 1
    batches = _bag_messages(live["bag"], TRACKER_STREAM)
    assert batches and all(b.fields[3].name == "t" and b.point_step == 32 for _, b in batches[:10])


@pytest.mark.timeout(120)
def test_the_tracker_streams_1_khz_batches_only_in_continuous_mode(domain, graph):
    """As an outside client reads msg_docs: SetBool on /laser_tracker/continuous, PointCloud2 batches of
    float64 x, y, z, t on /laser_tracker/stream."""
    from sensor_msgs.msg import PointCloud2
    from std_srvs.srv import SetBool

    graph.start("scara_sim")
    graph.start("tracker_sim")
    batches = []
    with probe_node(domain) as probe:
        probe.node.create_subscription(PointCloud2, TRACKER_STREAM, batches.append, 100)
        client = probe.node.create_client(SetBool, "/laser_tracker/continuous")
        assert probe.spin_until(client.service_is_ready, 30)

        def ask(on: bool) -> str:
            response = probe.call(client, SetBool.Request(data=on))
            assert response is not None
            return str(response.message)

        probe.spin(1.0)
        assert batches == []  # off by default
        assert ask(True) == "continuous mode on at 1000 Hz on /laser_tracker/stream"
        probe.spin_until(lambda: len(batches) > 0, 30)
        first = len(batches)
        probe.spin(2.0)
        taken = batches[first:]
        assert ask(False) == "continuous mode off"
        probe.spin(0.5)
        after_off = len(batches)
        probe.spin(1.0)
        assert len(batches) == after_off
    stamps = np.concatenate(
        [stream_points(_stamp(b), np.frombuffer(bytes(b.data), np.uint8).tobytes())[0] for b in taken]
    )
    assert [f.name for f in taken[0].fields] == ["x", "y", "z", "t"] and taken[0].point_step == 32
    assert np.all(np.diff(stamps) > 0)
    assert np.median(np.diff(stamps)) == pytest.approx(1_000_000, rel=0.01)
    span_s = (stamps[-1] - stamps[0]) / 1e9
    assert len(stamps) / span_s == pytest.approx(1000, rel=0.2)
    firsts = np.array([_stamp(b) for b in taken])
    assert np.median(np.diff(firsts)) == pytest.approx(20_000_000, rel=0.25)  # a batch every 20 ms (topics.md)


def test_the_tracker_stamps_on_its_own_clock(domain, graph):
    """Its clock 2 s ahead of the robot's: the measure reply, its reading and the stream carry stamps 2 s
    after the robot's time of the reading (the target where it was at the robot's instant)."""
    from geometry_msgs.msg import PointStamped, PoseWithCovarianceStamped
    from sensor_msgs.msg import PointCloud2
    from std_srvs.srv import SetBool, Trigger

    from scara_cpa_ros.nodes.qos import TIED
    from scara_cpa_ros.topics import TRACKER_MEASURE, TRACKER_POINT, measured_stamp_ns

    graph.start("scara_sim")
    graph.start("tracker_sim", {"clock_offset_s": 2.0, "beam_break_probability": 0.0})
    readings, batches, stated = [], [], []
    with probe_node(domain) as probe:
        # The readings' own QoS (latched, msg_docs/topics.md): a match that comes after the reading still has it.
        probe.node.create_subscription(PointStamped, TRACKER_POINT, readings.append, TIED)
        probe.node.create_subscription(PoseWithCovarianceStamped, TRACKER_POINT_COVARIANCE, stated.append, TIED)
        probe.node.create_subscription(PointCloud2, TRACKER_STREAM, batches.append, 100)
        measure = probe.node.create_client(Trigger, TRACKER_MEASURE)
        continuous = probe.node.create_client(SetBool, "/laser_tracker/continuous")
        assert probe.spin_until(lambda: measure.service_is_ready() and continuous.service_is_ready(), 30)
        answers = []
        for _ in range(40):  # the first requests may come before the target is in view (later on a loaded machine)
            asked_ns = probe.node.get_clock().now().nanoseconds
            response = probe.call(measure, Trigger.Request())
            assert response is not None
            if response.success:
                answered_ns = probe.node.get_clock().now().nanoseconds
                answers.append((asked_ns, answered_ns, measured_stamp_ns(response.message)))
                break
            probe.spin(0.3)
        assert answers, "the tracker never measured"
        assert probe.spin_until(lambda: bool(readings) and bool(stated), 30)
        assert probe.call(continuous, SetBool.Request(data=True)) is not None
        assert probe.spin_until(lambda: len(batches) >= 5, 30)
        received_ns = probe.node.get_clock().now().nanoseconds
    asked_ns, answered_ns, stamp = answers[0]
    assert stamp is not None and asked_ns + 1.99e9 < stamp < answered_ns + 2.01e9  # measured between the two
    assert _stamp(readings[0]) == stamp
    # Its stated covariance beside it: of its stamp, far smaller along the beam than across it.
    assert _stamp(stated[0]) == stamp
    covariance = np.array(stated[0].pose.covariance).reshape(6, 6)[:3, :3]
    beam = np.array([readings[0].point.x, readings[0].point.y, readings[0].point.z])
    beam /= np.linalg.norm(beam)
    assert 0 < beam @ covariance @ beam < 0.5 * np.trace(covariance)
    lead_s = (_stamp(batches[-1]) - received_ns) / 1e9
    assert 0.5 < lead_s < 2.05, lead_s  # 2 s ahead, less the batch's age when it arrived (<= 0 on one clock)


@pytest.mark.timeout(300)
def test_a_stopped_campaign_runs_with_the_tracker_s_clock_off_the_robot_s(tmp_path, domain, graph):
    """Readings stamped 2 s after the robot's time of them: each stop is tied at once, not 2 s later (nor
    given up on after the measure timeout)."""
    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(SHORT_PLAN)
    graph.start("recorder", {"bag_directory": str(tmp_path), "bag_name": "offset",
                             "topics": [TRACKER_POINT, sweep_pose_topic(1)]})  # fmt: skip
    graph.start("scara_sim", {"time_scale": TIME_SCALE})
    # The target's position known for 1 s, not 0.2: on a loaded machine (a fresh clone's CI) scara_sim's true
    # target once came 0.2 s late, and stop 1 was retried for it, not for the clock.
    graph.start("tracker_sim", {"clock_offset_s": 2.0, "beam_break_probability": 0.0, "max_target_age_s": 1.0})
    wait_for_recorder(tmp_path / "logs", [TRACKER_POINT])
    wait_for_target_in_view(domain)  # else stop 1 may be retried for a tracker not yet matched to the target
    graph.start("sequencer", {"plan_file": str(plan_file), "measure_timeout_s": 1.0})
    log = tmp_path / "logs" / "sequencer.log"
    assert wait_for_log(log, "campaign complete", 120), log.read_text()
    # The recorder takes up the pose topic once it discovers the sequencer's publisher, which on a loaded
    # machine can be after the campaign's few stops: their latched history then reaches it.
    wait_for_recorder(tmp_path / "logs", [sweep_pose_topic(1)])
    time.sleep(1.0)
    graph.stop()
    # What the clock would retry a stop for: its reading not tied to the request, or not in time. A fresh clone's CI
    # once had stop 1 retried for the target out of sight (scara_sim's true target over 1 s late): not the clock.
    said = log.read_text()
    assert "the tracker's reading did not arrive" not in said and "the tracker did not answer within" not in said
    assert len(_bag_messages(tmp_path / "offset", sweep_pose_topic(1))) == 5

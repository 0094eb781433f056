"""Faults injected into running multi-process campaigns: the campaign survives, or says why it stops."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from graph_helpers import (
    JOINT_ERRORS_OFF,
    SCARA_CPA,
    SHORT_PLAN,
    SPARSE_PLAN,
    SPARSE_STOPS,
    TIME_SCALE,
    allocate_domain,
    assert_calibration_near_truth,
    end_node_processes,
    node_pid,
    node_processes,
    read_until_measured,
    release_domain,
    ros_environment,
    run_scara_cpa,
    scara_cpa_process,
    wait_for,
    wait_for_recorder,
)
from rosbags.rosbag2 import Reader

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.graph.processes import Graph, NodeProcess
from scara_cpa_ros.topics import JOINT_STATES, TRACKER_POINT, sweep_pose_topic


def _log(directory: Path, node: str) -> str:
    path = directory / "logs" / f"{node}.log"
    return path.read_text() if path.exists() else ""


@pytest.mark.timeout(300)
def test_tracker_outage_pauses_and_resumes_and_beam_breaks_cost_no_point(tmp_path, graph):
    plan = tmp_path / "plan.yaml"
    plan.write_text(SPARSE_PLAN)
    graph.start("recorder", {"bag_directory": str(tmp_path), "bag_name": "outage"})
    graph.start("scara_sim", {"time_scale": TIME_SCALE})
    tracker = graph.start("tracker_sim", {"beam_break_probability": 0.15, "seed": 3})
    wait_for_recorder(tmp_path / "logs", [JOINT_STATES, TRACKER_POINT])
    graph.start("sequencer", {"plan_file": str(plan), "measure_timeout_s": 0.5, "measure_retries": 2})
    assert wait_for(lambda: _log(tmp_path, "sequencer").count(" measured") >= 6, 120)
    tracker.process.send_signal(signal.SIGSTOP)
    stopped_at = time.monotonic()
    assert wait_for(lambda: "paused until the tracker answers again" in _log(tmp_path, "sequencer"), 60)
    paused_after = time.monotonic() - stopped_at
    time.sleep(3.0)  # the outage lasts on: the sequencer keeps asking
    tracker.process.send_signal(signal.SIGCONT)
    assert wait_for(lambda: "campaign complete" in _log(tmp_path, "sequencer"), 120), _log(tmp_path, "sequencer")
    graph.stop()
    log = _log(tmp_path, "sequencer")
    print(f"tracker frozen: the sequencer paused {paused_after:.1f} s later; beam breaks retried "
          f"{log.count('beam break')} times")  # fmt: skip
    assert "the tracker answers again: resumed" in log
    assert log.count("beam break") >= 1
    campaign = read_campaign(tmp_path / "outage")
    assert len(campaign.points) == SPARSE_STOPS
    assert len(set(campaign.points.rows)) == SPARSE_STOPS


@pytest.mark.timeout(300)
def test_a_robot_that_never_settles_is_never_measured(tmp_path, graph):
    plan = tmp_path / "plan.yaml"
    plan.write_text(SHORT_PLAN)
    graph.start("recorder", {"bag_directory": str(tmp_path), "bag_name": "shaking",
                             "topics": [TRACKER_POINT, sweep_pose_topic(1)]})  # fmt: skip
    graph.start("scara_sim", {"settle_ratio": 0.05, "settle_time_constant_s": 1000.0, "settle_frequency_hz": 2.0})
    graph.start("tracker_sim")
    wait_for_recorder(tmp_path / "logs", [TRACKER_POINT])
    graph.start("sequencer", {"plan_file": str(plan), "settle_timeout_s": 1.5})
    assert wait_for(lambda: "did not settle" in _log(tmp_path, "sequencer"), 60)
    time.sleep(1.0)  # time for a wrong measurement to show, if the sequencer made one
    graph.stop()
    assert "[ERROR]" in _log(tmp_path, "sequencer")
    settle = "stop 1 of 5 (sweep 1): the robot did not settle within 1.5 s; nothing measured"
    assert settle in _log(tmp_path, "sequencer")
    with Reader(tmp_path / "shaking") as reader:
        assert sum(c.msgcount for c in reader.connections) == 0


@pytest.mark.timeout(300)
def test_sigterm_of_the_campaign_stops_every_node(tmp_path, domain):
    args = ("campaign", "--bag-directory", tmp_path, "--name", "terminated", "--domain-id", domain, "--no-verify")
    with scara_cpa_process(*args, domain=domain) as process:
        read_until_measured(process, 3)
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=60)
    assert process.returncode == 130 and "Traceback" not in err
    assert node_processes(domain) == []
    with Reader(tmp_path / "terminated") as reader:
        assert reader.message_count > 0


@pytest.mark.timeout(400)
def test_two_campaigns_on_two_domains_do_not_see_each_other(tmp_path):
    domains = [allocate_domain(), allocate_domain()]
    plan = tmp_path / "plan.yaml"
    plan.write_text(SPARSE_PLAN)
    common = ("--plan", plan, "--bag-directory", tmp_path, "--no-verify", "--time-scale", TIME_SCALE)
    try:
        with (
            scara_cpa_process("campaign", *common, "--name", "c0", "--seed", 10, "--domain-id", domains[0],
                              domain=domains[0]) as first,
            scara_cpa_process("campaign", *common, "--name", "c1", "--seed", 11, "--domain-id", domains[1],
                              domain=domains[1]) as second,
        ):  # fmt: skip
            processes = [first, second]
            outputs = [p.communicate(timeout=300) for p in processes]
    finally:
        for d in domains:
            end_node_processes(d)
            release_domain(d)
    assert [p.returncode for p in processes] == [0, 0], outputs
    points = [read_campaign(tmp_path / f"c{i}").points for i in range(2)]
    assert [len(p) for p in points] == [SPARSE_STOPS, SPARSE_STOPS]
    campaigns = [read_campaign(tmp_path / f"c{i}") for i in range(2)]
    ids = [c.campaign_id for c in campaigns]
    assert None not in ids and ids[0] != ids[1]  # two campaigns, two identities
    readings = []
    for i in range(2):
        with Reader(tmp_path / f"c{i}") as reader:
            counts = {c.topic: c.msgcount for c in reader.connections}
            assert counts["/sequencer/plan"] == 1 and counts["/calibration/result"] == 1
            connections = [c for c in reader.connections if c.topic == TRACKER_POINT]
            readings.append({timestamp for _, timestamp, _ in reader.messages(connections=connections)})
    assert not readings[0] & readings[1]  # no reading of one campaign reached the other's recorder
    assert not set(map(tuple, points[0].p_tracker.round(9))) & set(map(tuple, points[1].p_tracker.round(9)))


def test_scara_cpa_with_an_unknown_plan_robot_is_refused(tmp_path, domain):
    plan = tmp_path / "plan.yaml"
    plan.write_text(SHORT_PLAN.replace("{name: joint2, type: revolute}", "{name: joint2, type: prismatic}"))
    run = run_scara_cpa("campaign", "--plan", plan, "--domain-id", domain, "--bag-directory", tmp_path,
                        domain=domain, timeout=60)  # fmt: skip
    assert run.returncode == 2
    assert run.stderr.strip() == (
        "scara-cpa: error: no shipped robot description for a RP robot: give its description file "
        "(format: scara_cpa_ros/robot, see msg_docs/robot_file.md)"
    )


@pytest.mark.timeout(300)
def test_a_full_disk_stops_the_recording_cleanly_and_keeps_what_was_written(tmp_path, domain, graph):
    import resource

    def small_disk():
        # A file-size limit stands in for a full disk: writes past it fail with an OSError.
        resource.setrlimit(resource.RLIMIT_FSIZE, (150_000, 150_000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    log = (tmp_path / "recorder.log").open("wb")
    recorder = subprocess.Popen(
        [*SCARA_CPA[:1], "-m", "scara_cpa_ros.nodes.recorder", "--ros-args", "-p", f"bag_directory:={tmp_path}",
         "-p", "bag_name:=full"],
        env=ros_environment(domain), stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
        preexec_fn=small_disk,
    )  # fmt: skip
    try:
        graph.start("scara_sim", {"publish_rate_hz": 500.0})
        text = lambda: (tmp_path / "recorder.log").read_text()  # noqa: E731
        assert wait_for(lambda: "recording stopped: cannot write" in text(), 120), text()
        time.sleep(1.0)
        assert recorder.poll() is None  # still running, saying why it stopped recording
        recorder.send_signal(signal.SIGINT)
        recorder.wait(30)
    finally:
        if recorder.poll() is None:
            recorder.kill()
            recorder.wait(10)
        log.close()
    assert recorder.returncode == 0
    assert "File too large" in text() and "scara-cpa bag recover" in text()
    run = run_scara_cpa("bag", "recover", tmp_path / "full", domain=domain, timeout=60)
    assert run.returncode == 0, run.stderr
    with Reader(tmp_path / "full") as reader:
        assert reader.message_count > 100


@pytest.mark.timeout(400)
def test_every_node_killed_in_turn_and_restarted_measures_every_stop_once(tmp_path, domain):
    import os

    import numpy as np
    import yaml

    from scara_cpa_ros.sequencing.plan_file import read_plan
    from scara_cpa_ros.sim.campaign import defective, paper_truth

    plan_file = tmp_path / "plan.yaml"
    plan_file.write_text(SPARSE_PLAN)
    # Each kill after the stop measured once the node before it is back: the restarts one at a time.
    kills = {3: "scara_sim", 6: "tracker_sim", 9: "sequencer", 12: "identification", 15: "recorder"}
    args = ("campaign", "--plan", plan_file, "--bag-directory", tmp_path, "--name", "killed", "--domain-id", domain,
            "--seed", 7, "--time-scale", TIME_SCALE, "--no-verify", *JOINT_ERRORS_OFF)  # fmt: skip
    out = []
    with scara_cpa_process(*args, domain=domain) as process:
        for line in process.stdout:
            out.append(line)
            if line.startswith("measured "):
                done = int(line.split()[1])
                for at in [k for k in kills if k <= done]:
                    os.kill(node_pid(domain, kills.pop(at)), signal.SIGKILL)
        process.wait(60)
        err = process.stderr.read()
    text = "".join(out)
    assert process.returncode == 0, text + err
    assert not kills
    for node in ("scara_sim", "tracker_sim", "sequencer", "identification", "recorder"):
        assert f"node {node} stopped (killed by signal 9): started it again" in text
    plan = read_plan(plan_file)[0]
    campaign = read_campaign(tmp_path / "killed")
    points = campaign.points
    assert len(points) == len(plan)
    np.testing.assert_allclose(points.q, plan.q, atol=1e-12)  # every stop once, in the plan's order
    assert len(list((tmp_path / "killed").glob("*.mcap"))) == 2  # the recorder continued its bag
    with Reader(tmp_path / "killed") as reader:
        assert reader.message_count > 0
    document = yaml.safe_load((tmp_path / "killed.calibration.yaml").read_text())
    assert_calibration_near_truth(document, defective(paper_truth(), np.random.default_rng(7)), plan, k=4.0)


def test_the_recorder_never_replaces_a_bag(tmp_path, domain):
    (tmp_path / "kept").mkdir()
    run = subprocess.run(
        [*SCARA_CPA[:1], "-m", "scara_cpa_ros.nodes.recorder", "--ros-args", "-p", f"bag_directory:={tmp_path}",
         "-p", "bag_name:=kept"],
        env=ros_environment(domain), capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL,
    )  # fmt: skip
    assert run.returncode == 2
    assert run.stderr.strip().splitlines() == [
        f"recorder: error: {tmp_path / 'kept'} exists: choose another bag name; a recording never replaces one; "
        "see msg_docs/topics.md for its parameters"
    ]


@pytest.mark.timeout(120)
def test_an_identification_node_that_hears_nothing_identifies_from_its_campaigns_bag(tmp_path, graph):
    """A node started in place of a killed one may be matched and yet hear nothing (Fast DDS 2.14's shared memory
    after a SIGKILL, now and then): here nothing else runs at all, and its campaign's bag holds every stop."""
    import shutil

    import yaml

    recorded = Path(__file__).resolve().parents[1] / "bags" / "paper_plan_campaign"
    bag = tmp_path / "recording"
    shutil.copytree(recorded, bag)
    (bag / "metadata.yaml").unlink()  # as its recorder still writes it
    output = tmp_path / "heard_nothing.calibration.yaml"
    graph.start("identification", {"recover_from": str(bag), "output": str(output), "joint_errors": "none"})
    assert wait_for(output.exists, 90), (tmp_path / "logs" / "identification.log").read_text()
    document = yaml.safe_load(output.read_text())
    assert document["fit"]["points"] == 56
    calibration = yaml.safe_load(recorded.with_name(recorded.name + ".calibration.yaml").read_text())
    for name, parameter in calibration["parameters"].items():  # the calibration the campaign recorded
        assert document["parameters"][name]["value"] == pytest.approx(parameter["value"], rel=1e-9, abs=1e-15)


@pytest.mark.timeout(60)
def test_a_node_that_does_not_end_on_sigint_is_killed_and_said(tmp_path):
    """stop ends it by its PID (SIGINT, SIGTERM, then SIGKILL) and says so, with what it may leave behind."""
    stubborn = (
        "import signal, time; [signal.signal(s, signal.SIG_IGN) for s in (2, 15)]; print('up', flush=True); "
        "time.sleep(60)"
    )
    process = subprocess.Popen([sys.executable, "-c", stubborn], stdout=subprocess.PIPE)
    assert process.stdout is not None and process.stdout.readline() == b"up\n"  # its handlers are in place
    log = (tmp_path / "stubborn.log").open("ab")
    graph = Graph(0, tmp_path, [NodeProcess("stubborn", process, log)])
    (line,) = graph.stop()
    process.stdout.close()
    assert process.returncode == -signal.SIGKILL and not graph.nodes
    assert line == (
        f"node stubborn (PID {process.pid}) was killed by SIGKILL, not ended cleanly: it may have left its "
        f"shared-memory files in /dev/shm (its log: {tmp_path / 'stubborn.log'})"
    )

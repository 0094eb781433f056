"""check-tracker and check-robot: the simulators meet their contracts; a broken driver is told where not."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from graph_helpers import ros_environment, run_scara_cpa, wait_for_target_in_view

from scara_cpa_ros.config import config_file
from scara_cpa_ros.graph import end_process

BROKEN_TRACKER = Path(__file__).with_name("broken_tracker.py")


@pytest.mark.timeout(120)
def test_check_tracker_passes_the_simulated_tracker_and_measures_its_noise(domain, graph):
    graph.start("scara_sim")
    graph.start("tracker_sim", {"beam_break_probability": 0.2, "seed": 4})
    wait_for_target_in_view(domain)
    run = run_scara_cpa("check-tracker", "--domain-id", domain, "--samples", 15, domain=domain, timeout=90)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    assert [line.split(".")[0] for line in lines[:9]] == [f"PASS {k}" for k in range(1, 10)]
    assert "PASS 8. failure reply: " in run.stdout and "0 without a reason" in run.stdout
    assert lines[9].startswith("noise of ") and lines[10].startswith("reply latency: median ")


@pytest.mark.timeout(120)
def test_check_tracker_names_each_clause_a_broken_driver_breaks(domain):
    quiet = {"stdin": subprocess.DEVNULL, "stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    broken = subprocess.Popen([sys.executable, str(BROKEN_TRACKER)], env=ros_environment(domain), **quiet)
    try:
        run = run_scara_cpa("check-tracker", "--domain-id", domain, "--samples", 5, domain=domain, timeout=90)
    finally:
        end_process(broken)
    assert run.returncode == 1, run.stdout + run.stderr
    failed = [line for line in run.stdout.splitlines() if line.startswith("FAIL")]
    assert [line.split(".")[0] for line in failed] == ["FAIL 3", "FAIL 4", "FAIL 5", "FAIL 6", "FAIL 7", "FAIL 9"]
    assert "5 successes, 5 without 'measured stamp_ns=<ns>', e.g. 'ok'" in run.stdout
    assert run.stdout.splitlines()[-1].startswith("the tracker does not meet the contract")


@pytest.mark.timeout(60)
def test_check_tracker_without_a_tracker_is_one_line_and_exit_2(domain):
    run = run_scara_cpa("check-tracker", "--domain-id", domain, domain=domain, timeout=50)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.strip() == (
        f"scara-cpa: error: no tracker answers /laser_tracker/measure within 10 s on ROS domain {domain}: "
        "start its driver, or give its --domain-id"
    )


@pytest.mark.timeout(120)
def test_check_robot_passes_the_simulated_robot_and_gives_its_settle_times(domain, graph):
    graph.start("scara_sim")
    run = run_scara_cpa("check-robot", "--domain-id", domain, domain=domain, timeout=90)
    print(run.stdout)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    assert [line.split(".")[0] for line in lines[:8]] == [f"PASS {k}" for k in range(1, 9)]
    assert "4 of 4 moves reached their goal" in lines[5]
    settle = [float(v) for line in lines[8:10] for v in line.split("still ")[1].split(" s")[0].split(", ")]
    assert len(settle) == 4 and all(0.0 < t < 1.0 for t in settle)


@pytest.mark.timeout(120)
def test_check_robot_fails_a_robot_that_never_settles_and_one_of_other_joints(domain, graph, tmp_path):
    never_still = {"settle_ratio": 0.05, "settle_time_constant_s": 1000.0, "settle_frequency_hz": 2.0}
    shaky = graph.start("scara_sim", never_still)
    run = run_scara_cpa("check-robot", "--domain-id", domain, "--settle-timeout", 1, domain=domain, timeout=90)
    assert run.returncode == 1, run.stdout + run.stderr
    failed = [line.split(".")[0] for line in run.stdout.splitlines() if line.startswith("FAIL")]
    # Joint 1 never settles: joint 2's moves see it move too.
    assert failed == ["FAIL 6", "FAIL 7", "FAIL 8"], run.stdout
    assert "did not hold within 1 s after the moves of ['joint1', 'joint2']" in run.stdout
    graph.stop_node(shaky)
    graph.nodes.remove(shaky)
    other = tmp_path / "robot.yaml"
    other.write_text(config_file("paper_robot.yaml").read_text().replace("joint1", "shoulder"))
    graph.start("scara_sim", {"robot": str(other)})
    run = run_scara_cpa("check-robot", "--domain-id", domain, domain=domain, timeout=90)
    assert run.returncode == 1
    assert "FAIL 2. joint names: missing ['joint1'], repeated none, other joints (ignored) ['shoulder']" in run.stdout

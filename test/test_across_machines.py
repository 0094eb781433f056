"""The graph across two machines: the simulators in one network namespace, the sequencer, recorder and
identification node in another, joined by a veth pair, with subnet discovery over UDP only."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys

import pytest
import yaml
from graph_helpers import wait_for

from scara_cpa_ros.config import config_file
from scara_cpa_ros.graph import end_process


def _ip(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(["ip", *args], capture_output=True, text=True, timeout=20)


@pytest.fixture
def two_hosts():
    """Two network namespaces joined by a veth pair, 10.213.<n>.1 and .2/24; skipped where they cannot be made."""
    if shutil.which("ip") is None or os.geteuid() != 0:
        pytest.skip("network namespaces need the ip tool and root")
    tag = os.getpid() % 250
    hosts = [f"scara_cpa_a{tag}", f"scara_cpa_b{tag}"]
    made = []
    try:
        for host in hosts:
            if not _ip("netns", "pids", host).stdout.strip():
                _ip("netns", "delete", host)  # one left by a run killed before its clean-up, no process in it
            if _ip("netns", "add", host).returncode != 0:
                pytest.skip("network namespaces cannot be made here")
            made.append(host)
        a, b = f"sca{tag}", f"scb{tag}"
        steps = [
            ("link", "add", a, "netns", hosts[0], "type", "veth", "peer", "name", b, "netns", hosts[1]),
        ]
        for host, link, address in ((hosts[0], a, 1), (hosts[1], b, 2)):
            steps += [
                ("-n", host, "addr", "add", f"10.213.{tag}.{address}/24", "dev", link),
                ("-n", host, "link", "set", link, "up"),
                ("-n", host, "link", "set", "lo", "up"),
                ("-n", host, "route", "add", "224.0.0.0/4", "dev", link),  # discovery is multicast
            ]
        for step in steps:
            done = _ip(*step)
            if done.returncode != 0:
                pytest.skip(f"the veth pair cannot be made here: ip {' '.join(step)}: {done.stderr.strip()}")
        yield hosts
    finally:
        for host in made:
            _ip("netns", "delete", host)


@pytest.mark.timeout(240)
def test_a_campaign_across_two_hosts_gives_a_calibration(two_hosts, domain, tmp_path):
    env = {
        **os.environ,
        "ROS_DOMAIN_ID": str(domain),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
        "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4",  # not shared memory: every message crosses the veth pair
    }
    plan = tmp_path / "plan.yaml"
    plan.write_text(config_file("paper_plan.yaml").read_text())
    calibration = tmp_path / "campaign.calibration.yaml"
    nodes = [
        (two_hosts[0], "scara_sim", ["-p", "time_scale:=4.0"]),
        (two_hosts[0], "tracker_sim", []),
        (two_hosts[1], "recorder", ["-p", f"bag_directory:={tmp_path}", "-p", "bag_name:=campaign"]),
        (two_hosts[1], "identification", ["-p", f"output:={calibration}"]),
        (two_hosts[1], "sequencer", ["-p", f"plan_file:={plan}"]),
    ]
    processes = []
    try:
        for host, node, parameters in nodes:
            log = (tmp_path / f"{node}.log").open("w")
            processes.append(subprocess.Popen(
                ["ip", "netns", "exec", host, sys.executable, "-m", f"scara_cpa_ros.nodes.{node}", "--ros-args",
                 *parameters], env=env, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
            ))  # fmt: skip
        assert wait_for(calibration.exists, 200), (tmp_path / "sequencer.log").read_text()[-2000:]
    finally:
        for process in processes:
            end_process(process)
    document = yaml.safe_load(calibration.read_text())
    # Every stop's reading crossed. The arm's joint errors (on by default) leave structure a stopped fit cannot
    # take up, and now and then a point beyond the outlier test's bound, set aside and named (2 seeds of 30).
    aside = document["quarantined"]
    assert document["fit"]["points"] + len(aside) == 56, (aside, (tmp_path / "identification.log").read_text())
    assert all("times the noise" in point["reason"] for point in aside), aside
    assert document["residuals"]["overall"]["max"] < 0.1e-3

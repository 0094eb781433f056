"""Bad parameters, names, files and environments given to the nodes: each node exits 2 with one line on
stderr, before it writes anything."""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from graph_helpers import allocate_domain, end_node_processes, release_domain, ros_environment

CAMPAIGN = Path(__file__).resolve().parents[1] / "bags" / "paper_plan_campaign"


def _cases(tmp: Path) -> dict[str, tuple[str, list[str], dict[str, str]]]:
    """Each case's node, its --ros-args and the environment it changes; its files made under tmp/in."""
    given = tmp / "in"
    given.mkdir()
    (given / "a file").write_text("kept\n")
    document = yaml.safe_load(CAMPAIGN.with_name(CAMPAIGN.name + ".calibration.yaml").read_text())
    document["parameters"]["a1"]["value"] = -0.325
    negative = given / "a1 negative.calibration.yaml"
    negative.write_text(yaml.safe_dump(document))
    out = tmp / "out"
    cases: dict[str, tuple[str, list[str], dict[str, str]]] = {
        f"{node} controller {name!r}": (node, ["-p", f"controller:={name}"], {})
        for node in ("scara_sim", "sequencer", "compensator", "verifier")
        for name in ("bad name!", "abc/")
    }
    cases |= {
        f"scara_sim {parameter}": ("scara_sim", ["-p", parameter], {})
        for parameter in ("a1:=.nan", "a1:=1e9", "a1:=-0.3", "a1:=0.0128", "a2:=5.0", "publish_rate_hz:=.inf",
                          "true_target_rate_hz:=.nan", "time_scale:=1e9")
    }  # fmt: skip
    cases |= {
        "tracker_sim -p without its rule": ("tracker_sim", ["-p"], {}),
        "tracker_sim -r without its rule": ("tracker_sim", ["-r"], {}),
        "tracker_sim --log-level bogus": ("tracker_sim", ["--log-level", "bogus"], {}),
        "tracker_sim stream_rate_hz .inf": ("tracker_sim", ["-p", "stream_rate_hz:=.inf"], {}),
        "tracker_sim ROS_DOMAIN_ID=999": ("tracker_sim", [], {"ROS_DOMAIN_ID": "999"}),
        "sequencer ROS_DOMAIN_ID=abc": ("sequencer", [], {"ROS_DOMAIN_ID": "abc"}),
        "recorder bag_name ../escape": ("recorder", ["-p", f"bag_directory:={out}", "-p", "bag_name:=../escape"], {}),
        "recorder bag_name of a path": ("recorder", ["-p", f"bag_directory:={out}", "-p", f"bag_name:={out}/x"], {}),
        "recorder bag_directory /dev/null": ("recorder", ["-p", "bag_directory:=/dev/null"], {}),
        "recorder bag_directory a file": ("recorder", ["-p", f"bag_directory:={given / 'a file'}"], {}),
        "recorder a topic without its /": ("recorder", ["-p", f"bag_directory:={out}", "-p", "topics:=['calib']"], {}),
        "recorder an invalid topic": ("recorder", ["-p", f"bag_directory:={out}", "-p", "topics:=['/bad topic']"], {}),
        "identification bag missing": ("identification", ["-p", f"bag:={tmp / 'no_such_bag'}"], {}),
        "identification bag a file": ("identification", ["-p", f"bag:={given / 'a file'}"], {}),
        "identification output a directory": ("identification", ["-p", f"output:={given}"], {}),
        "identification output in a missing directory": ("identification", ["-p", f"output:={out}/x.yaml"], {}),
        "identification output onto a file": ("identification", ["-p", f"output:={given / 'a file'}"], {}),
        "verifier output in a missing directory": ("verifier", ["-p", f"output:={out}/v.json"], {}),
        "verifier output a device": ("verifier", ["-p", "output:=/dev/full"], {}),
        "verifier calibration of a1 < 0": ("verifier", ["-p", f"calibration:={negative}"], {}),
        "compensator calibration of a1 < 0": ("compensator", ["-p", f"calibration:={negative}"], {}),
        "player bag missing": ("player", ["-p", f"bag:={tmp / 'no_such_bag'}"], {}),
        "sequencer plan_file missing": ("sequencer", ["-p", f"plan_file:={tmp / 'no_plan.yaml'}"], {}),
        "leica_tracker length_unit furlong": ("leica_tracker", ["-p", "length_unit:=furlong"], {}),
        "leica_tracker coordinates LHRX": ("leica_tracker", ["-p", "coordinates:=LHRX"], {}),
        "leica_tracker continuous_rate_hz 5000": ("leica_tracker", ["-p", "continuous_rate_hz:=5000.0"], {}),
        "leica_tracker port 0": ("leica_tracker", ["-p", "port:=0"], {}),
        "emscon_sim port 70000": ("emscon_sim", ["-p", "port:=70000"], {}),
    }  # fmt: skip
    return cases


BATCH = 4
"""Node starts that overlap (the suite's two cores are shared with another run)."""


@pytest.fixture
def domains(domain):
    """A ROS domain for each node of a batch. Nodes refused at once on one domain each discover the others as
    they end, and Fast DDS 2.14 then hung one of some hundred in its teardown (in rmw_destroy_node, past the
    refusal's line): a fault of the middleware, not of the refusal, which is what this test is about."""
    held = [domain, *(allocate_domain() for _ in range(BATCH - 1))]
    yield held
    for extra in held[1:]:
        end_node_processes(extra)
        release_domain(extra)


@pytest.mark.timeout(600)
def test_every_bad_node_input_is_one_line_exit_2_and_writes_nothing(domains, tmp_path):
    cases = _cases(tmp_path)
    failures = []
    names = list(cases)
    for first in range(0, len(names), BATCH):
        started = {}
        for name, domain in zip(names[first : first + BATCH], domains, strict=False):
            node, ros_args, environment = cases[name]
            started[name] = subprocess.Popen(
                [sys.executable, "-m", f"scara_cpa_ros.nodes.{node}", "--ros-args", *ros_args],
                env={**ros_environment(domain), "PYTHONFAULTHANDLER": "1", **environment}, cwd=tmp_path / "in",
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            )  # fmt: skip
        for name, process in started.items():
            try:
                out, err = process.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                process.send_signal(signal.SIGABRT)  # faulthandler prints where each thread is
                try:
                    out, err = process.communicate(timeout=10)
                except subprocess.TimeoutExpired:
                    process.kill()
                    out, err = process.communicate()
                failures.append(f"{name}: still running after 60 s, at {err[-3000:]}")
                continue
            lines = err.strip().splitlines()
            node = cases[name][0]
            if process.returncode != 2 or len(lines) != 1 or not lines[0].startswith(f"{node}: error: ") or out:
                failures.append(f"{name}: exit {process.returncode}, stderr {err!r}, stdout {out!r}")
    assert not failures, "\n".join(failures)
    assert not (tmp_path / "out").exists()
    assert sorted(p.name for p in (tmp_path / "in").iterdir()) == ["a file", "a1 negative.calibration.yaml"]
    assert (tmp_path / "in" / "a file").read_text() == "kept\n"

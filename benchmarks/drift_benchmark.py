"""The drift check's figures: its false-alarm rate over unchanged simulated robots, how often it finds a 0.05 mm
longer arm 2 and an axis-2 tilt that moves the target 0.05 mm (8 poses, 1 % false-alarm rate), and which
parameter it names; then its wall time on the graph (`scara-cpa check-drift` after one `campaign`).

Offline, each robot is a simulated campaign of the paper's 56 stops identified with the vector model, and
each check the same simulated readings the graph's tracker gives (tracker noise, robot repeatability), through
the same functions check-drift uses (drift.drift_poses, drift.drift_check).

.venv/bin/python benchmarks/drift_benchmark.py [--robots N] [--poses K] [--graph-checks M]
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from identify_benchmark import machine, timed_run

from scara_cpa_ros.cli.campaign_options import TIME_SCALE
from scara_cpa_ros.drift import drift_check, drift_poses
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import Plan, paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign

CHANGE_M = 5e-5
CASES = {
    "unchanged": {},
    "a2 + 0.05 mm": {"a2": CHANGE_M},
    "axis 2 tilted (0.05 mm at the target)": {"I2": CHANGE_M / 0.275},
}


def _offline(robots: int, poses: int) -> None:
    robot = read_robot(shipped_robot_file(("revolute", "revolute")))
    changed = {case: 0 for case in CASES}
    named: dict[str, dict[str, int]] = {case: {} for case in CASES}
    started = time.monotonic()
    for seed in range(robots):
        rng = np.random.default_rng(10_000 + seed)
        truth = defective(paper_truth(), rng)
        document = CalibrationDocument.of(identify(simulate_campaign(truth, paper_plan(), rng), "vector"), "sim")
        q = drift_poses(document, robot, poses)
        plan = Plan(truth.joint_types, np.ones(len(q), dtype=int), q)
        for case, drift in CASES.items():
            moved = truth.with_parameters(**{name: truth.parameters[name] + v for name, v in drift.items()})
            measured = simulate_campaign(moved, plan, rng)
            report = drift_check(document, measured.q, measured.p_tracker, "sim")
            changed[case] += report.changed
            first = report.suspects[0].name
            named[case][first] = named[case].get(first, 0) + 1
    print(f"offline: {robots} simulated robots, {poses} poses a check, 1 % false-alarm rate "
          f"({time.monotonic() - started:.0f} s)")  # fmt: skip
    for case, count in changed.items():
        verdict = "called changed (false alarms)" if case == "unchanged" else "detected"
        top = ", ".join(f"{n} {k}" for n, k in sorted(named[case].items(), key=lambda t: -t[1])[:3])
        print(f"  {case}: {verdict} in {count} of {robots} ({count / robots:.1%}); named first: {top}")


def _scara_cpa(*args: object) -> tuple[float, str, int]:
    elapsed, run = timed_run([sys.executable, "-m", "scara_cpa_ros.cli.main", *(str(a) for a in args)])
    return elapsed, run.stdout + run.stderr, run.returncode


def _graph(checks: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        registry = Path(tmp) / "registry.sqlite"
        elapsed, out, code = _scara_cpa("campaign", "--no-verify", "--bag-directory", tmp, "--name", "calibrated",
                                        "--registry", registry)  # fmt: skip
        if code != 0:
            raise SystemExit(f"the campaign failed (exit {code}): {out[-500:]}")
        print(f"graph (time scale {TIME_SCALE:g}): the campaign took {elapsed:.1f} s; check-drift:")
        for k in range(checks):
            drift = ["--sim-drift", "a2=0.00005"] if k % 2 else []
            elapsed, out, code = _scara_cpa("check-drift", "--bag-directory", tmp, "--registry", registry, *drift)
            verdict = re.search(r"verdict: (.*) \(drift check", out)
            statistic = re.search(r"chi-square (\S+) on", out)
            said = verdict.group(1) if verdict else out[-300:]
            print(f"  {'a2 + 0.05 mm' if drift else 'unchanged'}: {elapsed:.1f} s wall, exit {code}, chi-square "
                  f"{statistic.group(1) if statistic else '?'}, {said}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=300)
    parser.add_argument("--poses", type=int, default=8)
    parser.add_argument("--graph-checks", type=int, default=4)
    args = parser.parse_args()
    print(f"machine: {machine()}")
    _offline(args.robots, args.poses)
    if args.graph_checks:
        _graph(args.graph_checks)


if __name__ == "__main__":
    main()

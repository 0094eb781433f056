"""Continuous acquisition against the stopped robot, offline: the paper's joint ranges swept at 20 deg/s both
ways while the tracker streams (its clock 3.7 ms ahead of the robot's), and the paper's 56 stops, on the same
simulated robots. Prints, per seed: the identified clock offset; the largest prediction error at 500 random
validation poses against the simulator's truth, for the continuous campaign with the offset fitted, the same
readings with the offset held at 0 (what ignoring it costs), and the stopped campaign; and the robot's time
of each campaign (sequencing.campaign_duration_s: moves at the joint limits, each stop's settling, dwell and
measurement; each sweep's move to its start, its trajectory out and back, and its rest before and after).

.venv/bin/python benchmarks/continuous_benchmark.py [--seeds N] [--rate-hz R]
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np
from identify_benchmark import machine

from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.robot.robot_file import read_robot
from scara_cpa_ros.sequencing import FAST_POINT_S, StopTiming, campaign_duration_s
from scara_cpa_ros.sequencing.plan_file import paper_plan, read_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign, validation_plan

ROOT = Path(__file__).resolve().parents[1]
OFFSET_S = 3.7e-3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--rate-hz", type=float, default=1000.0)
    args = parser.parse_args()
    plan, _ = read_plan(config_file("paper_continuous_plan.yaml"))
    stopped_plan = paper_plan()
    robot = ROOT / "scara_cpa_ros" / "config" / "paper_robot.yaml"
    print(f"machine: {machine()}")
    readings = plan.readings(args.rate_hz)
    print(f"continuous: {readings} readings at {args.rate_hz:g} Hz; stopped: {len(stopped_plan)} stops")
    print(f"{'seed':>4} {'offset ms':>10} {'std ms':>8} {'fit s':>6}  max error at 500 poses (mm): "
          f"{'fitted':>8} {'held 0':>8} {'stopped':>8}   sigma (mm): {'fitted':>7} {'held 0':>7}")  # fmt: skip
    rows = []
    for seed in range(args.seeds):
        truth = defective(paper_truth(), np.random.default_rng(seed))
        points = simulate_campaign(truth, plan, np.random.default_rng(seed), time_offset_s=OFFSET_S,
                                   rate_hz=args.rate_hz)  # fmt: skip
        started = time.perf_counter()
        fitted = identify(points, "vector")
        elapsed = time.perf_counter() - started
        try:
            held = identify(dataclasses.replace(points, dq=None), "vector")
        except ScaraCpaError:
            held = None  # refused: the sweeps' points lie too far from where their joint values put them
        stopped = identify(simulate_campaign(truth, stopped_plan, np.random.default_rng(seed)), "vector")
        check = validation_plan(stopped_plan, 500, np.random.default_rng(100 + seed)).q
        errors = [
            float(np.linalg.norm(m.model.target_in_tracker(check) - truth.target_in_tracker(check), axis=1).max())
            if m is not None
            else float("nan")
            for m in (fitted, held, stopped)
        ]
        rows.append(errors)
        assert fitted.time_offset_s is not None and fitted.time_offset_std_s is not None
        sigma = [m.sigma_m * 1e3 if m is not None and m.sigma_m is not None else float("nan") for m in (fitted, held)]
        print(f"{seed:>4} {fitted.time_offset_s * 1e3:>10.5f} {fitted.time_offset_std_s * 1e3:>8.5f} {elapsed:>6.2f}"
              f"  {'':>28} {errors[0] * 1e3:>8.4f} {errors[1] * 1e3:>8.4f} {errors[2] * 1e3:>8.4f}"
              f"   {'':>11} {sigma[0]:>7.4f} {sigma[1]:>7.4f}")  # fmt: skip
    mean = np.mean(rows, axis=0) * 1e3
    print(f"mean of the largest errors (mm): fitted {mean[0]:.4f}, offset held at 0 {mean[1]:.4f} (nan: refused "
          f"by the identification), stopped {mean[2]:.4f}")  # fmt: skip
    timings = {
        "an instant measurement": StopTiming(measurement_s=0.0, latency_s=0.0),
        f"a tracker's {FAST_POINT_S:g} s fast point": StopTiming(latency_s=0.0),
    }
    for what, timing in timings.items():
        stopped_s = campaign_duration_s(stopped_plan, read_robot(robot), timing)
        continuous_s = campaign_duration_s(plan, read_robot(robot), timing)
        print(
            f"robot time, stops at {what}: continuous {continuous_s:.1f} s, stopped {stopped_s:.1f} s "
            f"(ratio {continuous_s / stopped_s:.2f})"
        )


if __name__ == "__main__":
    main()

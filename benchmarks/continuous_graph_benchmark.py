"""A continuous campaign against the stopped one on the graph, side by side: `scara-cpa campaign --no-verify`
of the paper's 56 stops and of the shipped continuous plan (the paper's joint ranges swept both ways at
60 deg/s), the same seed, simulator settings (the tracker's 0.5 s fast point at a stop) and tracker clock
(3.7 ms ahead of the robot's), in real time by default as on a cell. Prints, for each: the wall time (the
command's whole life, and without its report), the identified clock offset, the prediction error at the
campaign's 500 random validation poses against the simulator's truth; for the continuous one also the same
readings identified with the offset held at 0 (what ignoring it costs); and the ratio of the wall times.

.venv/bin/python benchmarks/continuous_graph_benchmark.py [--seed N] [--time-scale S] [--speed-deg-s V]
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml
from identify_benchmark import machine, timed_run

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.cli.campaign_nodes import simulated_truth
from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sim.campaign import validation_plan

OFFSET_MS = 3.7
PLANS = {"stopped (56 stops)": "paper_plan.yaml", "continuous": "paper_continuous_plan.yaml"}


def _campaign(bags: Path, name: str, plan: Path, seed: int, time_scale: float) -> tuple[float, str]:
    """The wall time of one campaign (the command's whole life) and what it printed."""
    elapsed, run = timed_run(
        [sys.executable, "-m", "scara_cpa_ros.cli.main", "campaign", "--no-verify", "--plan", str(plan),
         "--bag-directory", str(bags), "--name", name, "--seed", str(seed), "--time-scale", str(time_scale),
         "--tracker-clock-offset-ms", str(OFFSET_MS)]
    )  # fmt: skip
    if run.returncode != 0:
        raise SystemExit(f"the {name} campaign failed (exit {run.returncode}): {run.stderr.strip().splitlines()[-1:]}")
    return elapsed, run.stdout


def _at_speed(plan: Path, speed_deg_s: float | None, directory: Path) -> Path:
    """The plan with its continuous sweeps at `speed_deg_s` (None, or a stopped plan: as it is)."""
    document = yaml.safe_load(plan.read_text())
    if speed_deg_s is None or not any(sweep.get("mode") == "continuous" for sweep in document["sweeps"]):
        return plan
    for sweep in document["sweeps"]:
        sweep["speed"] = speed_deg_s
    path = directory / plan.name
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path


def _max_error_mm(model: VectorModel, truth: VectorModel, q: np.ndarray) -> float:
    return float(np.linalg.norm(model.target_in_tracker(q) - truth.target_in_tracker(q), axis=1).max() * 1e3)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--time-scale", type=float, default=1.0)
    parser.add_argument("--speed-deg-s", type=float, help="the continuous sweeps' speed (default: the plan's)")
    args = parser.parse_args()
    speed = "the plan's speed" if args.speed_deg_s is None else f"{args.speed_deg_s:g} deg/s"
    print(f"machine: {machine()}; time scale {args.time_scale:g}, seed {args.seed}, tracker clock "
          f"{OFFSET_MS:g} ms ahead, continuous sweeps at {speed}")  # fmt: skip
    robot_path = shipped_robot_file(("revolute", "revolute"))
    walls = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, file in PLANS.items():
            name = file.removesuffix(".yaml")
            plan_path = _at_speed(config_file(file), args.speed_deg_s, Path(tmp))
            elapsed, out = _campaign(Path(tmp), name, plan_path, args.seed, args.time_scale)
            report = re.search(r"made in ([0-9.]+) s", out)
            offset = re.search(r"tracker clock offset: identified (\S+) ms", out)
            error = re.search(r"validation poses against the true robot: mean (\S+) mm, max (\S+) mm", out)
            without_report = elapsed - (float(report.group(1)) if report else 0.0)
            walls[label] = (elapsed, without_report)
            mean, largest = error.groups() if error else ("?", "?")
            identified = f"{offset.group(1)} ms" if offset else "not identified (stopped robot)"
            print(f"{label}: wall time {elapsed:.1f} s ({without_report:.1f} s without the report); prediction error "
                  f"at 500 poses: mean {mean} mm, max {largest} mm; clock offset {identified}")  # fmt: skip
            plan, _ = read_plan(plan_path)
            if plan.continuous:
                # The campaign's own draws: the truth, then its validation poses.
                rng = np.random.default_rng(args.seed)
                truth = simulated_truth(read_robot(robot_path), robot_path, rng)
                check = validation_plan(plan, 500, rng).q
                points = read_campaign(Path(tmp) / name).points
                try:
                    fitted = identify(points, "vector")
                except ScaraCpaError as error:
                    print(f"  the same {len(points)} readings from the bag, the offset fitted: refused, {error}")
                else:
                    error_mm, sigma_mm = _max_error_mm(fitted.model, truth, check), (fitted.sigma_m or 0) * 1e3
                    print(f"  the same {len(points)} readings from the bag, the offset fitted: max error "
                          f"{error_mm:.4f} mm, sigma {sigma_mm:.4f} mm")  # fmt: skip
                try:
                    held = identify(dataclasses.replace(points, dq=None), "vector")
                except ScaraCpaError as error:
                    print(f"  held at 0: refused, {error}")
                else:
                    print(f"  held at 0: max error {_max_error_mm(held.model, truth, check):.4f} mm, sigma "
                          f"{(held.sigma_m or 0) * 1e3:.4f} mm")  # fmt: skip
    (stopped, stopped_bare), (swept, swept_bare) = walls.values()
    print(f"wall time ratio continuous / stopped: {swept / stopped:.2f} ({swept_bare / stopped_bare:.2f} without the "
          "reports)")  # fmt: skip


if __name__ == "__main__":
    main()

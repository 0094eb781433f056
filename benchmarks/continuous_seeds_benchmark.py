"""Continuous campaigns on the graph over seeds, beside the stopped one, with a second CPU load beside them.

For each seed: `scara-cpa campaign --no-verify` of the shipped continuous plan, of the continuous plan that
`scara-cpa plan paper_robot.yaml --continuous` designs, and of the paper's 56 stops, at the default time scale
and with the tracker's clock 3.7 ms ahead; meanwhile `--load` busy processes (default 2, one a core) compete
for the CPU. Prints, for each run: whether it completed, the worst |error/std| of its parameters (the clock
offset's too) against the simulator's truth, the prediction error at the campaign's 500 validation poses, and
for a continuous one how far `identify BAG` is from the live calibration (in stds) and how many sweeps were
swept again; then, over the seeds, for each plan: completions, the worst |error/std|, the RMS of error/std over
every parameter and seed, the mean prediction error (mean, spread) and the per-seed ratio of a continuous
campaign's to the stopped one's.

.venv/bin/python benchmarks/continuous_seeds_benchmark.py [--seeds 1-10] [--load 2] [--sweeps N] [--directory D]

--sweeps N sweeps each range of both continuous plans N times (default: as shipped, and as `plan --continuous`
designs, six).
"""

from __future__ import annotations

import argparse
import multiprocessing
import re
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from identify_benchmark import machine, seed_range, timed_run

from scara_cpa_ros.cli.campaign_nodes import simulated_truth
from scara_cpa_ros.config import config_file
from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sim.campaign import validation_plan

OFFSET_MS = 3.7
_MEAN = re.compile(r"validation poses against the true robot: mean (\S+) mm")


@dataclass
class Outcome:
    """What the runs of one plan gave, seed by seed."""

    completed: int = 0
    z: list[float] = field(default_factory=list)
    mean_mm: dict[int, float] = field(default_factory=dict)
    live_vs_bag: list[float] = field(default_factory=list)
    """The largest |live - bag| of a run's parameters, in stds."""
    swept_again: int = 0
    """Sweeps the sequencer swept again (their stream broke or stopped early)."""


def _busy() -> None:
    while True:
        pass


def _z(document: dict[str, Any], seed: int, plan_path: Path) -> dict[str, float]:
    """Each parameter's error/std against the truth the campaign of `seed` simulated, in its gauge, and the
    clock offset's against the simulated one."""
    robot_path = shipped_robot_file(("revolute", "revolute"))
    truth = simulated_truth(read_robot(robot_path), robot_path, np.random.default_rng(seed))
    model = decode_calibration(dict(document), "calibration").model
    plan, _ = read_plan(plan_path)
    truth_here = express_in_gauge_of(truth, model, validation_plan(plan, 300, np.random.default_rng(0)).q)
    z = {name: (entry["value"] - truth_here.parameters[name]) / entry["std"]
         for name, entry in document["parameters"].items() if entry.get("std")}  # fmt: skip
    offset = document.get("time_offset")
    if offset and offset.get("std"):
        z["time_offset"] = (offset["value"] - OFFSET_MS * 1e-3) / offset["std"]
    return z


def _live_vs_bag(bag: Path, live: dict[str, Any], directory: Path) -> float:
    out = directory / f"{bag.name}.from_bag.yaml"
    run = subprocess.run([sys.executable, "-m", "scara_cpa_ros.cli.main", "identify", str(bag), "--output", str(out)],
                         capture_output=True, text=True, check=False)  # fmt: skip
    if run.returncode != 0:
        return float("inf")
    from_bag = yaml.safe_load(out.read_text())["parameters"]
    return max(abs(e["value"] - from_bag[n]["value"]) / e["std"] for n, e in live["parameters"].items() if e.get("std"))


def _campaign(directory: Path, name: str, plan: Path, seed: int, outcome: Outcome) -> str:
    elapsed, run = timed_run(
        [sys.executable, "-m", "scara_cpa_ros.cli.main", "campaign", "--no-verify", "--plan", str(plan),
         "--bag-directory", str(directory), "--name", name, "--seed", str(seed),
         "--tracker-clock-offset-ms", str(OFFSET_MS), "--registry", str(directory / "registry.sqlite")]
    )  # fmt: skip
    if run.returncode != 0:
        return f"FAILED in {elapsed:.0f} s: {(run.stderr.strip().splitlines() or ['?'])[-1]}"
    outcome.completed += 1
    again = (run.stdout + run.stderr).count("sweeping it again")
    outcome.swept_again += again
    live = yaml.safe_load((directory / f"{name}.calibration.yaml").read_text())
    z = _z(live, seed, plan)
    outcome.z += z.values()
    mean = _MEAN.search(run.stdout)
    if mean:
        outcome.mean_mm[seed] = float(mean.group(1))
    line = f"{elapsed:.0f} s, worst |error/std| {max(abs(v) for v in z.values()):.2f}, mean {mean and mean.group(1)} mm"
    line += f", {again} sweeps swept again" if again else ""
    if read_plan(plan)[0].continuous:
        outcome.live_vs_bag.append(_live_vs_bag(directory / name, live, directory))
        line += f", live - bag at most {outcome.live_vs_bag[-1]:.4f} std"
    return line


def _swept_times(plan: Path, times: int, out: Path) -> Path:
    """The plan with each of its distinct continuous sweeps swept `times` times in a row, written to `out`."""
    document = yaml.safe_load(plan.read_text())
    distinct = list({yaml.safe_dump(s, sort_keys=True): s for s in document["sweeps"]}.values())
    document["sweeps"] = [s for s in distinct for _ in range(times)]
    out.write_text(yaml.safe_dump(document, sort_keys=False))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1-10", help="a seed or a range, e.g. 1-10")
    parser.add_argument("--load", type=int, default=2, help="busy processes beside the campaigns")
    parser.add_argument("--directory", type=Path, help="where the bags and logs go (default: a temporary one)")
    parser.add_argument("--sweeps", type=int, help="sweeps of each range (default: the plans' own, six)")
    args = parser.parse_args()
    print(f"machine: {machine()}; {args.load} busy processes beside; tracker clock {OFFSET_MS:g} ms ahead")
    load = [multiprocessing.Process(target=_busy, daemon=True) for _ in range(args.load)]
    for process in load:
        process.start()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            directory = args.directory or Path(tmp)
            directory.mkdir(parents=True, exist_ok=True)
            designed = directory / "designed_continuous_plan.yaml"
            robot = str(config_file("paper_robot.yaml"))
            times = [] if args.sweeps is None else ["--sweeps", str(args.sweeps)]
            subprocess.run([sys.executable, "-m", "scara_cpa_ros.cli.main", "plan", robot, "-o", str(designed),
                            "--continuous", *times], check=True, capture_output=True)  # fmt: skip
            shipped = config_file("paper_continuous_plan.yaml")
            if args.sweeps is not None:
                shipped = _swept_times(shipped, args.sweeps, directory / "shipped_continuous_plan.yaml")
            plans = {"shipped continuous": shipped, "designed continuous": designed,
                     "stopped (56 stops)": config_file("paper_plan.yaml")}  # fmt: skip
            outcomes = {label: Outcome() for label in plans}
            seeds = seed_range(args.seeds)
            for seed in seeds:
                for k, (label, plan) in enumerate(plans.items()):
                    print(f"seed {seed}, {label}: {_campaign(directory, f's{seed}_{k}', plan, seed, outcomes[label])}",
                          flush=True)  # fmt: skip
    finally:
        for process in load:
            process.kill()
    stopped = outcomes["stopped (56 stops)"].mean_mm
    for label, outcome in outcomes.items():
        z, means = np.array(outcome.z or [np.nan]), np.array(list(outcome.mean_mm.values()) or [np.nan])
        print(f"{label}: {outcome.completed} of {len(seeds)} completed; worst |error/std| {np.max(np.abs(z)):.2f}, "
              f"RMS error/std {np.sqrt(np.mean(z**2)):.2f}; prediction mean {means.mean():.4f} mm (spread "
              f"{means.min():.4f}-{means.max():.4f})")  # fmt: skip
        if outcome.live_vs_bag:
            print(
                f"  live - identify BAG: at most {max(outcome.live_vs_bag):.4f} std; {outcome.swept_again} sweeps "
                "swept again"
            )
        ratios = [outcome.mean_mm[s] / stopped[s] for s in outcome.mean_mm if s in stopped]
        if ratios and label != "stopped (56 stops)":
            print(
                f"  mean prediction / the stopped campaign's, per seed: {', '.join(f'{r:.2f}' for r in ratios)} "
                f"(at most half in {sum(r <= 0.5 for r in ratios)} of {len(ratios)})"
            )


if __name__ == "__main__":
    main()

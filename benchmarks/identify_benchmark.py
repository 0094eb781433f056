"""Times identification, the Monte Carlo and the planner against the targets of issue 11, and prints the figures.

In process: cpa and vector on 56, 10^3 and 10^5 simulated points. Through the command line (a process
each, CSV reading included, peak resident memory from wait4): cpa and vector on 10^5 points, vector on
10^6. Then 1000 Monte Carlo re-identifications of the paper's plan, and a plan designed for each
shipped robot.

Run: .venv/bin/python benchmarks/identify_benchmark.py
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import points_csv_text
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.monte_carlo import TrackerMpe, monte_carlo
from scara_cpa_ros.planning.design import design
from scara_cpa_ros.planning.observability import PlanEvaluator
from scara_cpa_ros.robot.robot_file import read_robot
from scara_cpa_ros.sequencing.plan import sweep_plan
from scara_cpa_ros.sequencing.plan_file import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign

SCARA_CPA = Path(sys.executable).with_name("scara-cpa")


def _plan(count: int):
    if count == 56:
        return paper_plan()
    half = count // 2
    return sweep_plan(
        ("revolute", "revolute"),
        np.deg2rad([50.0, -30.0]),
        {1: np.deg2rad(np.linspace(-15, 90, half)), 2: np.deg2rad(np.linspace(-100, 30, count - half))},
    )


def timed_run(command: list[str]) -> tuple[float, subprocess.CompletedProcess[str]]:
    """A command run to its end, its output captured (no terminal: plain progress lines), and its wall time, s."""
    started = time.monotonic()
    run = subprocess.run(command, capture_output=True, text=True, stdin=subprocess.DEVNULL,
                         env={**os.environ, "TERM": "dumb"})  # fmt: skip
    return time.monotonic() - started, run


def seed_range(text: str) -> list[int]:
    """The seeds of --seeds: one, or a range such as 1-10."""
    low, _, high = text.partition("-")
    return list(range(int(low), int(high or low) + 1))


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next(line.split(":", 1)[1].strip() for line in info if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    versions = f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}"
    return f"{cpu}, {os.cpu_count()} cores, {versions}"


def _command(*args: str) -> tuple[float, float]:
    """Wall time (s) and peak resident memory (MiB) of one scara-cpa process."""
    started = time.perf_counter()
    process = subprocess.Popen([str(SCARA_CPA), *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.perf_counter() - started
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"scara-cpa {' '.join(args)} failed: {process.stderr.read().decode()}")
    return elapsed, usage.ru_maxrss / 1024


def main() -> None:
    print(f"machine: {machine()}")
    rng = np.random.default_rng(0)
    truth = defective(paper_truth(), rng)
    print("in process, identify() (best of runs):")
    print(f"{'points':>8} {'method':<7} {'seconds':>9} {'runs':>5}")
    for count in (56, 1_000, 100_000):
        points = simulate_campaign(truth, _plan(count), rng)
        for method in ("cpa", "vector"):
            runs = 5 if count < 100_000 else 2
            times = []
            for _ in range(runs):
                start = time.perf_counter()
                identify(points, method)
                times.append(time.perf_counter() - start)
            print(f"{len(points):>8} {method:<7} {min(times):>9.4f} {runs:>5}")

    print("command line, scara-cpa identify POINTS.csv (CSV reading, outlier test and report included):")
    with tempfile.TemporaryDirectory() as folder:
        paths = {}
        for count in (100_000, 1_000_000):
            paths[count] = Path(folder) / f"points_{count}.csv"
            paths[count].write_text(points_csv_text(simulate_campaign(truth, _plan(count), rng)))
        figures = {}
        for count, method in ((100_000, "cpa"), (100_000, "vector"), (1_000_000, "vector")):
            figures[count, method] = _command("identify", str(paths[count]), "--method", method)
            seconds, mib = figures[count, method]
            print(f"{count:>8} {method:<7} {seconds:>7.2f} s  peak {mib:>6.0f} MiB")
    ratio = figures[100_000, "vector"][0] / figures[100_000, "cpa"][0]
    seconds, mib = figures[1_000_000, "vector"]
    print(f"vector / cpa at 10^5 points: {ratio:.2f} (target <= 1.5)")
    print(f"10^6 points: {seconds:.1f} s (target <= 15), {mib / 1024:.2f} GiB (target <= 1.5)")

    points = simulate_campaign(truth, paper_plan(), rng)
    result = identify(points, "vector")
    start = time.perf_counter()
    monte_carlo(result, points, 1000, TrackerMpe(), np.random.default_rng(1))
    print(
        f"1000 Monte Carlo re-identifications of the paper's plan: {time.perf_counter() - start:.2f} s (target <= 10)"
    )

    for robot_file, stops in (("paper_robot.yaml", 56), ("four_axis_robot.yaml", 100)):
        robot = read_robot(config_file(robot_file))
        start = time.perf_counter()
        design(robot, PlanEvaluator(robot), stops)
        print(f"plan designed for {robot.name}, {stops} stops: {time.perf_counter() - start:.1f} s (target <= 30)")


if __name__ == "__main__":
    main()

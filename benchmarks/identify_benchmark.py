"""Times identification (cpa and vector) for 56, 10^3 and 10^5 simulated points and prints the figures.

Run: .venv/bin/python benchmarks/identify_benchmark.py
"""

from __future__ import annotations

import os
import platform
import time

import numpy as np
import scipy

from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.sequencing.plan import sweep_plan
from scara_cpa_ros.sequencing.plan_file import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign


def _plan(count: int):
    if count == 56:
        return paper_plan()
    half = count // 2
    return sweep_plan(
        ("revolute", "revolute"),
        np.deg2rad([50.0, -30.0]),
        {1: np.deg2rad(np.linspace(-15, 90, half)), 2: np.deg2rad(np.linspace(-100, 30, count - half))},
    )


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            cpu = next(line.split(":", 1)[1].strip() for line in info if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    versions = f"Python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__}"
    return f"{cpu}, {os.cpu_count()} cores, {versions}"


def main() -> None:
    print(f"machine: {machine()}")
    print(f"{'points':>8} {'model':<7} {'best of runs (s)':>17} {'runs':>5}")
    rng = np.random.default_rng(0)
    truth = defective(paper_truth(), rng)
    for count in (56, 1_000, 100_000):
        points = simulate_campaign(truth, _plan(count), rng)
        for method in ("cpa", "vector"):
            runs = 5 if count < 100_000 else 2
            times = []
            for _ in range(runs):
                start = time.perf_counter()
                identify(points, method)
                times.append(time.perf_counter() - start)
            print(f"{len(points):>8} {method:<7} {min(times):>17.4f} {runs:>5}")


if __name__ == "__main__":
    main()

"""Times the start of each node's Python, as ros2 run and a campaign start it: its modules imported in a fresh
interpreter (the best of five), beside a bare interpreter and numpy; and whether it imports scipy.

A campaign starts five to seven nodes, the test suite some hundreds: this is what each start costs before rclpy
is initialised.

Run: .venv/bin/python benchmarks/node_start_benchmark.py
"""

from __future__ import annotations

import platform
import subprocess
import sys
import time

from scara_cpa_ros.graph import NODES

RUNS = 5


def _best_s(code: str) -> float:
    best = float("inf")
    for _ in range(RUNS):
        started = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
        best = min(best, time.perf_counter() - started)
    return best


def main() -> None:
    print(f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, best of {RUNS}")
    # Set, no module is byte-compiled at import: only what the venv was installed with is (scripts/venv.sh).
    print(f"PYTHONDONTWRITEBYTECODE: {'set' if sys.flags.dont_write_bytecode else 'not set'}")
    print(f"bare interpreter: {_best_s('pass'):.2f} s; numpy: {_best_s('import numpy'):.2f} s")
    for node in NODES:
        module = f"scara_cpa_ros.nodes.{node}"
        scipy = subprocess.run(
            [sys.executable, "-c", f"import sys, {module}; print(any(m.startswith('scipy') for m in sys.modules))"],
            capture_output=True, text=True, check=True, timeout=120,
        ).stdout.strip()  # fmt: skip
        print(f"{node:15s} {_best_s(f'import {module}'):.2f} s{'  (scipy)' if scipy == 'True' else ''}")


if __name__ == "__main__":
    main()

#!/usr/bin/env bash
# The test suite: lint and type checks, then every test (ROS tests included, two at a time), from a fresh .venv if needed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$root/scripts/venv.sh"
cd "$root"
.venv/bin/ruff check .
.venv/bin/ruff format --check .
.venv/bin/mypy
# One BLAS thread a process (as the graph gives its nodes: graph.processes.BLAS_THREADS): two workers share two
# cores, and OpenBLAS's threads spin while they wait for a core (an identification beside a busy process took 4
# times as long with two).
export OPENBLAS_NUM_THREADS=1
# Two workers (pytest-xdist): the graph tests mostly wait on simulated time, each on a ROS domain of its own;
# the tests of one module fixture on one worker (conftest.py), so that each campaign fixture runs once.
# The 20 slowest printed at the end: where the suite's minutes go.
exec .venv/bin/python -m pytest -p no:cacheprovider --timeout=600 -n 2 --dist loadgroup --durations=20 "$@" test

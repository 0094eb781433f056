"""The main job's wall time: `./scripts/campaign.sh` (the venv already set up) as a newcomer runs it, the whole
pipeline (56 stops, identification, the 30-cycle ISO 9283 pose test, the report), each run on a domain of
its own into a temporary bag directory; and, beside it, the same campaign at time scale 1 (real time).

.venv/bin/python benchmarks/main_job_benchmark.py [--runs N] [--real-time]
"""

from __future__ import annotations

import argparse
import re
import tempfile
from pathlib import Path

from identify_benchmark import machine, timed_run

ROOT = Path(__file__).resolve().parents[1]


def _campaign(bags: Path, name: str, *options: str) -> tuple[float, str]:
    """The wall time of one campaign (the command's whole life) and what it printed."""
    elapsed, run = timed_run([str(ROOT / "scripts" / "campaign.sh"), "--bag-directory", str(bags), "--name", name,
                              *options])  # fmt: skip
    if run.returncode != 0:
        raise SystemExit(f"the campaign failed (exit {run.returncode}): {run.stderr.strip().splitlines()[-1:]}")
    return elapsed, run.stdout


def _line(label: str, elapsed: float, output: str) -> str:
    scale = re.search(r"time scale (\S+),", output)
    report = re.search(r"made in ([0-9.]+) s", output)
    stops = re.search(r"(\d+) stops, time scale", output)
    return (f"{label}: {elapsed:.1f} s of wall time (time scale {scale.group(1) if scale else '?'}, "
            f"{stops.group(1) if stops else '?'} stops + the pose test, report made in "
            f"{report.group(1) if report else '?'} s)")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--real-time", action="store_true", help="also run it once at time scale 1 (about 5 min)")
    args = parser.parse_args()
    print(f"machine: {machine()}")
    with tempfile.TemporaryDirectory() as bags:
        times = []
        for k in range(args.runs):
            elapsed, output = _campaign(Path(bags), f"run{k}")
            times.append(elapsed)
            print(_line(f"main job, run {k + 1}", elapsed, output), flush=True)
        print(f"main job: best {min(times):.1f} s, worst {max(times):.1f} s of {args.runs} runs (target: 90 s)")
        if args.real_time:
            elapsed, output = _campaign(Path(bags), "real_time", "--time-scale", "1")
            print(_line("the same campaign in real time", elapsed, output))
            print(f"ratio, real time / main job: {elapsed / min(times):.1f}")


if __name__ == "__main__":
    main()

"""The joint errors' calibration on the graph over seeds: `scara-cpa campaign --no-verify` of the two-speed continuous
plan (scara_cpa_ros/config/paper_joint_errors_plan.yaml) on the simulated arm with its joint errors (the default),
identified live with `--joint-errors auto`; each run on a domain of its own into a temporary bag directory. Prints,
per seed, the prediction error at the campaign's 500 validation poses (each joint approached from a side the
prediction is told) and the share of their coordinates within the calibration's 2u, the order `auto` chose, the
take-up travels the plan's reversal test told, and the wall time; then the mean error and the share over the seeds.

.venv/bin/python benchmarks/joint_errors_graph_benchmark.py [--seeds 1-10]
"""

from __future__ import annotations

import argparse
import re
import tempfile
from pathlib import Path

import yaml
from identify_benchmark import machine, seed_range, timed_run

ROOT = Path(__file__).resolve().parents[1]
PLAN = ROOT / "scara_cpa_ros" / "config" / "paper_joint_errors_plan.yaml"
_PREDICTION = re.compile(r"validation poses against the true robot: mean (\S+) mm, max (\S+) mm; 2u holds (\d+)%")


_TRUTH_ROW = re.compile(r"^(take_up\d+)\s+(\S+) rad\s+(\S+)\s+(\S+)\s+(\S+)$", re.MULTILINE)
"""A take-up travel's row of the campaign's table beside the truth: value, unit, std, true, error/std."""


def _order(calibration: Path) -> int:
    """The highest harmonic the calibration fitted (0: none)."""
    parameters = yaml.safe_load(calibration.read_text())["parameters"]
    return max((int(re.sub(r"^te\d+[cs]", "", n)) for n in parameters if re.match(r"^te\d+[cs]\d+$", n)), default=0)


def _take_up(stdout: str) -> tuple[str, list[float]]:
    """The take-up travels the campaign's calibration carries, as its table beside the truth gives them, and each
    one's error over its std."""
    rows = _TRUTH_ROW.findall(stdout)
    said = ", ".join(f"{n} {float(v) * 1e3:.2f} +/- {float(s) * 1e3:.2f} mrad (true {float(t) * 1e3:.2f}, {r} std)"
                     for n, v, s, t, r in rows)  # fmt: skip
    return said or "no take-up", [float(r) for *_, r in rows]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1-10", help="a seed or a range, e.g. 1-10")
    args = parser.parse_args()
    print(f"machine: {machine()}; plan {PLAN.name}, --joint-errors auto")
    means, shares, errors_over_std = [], [], []
    with tempfile.TemporaryDirectory() as bags:
        for seed in seed_range(args.seeds):
            command = [str(ROOT / ".venv" / "bin" / "scara-cpa"), "campaign", "--no-verify", "--plan", str(PLAN),
                       "--bag-directory", bags, "--name", f"seed{seed}", "--seed", str(seed),
                       "--registry", str(Path(bags) / "registry.sqlite")]  # fmt: skip
            elapsed, run = timed_run(command)
            found = _PREDICTION.search(run.stdout)
            if run.returncode != 0 or found is None:
                raise SystemExit(f"seed {seed}: the campaign failed (exit {run.returncode}): {run.stderr[-400:]}")
            mean, largest, share = float(found.group(1)), float(found.group(2)), int(found.group(3))
            means.append(mean)
            shares.append(share)
            order = _order(Path(bags) / f"seed{seed}.calibration.yaml")
            take_up, ratios = _take_up(run.stdout)
            errors_over_std += ratios
            print(f"seed {seed}: prediction mean {mean:.4f} mm, max {largest:.4f} mm; 2u holds {share} %; "
                  f"auto chose order {order}; {take_up}; {elapsed:.0f} s", flush=True)  # fmt: skip
    rms = (sum(r * r for r in errors_over_std) / max(len(errors_over_std), 1)) ** 0.5
    print(f"over {len(means)} seeds: mean {sum(means) / len(means):.4f} mm; 2u holds {min(shares)}-{max(shares)} % "
          f"a seed, {sum(shares) / len(shares):.0f} % on average; {len(errors_over_std)} take-up travels told, "
          f"error/std RMS {rms:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()

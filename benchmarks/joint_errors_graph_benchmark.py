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


def _order(calibration: Path) -> tuple[int, str]:
    """The highest harmonic the calibration fitted (0: none), and the take-up travels it carries (mrad)."""
    parameters = yaml.safe_load(calibration.read_text())["parameters"]
    order = max((int(re.sub(r"^te\d+[cs]", "", n)) for n in parameters if re.match(r"^te\d+[cs]\d+$", n)), default=0)
    take_up = ", ".join(f"{n} {p['value'] * 1e3:.2f} +/- {p['std'] * 1e3:.2f} mrad" for n, p in parameters.items()
                        if n.startswith("take_up"))  # fmt: skip
    return order, take_up or "no take-up"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1-10", help="a seed or a range, e.g. 1-10")
    args = parser.parse_args()
    print(f"machine: {machine()}; plan {PLAN.name}, --joint-errors auto")
    means, shares = [], []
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
            order, take_up = _order(Path(bags) / f"seed{seed}.calibration.yaml")
            print(f"seed {seed}: prediction mean {mean:.4f} mm, max {largest:.4f} mm; 2u holds {share} %; "
                  f"auto chose order {order}; {take_up}; {elapsed:.0f} s", flush=True)  # fmt: skip
    print(f"over {len(means)} seeds: mean {sum(means) / len(means):.4f} mm; 2u holds {min(shares)}-{max(shares)} % "
          f"a seed, {sum(shares) / len(shares):.0f} % on average")  # fmt: skip


if __name__ == "__main__":
    main()

"""What weighting each reading by the covariance its tracker states buys (generalized least squares, issue 27).

For a tracker 2, 5, 7 and 10 m from the robot (the paper's line of sight), over seeds: the paper's 56 stops on a
defective robot, measured with a tracker whose angle noise is 1e-5 rad (at 10 m, 100 um across the beam against
12.5 um along it), identified unweighted and weighted by each reading's stated covariance; prints the mean
prediction error at 200 held-out poses and how often 2u covers the truth, both ways.

.venv/bin/python benchmarks/weighting_benchmark.py [--seeds 20]
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np
from identify_benchmark import machine
from scipy.spatial.transform import RigidTransform

from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.sequencing.plan_file import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign, validation_plan
from scara_cpa_ros.sim.instruments import TrackerNoise

DISTANCES_M = (2.0, 5.0, 7.0, 10.0)
TRACKER = TrackerNoise(angle_std_rad=1e-5)


def _run(seed: int, distance_m: float) -> dict[bool, tuple[float, int, int]]:
    """Both fits of one robot: the mean prediction error (m), coordinates covered by 2u, coordinates."""
    rng = np.random.default_rng(seed)
    truth = defective(paper_truth(), rng)
    base = truth.T_tracker_base
    along = base.translation / np.linalg.norm(base.translation)
    truth = truth.with_base(RigidTransform.from_components(along * distance_m, base.rotation))
    plan = paper_plan()
    points = simulate_campaign(truth, plan, rng, tracker=TRACKER)
    q = validation_plan(plan, 200, rng).q
    out = {}
    for weighted in (False, True):
        given = replace(points, covariance=TRACKER.covariance(points.p_tracker)) if weighted else points
        result = identify(given, "vector")
        error = np.abs(result.model.target_in_tracker(q) - truth.target_in_tracker(q))
        covered = int((error <= 2 * position_std(result.model, result.covariance, q)).sum())
        out[weighted] = (float(np.linalg.norm(error, axis=1).mean()), covered, error.size)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    args = parser.parse_args()
    print(f"machine: {machine()}; {args.seeds} robots a distance, the paper's 56 stops, angle noise 1e-5 rad")
    for distance in DISTANCES_M:
        runs = [_run(seed, distance) for seed in range(args.seeds)]
        line = [f"tracker at {distance:g} m:"]
        for weighted, name in ((False, "unweighted"), (True, "weighted")):
            mean = np.mean([r[weighted][0] for r in runs]) * 1e3
            coverage = sum(r[weighted][1] for r in runs) / sum(r[weighted][2] for r in runs)
            line.append(f"{name} {mean:.4f} mm, 2u covers {coverage:.1%};")
        ratios = [r[True][0] / r[False][0] for r in runs]
        line.append(f"weighted / unweighted per robot {min(ratios):.2f}-{max(ratios):.2f} (mean {np.mean(ratios):.2f})")
        print(" ".join(line))


if __name__ == "__main__":
    main()

"""Joint errors beyond geometry, offline: the paper's arm with harmonic-drive errors (sim.joint_errors: orders 1-3
of 10-40 urad, lost motion 60-80 urad wide, and the shipped description's gear ratios' ripple, which the model
does not describe), measured by the two-speed continuous plan
(scara_cpa_ros/config/paper_joint_errors_plan.yaml), identified with `--joint-errors none`, `3` and `auto`.

Prints, per seed and over the seeds: the mean and largest prediction error at 500 poses within the swept ranges,
each approached from a random direction the predictor is told, with and without the terms; the share of
coordinates within 2u; the order auto chose; each take-up travel the plan's reversal test told (`--joint-errors
3`), its error over its std; the mean error at 500 poses each approached after a reversal, 0.2-6 mrad before it,
with the take-up and with the lost motion as a step; and, once, the time and peak memory of one identification at
10^6 continuous readings with the terms (`--readings`).

.venv/bin/python benchmarks/joint_errors_benchmark.py [--seeds 1-10] [--rate-hz 200] [--readings 1000000]
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np
from identify_benchmark import machine, seed_range

from scara_cpa_ros.config import config_file
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.joint_error_choice import supported_order
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign, validation_plan
from scara_cpa_ros.sim.joint_errors import JointErrors

OFFSET_S = 3.7e-3


def _figures(result, truth, errors: JointErrors, q: np.ndarray, direction: np.ndarray) -> tuple[float, float, float]:
    """Mean and largest error (mm) at poses q approached in `direction`, and the share within 2u."""
    true = truth.target_in_tracker(errors.output(q, direction * [j.lost_motion for j in errors.joints]))
    error = result.model.target_in_tracker(result.model.approached(q, direction)) - true
    distance = np.linalg.norm(error, axis=1) * 1e3
    inside = float(np.mean(np.abs(error) <= 2 * position_std(result.model, result.covariance, q, direction=direction)))
    return float(distance.mean()), float(distance.max()), inside


def _after_reversal(result, truth, errors: JointErrors, q: np.ndarray, rng: np.random.Generator) -> tuple[float, float]:
    """Mean error (mm) at poses q each joint reaches after a travel of 0.2-6 mrad from a reversal (a long leg
    before it), a random way, predicted with the calibration's take-up travels, and with none (a step)."""
    direction = np.sign(rng.uniform(-1, 1, q.shape))
    travel = rng.uniform(2e-4, 6e-3, q.shape)
    lost, take_up = (np.array([getattr(j, name) for j in errors.joints]) for name in ("lost_motion", "take_up"))
    true = truth.target_in_tracker(errors.output(q, direction * lost * (1 - 2 * np.exp(-travel / take_up))))
    step = result.model.with_parameters(**{n: 0.0 for n in result.model.parameters if n.startswith("take_up")})
    errors_mm = (np.linalg.norm(m.target_in_tracker(m.approached(q, direction, travel)) - true, axis=1).mean() * 1e3
                 for m in (result.model, step))  # fmt: skip
    with_take_up, as_step = (float(e) for e in errors_mm)
    return with_take_up, as_step


def _take_up(result, errors: JointErrors) -> list[tuple[int, float, float]]:
    """Each take-up travel told: its joint, value (rad) and error over its std."""
    told = []
    for k, joint in enumerate(errors.joints, start=1):
        if f"take_up{k}" in result.model.parameters:
            value, std = result.model.parameters[f"take_up{k}"], result.std[f"take_up{k}"]
            told.append((k, value, (value - joint.take_up) / std))
    return told


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1-10", help="a seed or a range, e.g. 1-10")
    parser.add_argument("--rate-hz", type=float, default=200.0, help="the tracker's stream rate simulated")
    parser.add_argument("--readings", type=int, default=1_000_000, help="readings of the timed identification")
    args = parser.parse_args()
    plan, _ = read_plan(config_file("paper_joint_errors_plan.yaml"))
    ratios = read_robot(shipped_robot_file(plan.joint_types)).gear_ratios
    print(f"machine: {machine()}; plan paper_joint_errors_plan.yaml at {args.rate_hz:g} Hz")
    rows, ratios_told = [], []
    for seed in seed_range(args.seeds):
        rng = np.random.default_rng(seed)
        truth = defective(paper_truth(), rng)
        errors = JointErrors.drawn(truth.joint_types, np.random.default_rng(1000 + seed), ratios)
        points = simulate_campaign(truth, plan, rng, time_offset_s=OFFSET_S, rate_hz=args.rate_hz,
                                   joint_errors=errors)  # fmt: skip
        q = validation_plan(plan, 500, rng).q
        direction = np.sign(rng.uniform(-1, 1, q.shape))
        none = _figures(identify(points, "vector"), truth, errors, q, direction)
        result = identify(points, "vector", joint_errors=3)
        three = _figures(result, truth, errors, q, direction)
        reversal = _after_reversal(result, truth, errors, q, rng)
        order, _ = supported_order(points, 8)
        rows.append((*none, *three, order, *reversal))
        told = _take_up(result, errors)
        ratios_told += [ratio for _, _, ratio in told]
        said = ", ".join(f"take_up{k} {value * 1e3:.2f} mrad ({ratio:+.2f} std)" for k, value, ratio in told) or "none"
        print(f"seed {seed}: none mean {none[0]:.4f} max {none[1]:.4f} mm, 2u {none[2]:.0%}; --joint-errors 3 mean "
              f"{three[0]:.4f} max {three[1]:.4f} mm, 2u {three[2]:.0%}; auto chose {order}; take-up told: {said}; "
              f"after a reversal {reversal[0]:.4f} mm, as a step {reversal[1]:.4f}", flush=True)  # fmt: skip
    table = np.array(rows)
    print(f"take-up travels told: {len(ratios_told)} of {2 * len(rows)}, error/std RMS "
          f"{np.sqrt(np.mean(np.square(ratios_told))) if ratios_told else float('nan'):.2f}; after a reversal mean "
          f"{table[:, 7].mean():.4f} mm with them, {table[:, 8].mean():.4f} as a step")  # fmt: skip
    print(f"over {len(rows)} seeds: none mean {table[:, 0].mean():.4f} mm (max {table[:, 1].max():.4f}), "
          f"--joint-errors 3 mean {table[:, 3].mean():.4f} mm (max {table[:, 4].max():.4f}); ratio "
          f"{table[:, 3].mean() / table[:, 0].mean():.2f}; within 2u {table[:, 2].mean():.0%} and "
          f"{table[:, 5].mean():.0%}; auto chose {sorted({int(k) for k in table[:, 6]})}")  # fmt: skip
    # Timed on the arm of the first seed, whose reversal test tells joint 1's take-up: the slower fit.
    rate = 1000.0 * args.readings / plan.readings(1000.0)
    seed = seed_range(args.seeds)[0]
    rng = np.random.default_rng(seed)
    truth = defective(paper_truth(), rng)
    errors = JointErrors.drawn(truth.joint_types, np.random.default_rng(1000 + seed), ratios)
    points = simulate_campaign(truth, plan, rng, time_offset_s=OFFSET_S, rate_hz=rate, joint_errors=errors)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    started = time.perf_counter()
    result = identify(points, "vector", joint_errors=3)
    elapsed = time.perf_counter() - started
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    take_up = ", ".join(n for n in result.model.parameters if n.startswith("take_up")) or "no take-up"
    print(f"identify --joint-errors 3 at {len(points)} readings (seed {seed}, fitting {take_up}): {elapsed:.1f} s, "
          f"peak memory {peak / 2**20:.2f} GiB (before it {before / 2**20:.2f} GiB)")  # fmt: skip


if __name__ == "__main__":
    main()

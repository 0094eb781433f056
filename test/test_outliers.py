"""Outliers found by the fit itself: the rates at which a clean campaign loses a point, and a 0.2 mm
error on one point is caught (data snooping, outliers.FALSE_ALARM)."""

from __future__ import annotations

import numpy as np
import pytest

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.identification.outliers import largest_outlier
from scara_cpa_ros.identification.quarantine import identify_robustly
from scara_cpa_ros.sequencing.plan_file import four_axis_plan, paper_plan
from scara_cpa_ros.sim.campaign import defective, four_axis_truth, paper_truth, simulate_campaign

SIMULATIONS = 120


def _campaign(seed: int, robot, plan) -> tuple[PointSet, np.random.Generator]:
    rng = np.random.default_rng(5000 + seed)
    return simulate_campaign(defective(robot(), rng), plan, rng), rng


@pytest.mark.parametrize(("robot", "plan"), [(paper_truth, paper_plan), (four_axis_truth, four_axis_plan)])
def test_clean_campaigns_keep_their_points_and_a_0_2_mm_error_is_caught(robot, plan):
    plan = plan()
    false_alarms = caught = 0
    for seed in range(SIMULATIONS):
        points, rng = _campaign(seed, robot, plan)
        false_alarms += largest_outlier(points) is not None
        wrong = int(rng.integers(len(points)))
        error = rng.normal(size=3)
        p_tracker = points.p_tracker.copy()
        p_tracker[wrong] += 0.2e-3 * error / np.linalg.norm(error)
        outlier = largest_outlier(PointSet.from_arrays(points.sweep, points.q, p_tracker, points.joint_types))
        caught += outlier is not None and outlier.index == wrong
    print(f"{robot.__name__}: {len(plan)} stops, {SIMULATIONS} simulations: clean ones with a point set aside "
          f"{false_alarms / SIMULATIONS:.1%}, a 0.2 mm error caught {caught / SIMULATIONS:.1%}")  # fmt: skip
    assert false_alarms / SIMULATIONS <= 0.01
    assert caught / SIMULATIONS >= 0.95


def test_an_error_the_sweep_limits_let_through_is_set_aside_and_named(paper_points):
    """0.6 mm on one point: within the sweeps' 1 mm limits, far beyond the noise."""
    p_tracker = paper_points.p_tracker.copy()
    p_tracker[40, 2] += 0.6e-3
    points = PointSet.from_arrays(paper_points.sweep, paper_points.q, p_tracker, paper_points.joint_types,
                                  paper_points.rows)  # fmt: skip
    outcome = identify_robustly(points, "vector")
    assert [s.row for s in outcome.set_aside] == [int(paper_points.rows[40])]
    aside = outcome.set_aside[0]
    assert aside.sweep == 2 and 0.4e-3 < aside.residual_m < 0.7e-3
    assert "times the noise that the fit without it estimates" in aside.reason
    clean = identify_robustly(paper_points, "vector").identification
    for name, value in outcome.identification.model.parameters.items():
        std = clean.std[name]
        assert std == 0 or abs(value - clean.model.parameters[name]) < 2 * std, name


def test_the_papers_points_are_all_kept(paper_points):
    assert identify_robustly(paper_points, "vector").set_aside == ()

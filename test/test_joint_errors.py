"""Joint errors beyond geometry identified: each revolute joint's transmission error (harmonics of its angle) and
lost motion, from continuous sweeps at two speeds; carried by a version-2 calibration and applied by its readers."""

from __future__ import annotations

from dataclasses import astuple

import numpy as np
import pytest
import yaml

from scara_cpa_ros.cli.campaign_nodes import with_joint_errors
from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import points_csv_text
from scara_cpa_ros.errors import IdentifiabilityError, ScaraCpaError
from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.identification.cpa import cpa
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.identification.joint_error_choice import supported_order
from scara_cpa_ros.identification.plausibility import plausibility_warnings
from scara_cpa_ros.identification.quarantine import identify_with_joint_errors
from scara_cpa_ros.identification.residuals import residuals
from scara_cpa_ros.identification.reversal_test import REVERSAL_TEST_STOPS, estimate_take_up, reversal_tested
from scara_cpa_ros.identification.uncertainty import position_std
from scara_cpa_ros.model.jacobian import target_columns
from scara_cpa_ros.model.vector_model import is_joint_error_name
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.sequencing import read_plan
from scara_cpa_ros.sequencing.plan_file import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign, validation_plan
from scara_cpa_ros.sim.joint_errors import (
    JointErrors,
    OutputSide,
    seeded,
    simulated_errors,
    simulated_names,
    simulated_values,
)

TWO_SPEEDS = config_file("paper_joint_errors_plan.yaml")
OFFSET_S = 3.7e-3


def _campaign(seed: int, plan, joint_errors: bool = True, rate_hz: float = 200.0):
    rng = np.random.default_rng(seed)
    truth = defective(paper_truth(), rng)
    errors = JointErrors.drawn(truth.joint_types, np.random.default_rng(1000 + seed)) if joint_errors else None
    points = simulate_campaign(truth, plan, rng, time_offset_s=OFFSET_S, rate_hz=rate_hz, joint_errors=errors)
    return truth, errors, points, rng


def _mean_error_mm(model, truth, errors, q, direction) -> float:
    """At poses q each approached in `direction` (the predictor told it), against the true arm."""
    true_q = q if errors is None else errors.output(q, direction * [j.lost_motion for j in errors.joints])
    predicted = model.target_in_tracker(model.approached(q, direction))
    return float(np.linalg.norm(predicted - truth.target_in_tracker(true_q), axis=1).mean() * 1e3)


def test_two_speeds_identify_the_transmission_error_and_the_lost_motion_and_predict_many_times_better():
    """Measured over seeds 0-5: a mean error of 0.0017 mm with the terms against 0.0220 mm without. With them, what
    is left is the simulator's take-up of each lost motion over 1-3 mrad after a reversal, where the model's is a
    step: a few urad, said where it passes the stated u."""
    plan, _ = read_plan(TWO_SPEEDS)
    truth, errors, points, rng = _campaign(1, plan)
    geometric = identify(points, "vector")
    with_terms = identify(points, "vector", joint_errors=3)
    assert [f.joint for f in geometric.lack_of_fit] == [1, 2]
    assert all(f.structure < 5e-6 < min(g.structure for g in geometric.lack_of_fit) for f in with_terms.lack_of_fit)
    said = [w for w in plausibility_warnings(with_terms) if "leaves structure" in w]
    assert len(said) == len(with_terms.lack_of_fit) and all("to order 3, lost motion) leave" in w for w in said)
    q = validation_plan(plan, 300, rng).q
    direction = np.sign(rng.uniform(-1, 1, q.shape))
    without, with_ = (_mean_error_mm(r.model, truth, errors, q, direction) for r in (geometric, with_terms))
    assert with_ <= 0.3 * without, (with_, without)
    lost, std = with_terms.model.lost_motion, np.array([with_terms.std["lm1"], with_terms.std["lm2"]])
    np.testing.assert_array_less(np.abs(lost - [j.lost_motion for j in errors.joints]), 3 * std)
    assert with_terms.time_offset_s == pytest.approx(OFFSET_S, abs=3 * with_terms.time_offset_std_s)
    assert {"lm1", "lm2", "te1c3", "te2s1"} <= set(with_terms.covariance.names)
    # The residual figures come from the adjustment's residuals: the model's prediction errors at the points.
    for result in (geometric, with_terms):
        again = residuals(result.model, points.at_time_offset(result.time_offset_s))
        for figures, kept in [
            (again.overall, result.residuals.overall),
            *zip(again.per_sweep.values(), result.residuals.per_sweep.values(), strict=True),
        ]:
            assert astuple(figures) == pytest.approx(astuple(kept), rel=1e-9)


def test_lost_motion_at_one_speed_is_refused_by_name():
    plan, _ = read_plan(config_file("paper_continuous_plan.yaml"))
    _, _, points, _ = _campaign(2, plan, rate_hz=100.0)
    with pytest.raises(IdentifiabilityError, match=r"lost motion and the tracker's clock offset cannot be told apart"):
        identify(points, "vector", joint_errors=2)


def test_the_terms_cost_a_geometric_arm_nothing_on_validation():
    """Joint errors off: the terms come out near 0 and cost the predictions under a micrometre, which their u says
    (seeds 1-6: 0.2-1.7 um more, u some 3-4 um against 1.5 without them, 2u holding 93-100 % of the coordinates
    either way)."""
    plan, _ = read_plan(TWO_SPEEDS)
    truth, _, points, rng = _campaign(3, plan, joint_errors=False)
    q = validation_plan(plan, 300, rng).q
    none = identify(points, "vector")
    terms = identify(points, "vector", joint_errors=3)
    zero = np.zeros_like(q)
    assert _mean_error_mm(terms.model, truth, None, q, zero) <= _mean_error_mm(none.model, truth, None, q, zero) + 1e-3
    error = terms.model.target_in_tracker(q) - truth.target_in_tracker(q)
    assert np.mean(np.abs(error) <= 2 * position_std(terms.model, terms.covariance, q, direction=zero)) >= 0.9
    stopped = simulate_campaign(truth, paper_plan(), np.random.default_rng(4))
    assert identify(stopped, "vector", joint_errors=2).lack_of_fit == ()


def test_a_transmission_coefficient_s_column_is_its_harmonic_of_the_joint_s_turn():
    model = paper_truth().with_joint_errors(2, lost_motion=False).with_parameters(te1c1=2e-5, te2s2=-3e-5)
    q = np.random.default_rng(0).uniform(-1, 1, (6, 2))
    columns = dict(target_columns(model, q))
    for name in ("te1c1", "te2s2", "a2", "dtheta2"):
        step = 1e-7
        up, down = (model.with_parameters(**{name: model.parameters[name] + s}) for s in (step, -step))
        numeric = (up.target_in_base(q) - down.target_in_base(q)) / (2 * step)
        np.testing.assert_allclose(columns[name], numeric, atol=1e-8)


@pytest.fixture(scope="module")
def calibrated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("joint_errors")
    plan, _ = read_plan(TWO_SPEEDS)
    _, _, points, _ = _campaign(5, plan, rate_hz=100.0)
    (folder / "points.csv").write_text(points_csv_text(points))
    return folder


def test_a_calibration_with_joint_errors_is_the_latest_version_and_its_readers_apply_them(calibrated, scara_cpa):
    folder = calibrated
    run = scara_cpa("identify", folder / "points.csv", "--joint-errors", "3", "--output", folder / "cal.yaml")
    assert run.code == 0, run.err
    document = yaml.safe_load((folder / "cal.yaml").read_text())
    assert document["format_version"] == 3 and document["parameters"]["lm1"]["unit"] == "rad"
    model = read_calibration(folder / "cal.yaml")
    # Orders 1-3 fitted, and no other: what the simulator's take-up of its lost motion leaves widens the zeros.
    orders = {(joint, order) for joint, _, order, _ in model.transmission}
    assert model.lost_motion.all() and orders == {(k, m) for k in (1, 2) for m in (1, 2, 3)}
    (folder / "joints.csv").write_text("q1_deg,q2_deg\n10,-40\n80,-100\n")
    predicted = scara_cpa("predict", folder / "cal.yaml", folder / "joints.csv")
    assert predicted.code == 0, predicted.err
    rows = [list(map(float, line.split(","))) for line in predicted.out.splitlines()[1:]]
    q = np.deg2rad([[10, -40], [80, -100]])
    np.testing.assert_allclose(np.array(rows)[:, :3], model.target_in_tracker(q) * 1e3, atol=1e-6)
    # The compensated joints put the model's target, transmission error and all, where it was asked.
    (folder / "targets.csv").write_text(
        "x_mm,y_mm,z_mm\n" + "\n".join(",".join(f"{v:.6f}" for v in r[:3]) for r in rows)
    )
    compensated = scara_cpa("compensate", folder / "cal.yaml", folder / "targets.csv")
    assert compensated.code == 0, compensated.err
    joints = np.deg2rad([list(map(float, line.split(",")[:2])) for line in compensated.out.splitlines()[1:]])
    np.testing.assert_allclose(model.target_in_tracker(joints) * 1e3, np.array(rows)[:, :3], atol=1e-4)
    urdf = scara_cpa("urdf", folder / "cal.yaml", folder / "robot.urdf")
    assert urdf.code == 0 and urdf.err.count("warning") == 1 and "URDF cannot carry" in urdf.err
    plain = scara_cpa("identify", folder / "points.csv", "--joint-errors", "none", "--output", folder / "plain.yaml")
    assert plain.code == 0 and "not fitted, 0" in plain.out  # what it leaves is counted, as joint errors at 0
    terms = yaml.safe_load((folder / "plain.yaml").read_text())["parameters"]
    assert {e["value"] for n, e in terms.items() if n.startswith("te")} == {0.0}


def test_auto_chooses_what_held_out_blocks_of_the_sweeps_support(paper_points):
    """Measured over seeds 0-3 at 200 Hz: a geometric arm 0 in every plan; with harmonic-drive errors, order 2
    with the lost motion from two speeds, orders 1-3 of the transmission error alone from one; the paper's 56
    stops of a real arm, order 1."""
    plan, _ = read_plan(TWO_SPEEDS)
    assert supported_order(_campaign(0, plan, joint_errors=False)[2], 8) == (0, True)
    assert supported_order(_campaign(0, plan)[2], 8) == (2, True)
    one_speed, _ = read_plan(config_file("paper_continuous_plan.yaml"))
    order, lost_motion = supported_order(_campaign(0, one_speed, rate_hz=100.0)[2], 8)
    assert order >= 1 and not lost_motion
    assert supported_order(paper_points, 8) == (1, False)


def test_auto_fits_no_joint_errors_from_stops_alone(paper_points):
    """The cross-validation would take order 1 of the paper's 56 stops, and orders 1-2 of a simulated arm's: fitted
    from stops, they trade with the geometry within the swept ranges and miss poses beyond them (a drift check's,
    by 0.7-1 mm). `auto` leaves them to continuous sweeps; the stops' fit says its lack of fit."""
    paper = identify_with_joint_errors(paper_points, "vector", None).required()
    assert {v for n, v in paper.model.parameters.items() if is_joint_error_name(n)} == {0.0}  # counted, not fitted
    assert [f.joint for f in paper.lack_of_fit] == [1, 2]
    rng = np.random.default_rng(1)
    truth = defective(paper_truth(), rng)
    points = simulate_campaign(truth, paper_plan(), rng, joint_errors=seeded(truth.joint_types, 1))
    stopped = identify_with_joint_errors(points, "vector", None).required()
    assert {v for n, v in stopped.model.parameters.items() if is_joint_error_name(n)} == {0.0}
    assert stopped.lack_of_fit


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--joint-errors", "9"], "--joint-errors 9: give none, auto, or the highest order"),
        (["--joint-errors", "two"], "--joint-errors two: give none"),
        (["--joint-errors", "2", "--method", "cpa"], "the cpa model fits no joint errors"),
    ],
)
def test_a_bad_joint_errors_request_is_one_line(calibrated, scara_cpa, args, message):
    run = scara_cpa("identify", calibrated / "points.csv", *args)
    assert run.code == 2 and message in run.err and len(run.err.splitlines()) == 1


def _rows(out: str) -> np.ndarray:
    return np.array([list(map(float, line.split(","))) for line in out.splitlines()[1:]])


def test_the_readers_take_each_joint_s_direction_from_its_dq_column(calibrated, scara_cpa, tmp_path):
    """The direction a joint came from decides which side of its lost motion it is on: predict, compensate and
    correct-joints apply it; a direction not given (no column, an empty cell, 0) is the mean of both, its
    lost motion counted in u."""
    calibration = tmp_path / "cal.yaml"
    assert scara_cpa("identify", calibrated / "points.csv", "--joint-errors", "2", "--output", calibration).code == 0
    model = read_calibration(calibration)
    (tmp_path / "joints.csv").write_text("q1_deg,q2_deg,dq1_deg_s,dq2_deg_s\n10,-40,5,-5\n10,-40,-5,0\n10,-40,,\n")
    predicted = scara_cpa("predict", calibration, tmp_path / "joints.csv")
    assert predicted.code == 0, predicted.err
    rows = _rows(predicted.out)
    q = np.deg2rad([[10, -40]] * 3)
    direction = np.array([[1.0, -1.0], [-1.0, 0.0], [0.0, 0.0]])
    np.testing.assert_allclose(rows[:, :3], model.target_in_tracker(model.approached(q, direction)) * 1e3, atol=1e-6)
    assert np.linalg.norm(rows[0, :3] - rows[2, :3]) > 0.005  # about 2 lm at 0.3-0.5 m
    assert np.all(rows[0, 3:] < rows[2, 3:])  # known directions: no lost motion in u
    # Asked for those targets, approached so, the compensated joints put the model's target on them.
    targets = "x_mm,y_mm,z_mm,dq1_deg_s,dq2_deg_s\n" + "\n".join(
        ",".join([*(f"{v:.6f}" for v in r[:3]), *(f"{d:g}" for d in dq)]) for r, dq in zip(rows, direction, strict=True)
    )
    (tmp_path / "targets.csv").write_text(targets)
    compensated = scara_cpa("compensate", calibration, tmp_path / "targets.csv")
    assert compensated.code == 0, compensated.err
    joints = np.deg2rad(_rows(compensated.out)[:, :2])
    np.testing.assert_allclose(joints, q, atol=1e-8)
    corrected = scara_cpa("correct-joints", calibration, tmp_path / "joints.csv")
    assert corrected.code == 0, corrected.err
    joints = np.deg2rad(_rows(corrected.out)[:, :2])
    nominal = read_robot(shipped_robot_file(model.joint_types)).nominal_model()
    reached = model.target_in_base(model.approached(joints, direction))
    np.testing.assert_allclose(reached[:, :2], nominal.target_in_base(q)[:, :2], atol=1e-8)


@pytest.mark.parametrize(
    ("header", "message"),
    [
        ("q1_deg,q2_deg,dq3_deg_s", "column dq3_deg_s is of joint 3, which has no joint column: remove it"),
        ("q1_deg,q2_deg,dq1_mm_s", "column dq1_mm_s is a prismatic speed, joint 1 is revolute: use dq1_deg_s"),
    ],
)
def test_a_direction_column_that_fits_no_joint_is_one_line(header, message, scara_cpa, tmp_path):
    assert scara_cpa("identify", appendix_a_points(), "--output", tmp_path / "cal.yaml").code == 0
    (tmp_path / "joints.csv").write_text(f"{header}\n10,-40,1\n")
    run = scara_cpa("predict", tmp_path / "cal.yaml", tmp_path / "joints.csv")
    assert run.code == 2 and message in run.err and len(run.err.splitlines()) == 1, run.err


def test_the_simulator_s_joint_error_parameters_round_trip_and_its_output_side_goes_on_stretch_after_stretch():
    types = ("revolute", "revolute")
    drawn = JointErrors.drawn(types, np.random.default_rng(7))
    values = simulated_values(drawn, types)
    assert set(values) == set(simulated_names(types)) and values["take_up1"] == drawn.joints[0].take_up
    again = simulated_errors(values, types)
    q = np.random.default_rng(8).uniform(-3, 3, 50)
    for mine, theirs in zip(drawn.joints, again.joints, strict=True):
        np.testing.assert_allclose(theirs.transmission(q), mine.transmission(q), atol=1e-15)
        assert (theirs.lost_motion, theirs.take_up) == (mine.lost_motion, mine.take_up)
    path = np.column_stack([np.sin(np.linspace(0, 9, 400)), np.linspace(0, 0.5, 400)])
    whole = OutputSide(drawn, path[0]).output(path[1:])
    pieces = OutputSide(drawn, path[0])
    np.testing.assert_allclose(np.vstack([pieces.output(path[1:150]), pieces.output(path[150:])]), whole, atol=1e-15)
    with pytest.raises(ScaraCpaError, match=r"parameter lm1 is 0\.5: a joint error is a finite angle within"):
        simulated_errors({**values, "lm1": 0.5}, types)
    with pytest.raises(ScaraCpaError, match="lm1 needs a travel that takes it up"):
        simulated_errors({**values, "take_up1": 0.0}, types)


def test_a_joint_with_a_gear_ratio_has_a_ripple_twice_a_turn_of_its_wave_generator():
    """The shipped arm's joints drive through harmonic drives of reductions 100 and 80: each joint's transmission
    error has a ripple of 200 and 160 cycles an output turn (1.8 and 2.25 deg apart), of 2-6 urad, which the
    simulator's parameters carry and the model's terms do not; the other errors are drawn as without it."""
    types, ratios = ("revolute", "revolute"), read_robot(shipped_robot_file(("revolute", "revolute"))).gear_ratios
    assert ratios == (100.0, 80.0)
    plain, rippled = seeded(types, 3), seeded(types, 3, ratios)
    for k, (mine, theirs) in enumerate(zip(plain.joints, rippled.joints, strict=True)):
        assert theirs.orders[:-1] == mine.orders and theirs.amplitudes[:-1] == mine.amplitudes
        assert theirs.orders[-1] == 2 * ratios[k] and 2e-6 <= theirs.amplitudes[-1] <= 6e-6
        assert theirs.lost_motion == mine.lost_motion
        q = np.linspace(0.3, 0.3 + np.deg2rad(360 / theirs.orders[-1]), 9)  # one ripple period
        ripple = theirs.transmission(q) - mine.transmission(q)
        np.testing.assert_allclose(ripple[0], ripple[-1], atol=1e-15)
        assert np.ptp(ripple) == pytest.approx(2 * theirs.amplitudes[-1], rel=0.1)
    values = simulated_values(rippled, types)
    ripples = [n for n in values if n.startswith("ripple")]
    assert ripples == ["ripple1c", "ripple1s", "ripple2c", "ripple2s"] and values["ripple1c"] and values["ripple2s"]
    assert not any(is_joint_error_name(n) for n in ripples)  # no term of the model describes them
    again = simulated_errors(values, types, ratios)
    q = np.random.default_rng(9).uniform(-2, 2, 200)
    for mine, theirs in zip(rippled.joints, again.joints, strict=True):
        np.testing.assert_allclose(theirs.transmission(q), mine.transmission(q), atol=1e-15)
    with pytest.raises(ScaraCpaError, match="joint 1 has no gear_ratio in the robot description"):
        simulated_errors(values, types)


def test_the_error_map_of_each_joint_shows_its_readings_about_the_identified_curve_within_its_band():
    """A joint's curve trades with the geometry (an order-1 transmission error moves the target much as a
    shifted axis does): drawn over the residuals of the identified geometry, the readings scatter about it
    (some 12-26 urad a reading) without a trend along the angle, each way, within its band (3-6 urad)."""
    from scara_cpa_ros.report.error_map import error_maps

    plan, _ = read_plan(TWO_SPEEDS)
    _, errors, points, _ = _campaign(2, plan)
    result = identify(points, "vector", joint_errors=3)
    maps = error_maps(result.model, result.covariance, points.at_time_offset(result.time_offset_s))
    assert [m.joint for m in maps] == [1, 2]
    for m, true in zip(maps, errors.joints, strict=True):
        assert m.lost_motion == pytest.approx(true.lost_motion, abs=4 * m.lost_motion_std)
        assert 0 < np.median(m.band) < 10e-6
        edges = np.linspace(m.q.min(), m.q.max(), 11)
        bins = np.digitize(m.q, edges[1:-1])
        off = m.residual - m.curve
        for way in (1.0, -1.0):
            for b in range(10):
                rows = (bins == b) & (m.direction == way)
                assert abs(off[rows].mean()) < np.median(m.band) + 5 * off.std() / np.sqrt(rows.sum()), (way, b)


def test_a_truth_with_joint_errors_is_expressed_as_a_calibration_s_parameters_best_describe_it():
    """The campaign's table of the calibration beside the truth. With the calibration's terms, the truth is itself
    in the calibration's gauge. With fewer (order 2 where the truth has 3), its parameters are those that describe
    it best, as an identification finds them: the truth's own coefficients beside a fitted geometry stood 12-34
    stds off a calibration that predicted within its noise (the joint-errors plan, seeds 3 and 4; within 2.6 now)."""
    rng = np.random.default_rng(2)
    truth = with_joint_errors(defective(paper_truth(), rng), seeded(("revolute", "revolute"), 2))
    q = validation_plan(paper_plan(), 200, rng).q
    both = np.vstack([q, q])
    sides = np.vstack([np.ones_like(q), -np.ones_like(q)])
    true_targets = truth.target_in_tracker(truth.approached(both, sides))

    def misfit(model):
        return np.abs(model.target_in_tracker(model.approached(both, sides)) - true_targets).max()

    whole = defective(paper_truth(), rng).with_joint_errors(3, lost_motion=True).with_parameters(te1c1=1e-3)
    here = express_in_gauge_of(truth, whole, q)
    assert sorted(here.parameters) == sorted(whole.parameters) and misfit(here) < 1e-9
    terms = [n for n in whole.parameters if is_joint_error_name(n)]  # the truth's take-up no exact target tells
    assert max(abs(here.parameters[n] - truth.parameters[n]) for n in terms) < 1e-9

    fewer = defective(paper_truth(), rng).with_joint_errors(2, lost_motion=True)
    here = express_in_gauge_of(truth, fewer, q)
    assert sorted(here.parameters) == sorted(fewer.parameters)
    own = here.with_parameters(**{n: truth.parameters[n] for n in fewer.parameters if is_joint_error_name(n)})
    assert misfit(here) < 0.5 * misfit(own)


def test_the_plan_s_reversal_test_identifies_joint_1_s_take_up_and_every_reader_of_the_calibration_applies_it(
    tmp_path, scara_cpa
):
    """Stops after 0.02-0.7 deg from a reversal (the shipped plan's) tell joint 1's take-up travel within 3 of its
    stds, and identified so from the points' CSV (their travels in it); the calibration carries it, a negative one
    is refused. Joint 2's, with its shorter lever, is kept only where it passes 3 stds: else a note says why not."""
    plan, _ = read_plan(TWO_SPEEDS)
    _, errors, points, _ = _campaign(1, plan, rate_hz=100.0)
    result = identify(points, "vector", joint_errors=3)
    w, std = result.model.parameters["take_up1"], result.std["take_up1"]
    assert abs(w - errors.joints[0].take_up) < 3 * std and w >= 3 * std
    assert "take_up2" in result.model.parameters or any(n.startswith("take_up2 not fitted") for n in result.notes)
    (tmp_path / "points.csv").write_text(points_csv_text(points))
    run = scara_cpa("identify", tmp_path / "points.csv", "--joint-errors", "3", "--output", tmp_path / "cal.yaml")
    assert run.code == 0, run.err
    model = read_calibration(tmp_path / "cal.yaml")
    assert model.parameters["take_up1"] == pytest.approx(w, abs=0.02 * std)  # the CSV's 6 decimals of mm and deg
    # At a travel s since a reversal, 1 - 2 exp(-s / w) of the lost motion; long after it, all of it.
    q, direction = np.radians([[20.0, -30.0]] * 3), np.array([[-1.0, 0.0]] * 3)
    lost, read = model.lost_motion[0], model.parameters["take_up1"]
    travel = np.array([[1e-4, np.nan], [read, np.nan], [np.nan, np.nan]])
    np.testing.assert_allclose(model.approached(q, direction, travel)[:, 0] - q[:, 0],
                               -lost * np.array([1 - 2 * np.exp(-1e-4 / read), 1 - 2 / np.e, 1.0]))  # fmt: skip
    document = yaml.safe_load((tmp_path / "cal.yaml").read_text())
    document["parameters"]["take_up1"]["value"] = -w
    (tmp_path / "negative.yaml").write_text(yaml.safe_dump(document))
    with pytest.raises(ScaraCpaError, match=r"take_up1 is -.* rad: a take-up travel is not negative"):
        read_calibration(tmp_path / "negative.yaml")


def test_a_reversal_test_s_stops_alone_estimate_the_take_up_and_too_few_give_none():
    """The first estimate the whole fit starts from: from the construction's geometry, an offset a pose, within
    a few of its stds of the simulator's; where the points hold fewer stops of the joint than a test, none."""
    plan, _ = read_plan(TWO_SPEEDS)
    _, errors, points, _ = _campaign(7, plan, rate_hz=50.0)
    construction = cpa(points)
    for joint in (1, 2):
        estimate = estimate_take_up(construction.model, points, joint)
        true = errors.joints[joint - 1]
        assert abs(estimate.take_up - true.take_up) < 3 * estimate.take_up_std
        assert abs(estimate.lost_motion - true.lost_motion) < 10e-6
    few = points.select(np.flatnonzero(np.isfinite(points.travel[:, 0]))[: REVERSAL_TEST_STOPS - 1])
    assert reversal_tested(few) == () and estimate_take_up(construction.model, few, 1) is None

"""Every bad input gets one line on stderr naming the problem and the fix, exit code 2, no output file."""

import io
import re

import numpy as np
import pytest
import yaml

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.data.points_csv import read_points_csv, write_points_csv
from scara_cpa_ros.errors import IdentifiabilityError, PointsFileError
from scara_cpa_ros.identification.adjustment import adjust
from scara_cpa_ros.identification.cpa import cpa
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.sequencing.plan import sweep_plan
from scara_cpa_ros.sim.campaign import paper_truth, simulate_campaign

PAPER = appendix_a_points().read_text()
HEADER, *ROWS = PAPER.strip().splitlines()


def _with_rows(edit):
    rows = [row.split(",") for row in ROWS]
    edit(rows)
    return "\n".join([HEADER, *(",".join(r) for r in rows)]) + "\n"


def _set(line, column, value):
    """Edit the CSV line numbered `line` (the header is line 1)."""

    def edit(rows):
        rows[line - 2][column] = value

    return edit


def _simulated(sweeps):
    plan = sweep_plan(("revolute", "revolute"), np.deg2rad([50.0, -30.0]), sweeps)
    stream = io.StringIO()
    write_points_csv(stream, simulate_campaign(paper_truth(), plan, np.random.default_rng(0)))
    return stream.getvalue()


CASES = {
    "a direction of approach of 2": (
        "sweep,q1_deg,q2_deg,x_mm,y_mm,z_mm,approach1,approach2\n"
        + "\n".join(f"{r},1,0" for r in ROWS[:-1])
        + f"\n{ROWS[-1]},2,0\n",
        rf"line {len(ROWS) + 1}, column approach1: give -1, 0 or 1, the side joint 1 came to its value from",
    ),
    "a direction of approach for one joint of two": (
        "sweep,q1_deg,q2_deg,x_mm,y_mm,z_mm,approach1\n" + "\n".join(f"{r},1" for r in ROWS) + "\n",
        r"directions of approach are given for some joints but not joint 2: add approach2, or remove every",
    ),
    "empty file": ("", r"points\.csv: the file is empty: it needs a header line and one line per point"),
    "header only": (HEADER + "\n", r"points\.csv: the file has a header but no points"),
    "missing column": (
        PAPER.replace(",z_mm", ",height"),
        r"points\.csv: missing column z_mm \(or z_m\): the header needs x, y and z",
    ),
    "missing sweep column": (
        PAPER.replace("sweep,", "label,"),
        r"points\.csv: missing column sweep: it numbers the joint each point's sweep moves",
    ),
    "joint column gap": (
        PAPER.replace("q2_deg", "q3_deg"),
        r"points\.csv: missing column for joint 2: add q2_deg \(or _rad, _mm, _m\)",
    ),
    "text in a number": (_with_rows(_set(5, 3, "abc")), r"points\.csv, line 5, column x_mm: 'abc' is not a number"),
    "NaN": (_with_rows(_set(7, 5, "nan")), r"points\.csv, line 7, column z_mm: nan is not a finite number: remove"),
    "infinite": (_with_rows(_set(7, 4, "inf")), r"points\.csv, line 7, column y_mm: inf is not a finite number"),
    "short line": (
        _with_rows(lambda rows: rows[3].pop()),
        r"points\.csv, line 5: 5 values under a header of 6 columns: give one value per column",
    ),
    "fractional sweep": (_with_rows(_set(3, 0, "1.5")), r"points\.csv, line 3, column sweep: the sweep is a joint"),
    "a joint without a sweep": (
        "\n".join([HEADER, *ROWS[:26]]) + "\n",
        r"no sweep for joint 2: measure one with only joint 2 moving \(sweep=2\)",
    ),
    "too few poses": (
        "\n".join([HEADER, *ROWS[:26], *ROWS[26:30]]) + "\n",
        r"sweep 2 has 4 distinct poses, a revolute sweep needs at least 5: measure more poses of joint 2",
    ),
    "too small a span": (
        _simulated({1: np.deg2rad(np.arange(-15, 91, 5)), 2: np.deg2rad(np.arange(-30, -21.9, 1))}),
        r"sweep 2 spans 8\.000 deg of joint 2, at least 10\.000 deg is needed: widen the sweep",
    ),
    "a joint that did not move": (
        _with_rows(lambda rows: [row.__setitem__(slice(3, 6), rows[30][3:6]) for row in rows[26:]]),
        r"the points of sweep 2 all lie within 0\.0000 mm of each other: joint 2 did not move the target",
    ),
    "a reversed joint": (
        "\n".join(
            [HEADER, *ROWS[:26], *(r.replace(",50,", ",50,-", 1).replace(",-,", ",,") for r in ROWS[26:])]
        ).replace(",50,--", ",50,")
        + "\n",
        r"axis 2 points against the previous axis \(K = -1\.000\): the positive direction of joint 2 is reversed",
    ),
}


SET_ASIDE = {
    "sweep label out of range": (
        _with_rows(_set(10, 0, "3")),
        r"rows 10 have sweep label 3, but the robot has 2 joints: label each point with the joint \(1\.\.2\)",
    ),
    "both joints moved": (
        _with_rows(_set(4, 2, "-25")),
        r"in sweep 1, joint 2 moved by up to 5\.000 deg \(rows 4\): a sweep moves only its own joint; check the "
        r"sweep labels",
    ),
    "wrong sweep label": (
        _with_rows(_set(40, 0, "1")),
        r"in sweep 1, joint 1 moved|in sweep 1, joint 2 moved by up to .* \(rows 40\)",
    ),
    "coincident points": (
        _with_rows(lambda rows: rows[6].__setitem__(slice(3, 6), rows[7][3:6])),
        r"rows 8 and 9 of sweep 1 coincide in space \(0\.000 um apart\) though their joint 1 values put them "
        r"50\.5\d\d mm apart: a copied point",
    ),
    "a point off the circle": (
        _with_rows(_set(45, 5, "-410.0")),
        r"rows 45 lie up to .* mm off the plane of sweep 2 \(limit 1\.000 mm\): a mislabelled point",
    ),
    "a wrong joint value": (
        _with_rows(_set(45, 2, "-22")),
        r"rows 45 of sweep 2 are up to .* mm from where their joint 2 value puts them \(limit 1\.000 mm\)",
    ),
}
"""Points a sweep check names: set aside with a warning naming their line, the rest identified."""


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_points_file(case, scara_cpa, write_csv, tmp_path):
    text, message = CASES[case]
    output = tmp_path / "cal.yaml"
    run = scara_cpa("identify", write_csv(text), "--output", output)
    assert run.code == 2
    assert run.out == ""
    lines = run.err.splitlines()
    assert len(lines) == 1, run.err
    assert lines[0].startswith("scara-cpa: error: ")
    assert re.search(message, lines[0]), lines[0]
    assert not output.exists()


def test_no_such_file(scara_cpa, tmp_path):
    run = scara_cpa("identify", tmp_path / "nope.csv")
    assert run.code == 2
    assert run.err.strip().endswith("nope.csv: no such file: give the path of a CSV file")


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["identify", "x.csv", "--method", "dh3"], "argument --method: invalid choice: 'dh3'"),
        (["frobnicate"], "invalid choice: 'frobnicate'"),
        (["predict", "cal.yaml"], "the following arguments are required: joints"),
    ],
)
def test_usage_errors_are_one_line(args, message, capsys):
    from scara_cpa_ros.cli.main import main

    with pytest.raises(SystemExit) as exit_info:
        main(args)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and message in err[0]


def test_unidentifiable_parameters_are_named(paper_points):
    # Joint 1's sweep alone says nothing of axis 2's tilt against the target's height offset.
    model = cpa(paper_points).model
    only_joint_1 = paper_points.of_sweep(1)
    with pytest.raises(IdentifiabilityError, match=r"cannot identify .*(J2|d2|a2).* separately"):
        adjust(model, only_joint_1, ["a2", "dtheta2", "d2", "I2", "J2", "a1"])


@pytest.mark.parametrize("case", sorted(SET_ASIDE))
def test_a_bad_point_is_set_aside_by_line_and_listed_in_the_calibration(case, scara_cpa, write_csv, tmp_path):
    text, message = SET_ASIDE[case]
    output = tmp_path / "cal.yaml"
    run = scara_cpa("identify", write_csv(text), "--output", output)
    assert run.code == 0, run.err
    warnings = run.err.splitlines()
    # The paper's real arm leaves structure against both joints (test_lack_of_fit): said, beside the points set aside.
    set_aside = [w for w in warnings if "leaves structure in the residuals" not in w]
    assert set_aside and all(w.startswith("scara-cpa: warning: line ") and " set aside: " in w for w in set_aside)
    assert re.search(message, warnings[0]), warnings[0]
    quarantined = yaml.safe_load(output.read_text())["quarantined"]
    named = [w.split(" (sweep")[0].split("warning: ")[1] for w in set_aside]
    assert [f"line {q['line']}" for q in quarantined] == named
    assert all(q["reason"] and q["sweep"] >= 1 and q["residual_m"] is None for q in quarantined)


def test_each_stop_s_direction_of_approach_goes_through_the_points_csv_and_back(tmp_path):
    """`bag export` of a campaign whose ties say their approach writes approach<k> columns; reading them back
    gives the same directions (the identification then puts each lost motion on that side)."""
    points = read_points_csv(appendix_a_points())
    sides = np.where(np.arange(len(points))[:, None] % 3 == 0, -1.0, 1.0) * [1.0, 0.0] + [0.0, 1.0]
    approached = PointSet.from_arrays(points.sweep, points.q, points.p_tracker, points.joint_types, approach=sides)
    stream = io.StringIO()
    write_points_csv(stream, approached)
    header = stream.getvalue().splitlines()[0]
    assert header.endswith(",approach1,approach2")
    path = tmp_path / "approached.csv"
    path.write_text(stream.getvalue())
    np.testing.assert_array_equal(read_points_csv(path).approach, sides)
    np.testing.assert_array_equal(read_points_csv(path).directions, sides)
    assert read_points_csv(appendix_a_points()).approach is None


def test_each_stop_s_travel_since_a_reversal_goes_through_the_points_csv_and_back_and_a_bad_one_is_named(tmp_path):
    """travel<k>_deg after the approach columns, nan where not known (an empty cell reads so too); a negative or
    non-numeric travel, one column of two, or one in a unit not of its joint's type, is refused naming the line or the
    column."""
    points = read_points_csv(appendix_a_points())
    sides = np.ones_like(points.q)
    travel = np.where(np.arange(len(points))[:, None] % 2 == 0, np.nan, np.radians(0.04)) * [1.0, 1.0]
    told = PointSet.from_arrays(points.sweep, points.q, points.p_tracker, points.joint_types, approach=sides,
                                travel=travel)  # fmt: skip
    stream = io.StringIO()
    write_points_csv(stream, told)
    lines = stream.getvalue().splitlines()
    assert lines[0].endswith(",approach1,approach2,travel1_deg,travel2_deg") and lines[1].endswith(",nan,nan")
    path = tmp_path / "told.csv"
    path.write_text(stream.getvalue().replace(",nan,nan", ",,"))
    np.testing.assert_allclose(read_points_csv(path).travel, travel, atol=1e-9)
    for cell, problem in (("-0.1", "line 3, column travel1_deg: a travel since a reversal is 0 or more"),
                          ("x", "line 3, column travel1_deg: 'x' is not a number")):  # fmt: skip
        bad = [*lines[:2], lines[2].replace(",0.040000,", f",{cell},", 1), *lines[3:]]
        path.write_text("\n".join(bad) + "\n")
        with pytest.raises(PointsFileError, match=re.escape(problem)):
            read_points_csv(path)
    path.write_text("\n".join(line.rsplit(",", 1)[0] for line in lines) + "\n")
    with pytest.raises(PointsFileError, match="travels since a reversal given for joints travel1, the file has joints"):
        read_points_csv(path)
    path.write_text("\n".join([lines[0].replace("travel2_deg", "travel2_mm"), *lines[1:]]) + "\n")
    unit = "column travel2_mm is a prismatic travel, joint 2 is revolute: use travel2_deg"
    with pytest.raises(PointsFileError, match=unit):
        read_points_csv(path)


def test_a_plain_csv_read_at_once_gives_what_the_line_by_line_reading_gives(tmp_path):
    """numpy's C reader for a plain file, the csv module for one with quotes: the same points, lines and units."""
    plain = tmp_path / "plain.csv"
    plain.write_text("sweep,q1_deg,q2_rad,x_m,y_mm,z_mm\n1,0,-0.5,0.1,200,300\n1,5,-0.5,0.2,201,301\n")
    quoted = tmp_path / "quoted.csv"
    quoted.write_text('sweep,q1_deg,q2_rad,x_m,y_mm,z_mm\n\n"1",0,-0.5,0.1,200,300\n1,5,-0.5,0.2,"201",301\n')
    a, b = read_points_csv(plain), read_points_csv(quoted)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.p_tracker, b.p_tracker)
    assert a.rows.tolist() == [2, 3] and b.rows.tolist() == [3, 4]
    assert a.q.flags.c_contiguous and a.p_tracker[0, 0] == pytest.approx(0.1)

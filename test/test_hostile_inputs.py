"""A corpus of bad inputs through the command line: each gets exit 2, one line on stderr, no traceback,
and no file written or changed."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml

from scara_cpa_ros.cli.main import main
from scara_cpa_ros.paper import appendix_a_points

HEADER = "sweep,q1_deg,q2_deg,x_mm,y_mm,z_mm\n"
ROW = "1,0,-30,100,200,300\n"
PLAN_HEAD = "format: scara_cpa_ros/plan\nformat_version: 1\nunits: {angle: deg, length: mm}\n"
JOINTS = "joints: [{name: joint1, type: revolute}, {name: joint2, type: revolute}]\n"
BAG = Path(__file__).resolve().parents[1] / "bags" / "paper_appendix_a"
CONTINUOUS_PLAN = Path(__file__).resolve().parents[1] / "scara_cpa_ros" / "config" / "paper_continuous_plan.yaml"


def _paper_lines() -> list[str]:
    return appendix_a_points().read_text().splitlines(keepends=True)


def _csv(edit) -> str:
    lines = _paper_lines()
    return "".join(edit(lines))


def _set_cell(lines: list[str], line: int, column: int, value: str) -> list[str]:
    cells = lines[line].rstrip("\n").split(",")
    cells[column] = value
    lines[line] = ",".join(cells) + "\n"
    return lines


def _sweep_1_only(lines: list[str]) -> list[str]:
    return [line for line in lines if not line.startswith("2,")]


def _two_poses_in_sweep_2(lines: list[str]) -> list[str]:
    return _sweep_1_only(lines) + [line for line in lines if line.startswith("2,")][:2]


def _joint_2_moving_in_sweep_1(lines: list[str]) -> list[str]:
    for number, line in enumerate(lines):
        if line.startswith("1,"):
            _set_cell(lines, number, 2, str(float(line.split(",")[2]) + 5 * number))
    return lines


POINTS = {
    "empty": "",
    "header only": HEADER,
    "no sweep column": "q1_deg,q2_deg,x_mm,y_mm,z_mm\n0,0,1,2,3\n",
    "no joint column": "sweep,x_mm,y_mm,z_mm\n1,1,2,3\n",
    "joint 1 missing": "sweep,q2_deg,x_mm,y_mm,z_mm\n1,0,1,2,3\n",
    "no z": "sweep,q1_deg,q2_deg,x_mm,y_mm\n1,0,0,1,2\n",
    "duplicated column": "sweep,q1_deg,q2_deg,x_mm,x_mm,y_mm,z_mm\n1,0,0,1,1,2,3\n",
    "a joint 0": "sweep,q0_deg,q1_deg,x_mm,y_mm,z_mm\n1,0,0,1,2,3\n",
    "8 values under 6 columns": "sweep,q1_deg,q2_deg,x_mm,y_mm,z_mm\n1,0,0,1,2,3,4,5\n",
    "x twice in two units": "sweep,q1_deg,q2_deg,x_mm,x_m,y_mm,z_mm\n1,0,0,1,0.001,2,3\n",
    "joint in grad": "sweep,q1_grad,q2_deg,x_mm,y_mm,z_mm\n1,0,0,1,2,3\n",
    "text in a cell": _csv(lambda lines: _set_cell(lines, 3, 3, "abc")),
    "nan in a cell": _csv(lambda lines: _set_cell(lines, 3, 4, "nan")),
    "inf in a cell": _csv(lambda lines: _set_cell(lines, 3, 5, "-inf")),
    "1e400 in a cell": _csv(lambda lines: _set_cell(lines, 3, 3, "1e400")),
    "1e300 in a cell": _csv(lambda lines: _set_cell(lines, 3, 3, "1e300")),
    "a joint 1e6 deg": _csv(lambda lines: _set_cell(lines, 3, 1, "1e6")),
    "fractional sweep": _csv(lambda lines: _set_cell(lines, 3, 0, "1.5")),
    "short row": _csv(lambda lines: [*lines[:5], "1,0,0\n", *lines[5:]]),
    "only sweep 1": _csv(_sweep_1_only),
    "two poses in sweep 2": _csv(_two_poses_in_sweep_2),
    "every point the same": HEADER + ROW * 12 + ROW.replace("1,", "2,", 1) * 12,
    "joint 2 moved in all of sweep 1": _csv(_joint_2_moving_in_sweep_1),
}
LATIN_1 = "sweep,q1_deg,q2_deg,x_mm,y_mm,z_mm\n1,0,0,\xe9,2,3\n".encode("latin-1")
POINTS_BYTES = {"binary": bytes(range(256)) * 4, "latin-1": LATIN_1}


def _calibration() -> dict:
    return yaml.safe_load((BAG.parent / "paper_plan_campaign.calibration.yaml").read_text())


def _edited(edit) -> dict:
    document = _calibration()
    edit(document)
    return document


def _param(name: str, **entry):
    return lambda d: d["parameters"][name].update(entry)


def _edit_base_rows(document: dict, edit) -> None:
    rows = document["base_in_tracker"]
    document["base_in_tracker"] = [edit(row) for row in rows[:3]] + [rows[3]]


def _set(key: str, value):
    return lambda d: d.update({key: value})


def _indefinite_covariance(document: dict) -> None:
    """Symmetric, its diagonal the stated stds squared, a correlation beyond 1 between a1 and a2."""
    matrix, names = document["covariance"]["matrix"], document["covariance"]["names"]
    i, j = names.index("a1"), names.index("a2")
    matrix[i][j] = matrix[j][i] = 2 * (matrix[i][i] * matrix[j][j]) ** 0.5


CALIBRATIONS = {
    "format other": _set("format", "other"),
    "format_version 4": _set("format_version", 4),
    "a version-3 document naming its method model": _set("format_version", 3),
    "format_version as text": _set("format_version", "1"),
    "a transmission error in a version-1 document": lambda d: d["parameters"].update(
        te1c1={"value": 1e-5, "unit": "rad", "std": None}
    ),
    "a joint error of a joint the robot has not": lambda d: (
        d.update(format_version=2),
        d["parameters"].update(te3c1={"value": 1e-5, "unit": "rad", "std": None}),
    ),
    "format_version true": _set("format_version", True),
    "model neural": _set("model", "neural"),
    "no model": lambda d: d.pop("model"),
    "a spherical joint": _set("joint_types", ["revolute", "spherical"]),
    "joint 1 prismatic": _set("joint_types", ["prismatic", "revolute"]),
    "joint types as text": _set("joint_types", "RR"),
    "a1 missing": lambda d: d["parameters"].pop("a1"),
    "an extra parameter": lambda d: d["parameters"].update(zz={"value": 0.0, "unit": "m", "std": None}),
    "a1 nan": _param("a1", value=float("nan")),
    "a1 inf": _param("a1", value=float("inf")),
    "a1 as text": _param("a1", value="0.325"),
    "a1 true": _param("a1", value=True),
    "a1 in km": _param("a1", unit="km"),
    "a1 in rad": _param("a1", unit="rad"),
    "a1 without unit": lambda d: d["parameters"]["a1"].pop("unit"),
    "dtheta2 of 1000 deg": _param("dtheta2", value=1000.0, unit="deg"),
    "a1 of 100 km": _param("a1", value=1e5),
    "a negative std": _param("a2", std=-1e-6),
    "a nan std": _param("a2", std=float("nan")),
    "axis 2 not a unit vector": lambda d: (_param("I2", value=0.9)(d), _param("J2", value=0.9)(d)),
    "parameters as a list": _set("parameters", [1, 2]),
    "a parameter as a bare number": lambda d: d["parameters"].update(a1=0.325),
    "base 3x3": _set("base_in_tracker", [[1, 0, 0], [0, 1, 0], [0, 0, 1]]),
    "base last row wrong": lambda d: d["base_in_tracker"].__setitem__(3, [0, 0, 1, 1]),
    "base scaled by 2": lambda d: _edit_base_rows(d, lambda row: [2 * v for v in row[:3]] + row[3:]),
    "base mirrored": lambda d: _edit_base_rows(d, lambda row: [-row[0], *row[1:]]),
    "base with nan": lambda d: d["base_in_tracker"][0].__setitem__(3, float("nan")),
    "base 1000 km away": lambda d: d["base_in_tracker"][0].__setitem__(3, 1e6),
    "base as text": _set("base_in_tracker", "identity"),
    "covariance as a list": _set("covariance", [1, 2]),
    "covariance without units": lambda d: d["covariance"].pop("units"),
    "covariance of an unknown name": lambda d: d["covariance"]["names"].__setitem__(0, "a9"),
    "covariance of a name twice": lambda d: d["covariance"]["names"].__setitem__(1, "a1"),
    "covariance in mm": lambda d: d["covariance"]["units"].__setitem__(0, "mm"),
    "covariance 3x3": lambda d: d["covariance"].update(matrix=[[1e-12, 0, 0], [0, 1e-12, 0], [0, 0, 1e-12]]),
    "covariance with text": lambda d: d["covariance"]["matrix"][0].__setitem__(1, "small"),
    "covariance with nan": lambda d: d["covariance"]["matrix"][2].__setitem__(2, float("nan")),
    "covariance not symmetric": lambda d: d["covariance"]["matrix"][0].__setitem__(1, 1e-9),
    "covariance with a negative variance": lambda d: d["covariance"]["matrix"][0].__setitem__(0, -1e-12),
    "covariance not positive definite": _indefinite_covariance,
    "covariance disagreeing with std": _param("a1", std=1e-3),
    "covariance with base std as text": lambda d: d["base_in_tracker_std"].update(rotation_rad=["a", "b", "c"]),
}
CALIBRATION_TEXTS = {"a list": "- 1\n- 2\n", "empty": "", "not yaml": "a: [\n", "binary": "\x00\x01\x02"}

PLANS = {
    "not yaml": "a: [\n",
    "format other": "format: other\n",
    "format_version missing": "format: scara_cpa_ros/plan\nunits: {angle: deg, length: mm}\n" + JOINTS,
    "format_version 2": "format: scara_cpa_ros/plan\nformat_version: 2\nunits: {angle: deg, length: mm}\n" + JOINTS,
    "units as a list": "format: scara_cpa_ros/plan\nformat_version: 1\nunits: [deg, mm]\n" + JOINTS,
    "no joints": PLAN_HEAD + "joints: []\n",
    "a spherical joint": PLAN_HEAD + "joints: [{name: j1, type: revolute}, {name: j2, type: spherical}]\n",
    "a joint named 5": PLAN_HEAD + "joints: [{name: 5, type: revolute}]\n",
    "an infinite step": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0, 0], from: 0, to: 10, step: .inf}]\n",
    "from nan": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0, 0], from: .nan, to: 10, step: 1}]\n",
    "to as text": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0, 0], from: 0, to: abc, step: 1}]\n",
    "two billion stops": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0, 0], from: 0, to: 2.0e9, step: 1}]\n",
    "values as text": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0, 0], values: [a, b]}]\n",
    "home too short": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0], values: [1, 2]}]\n",
    "repeat as text": PLAN_HEAD + JOINTS + "sweeps: [{joint: 1, home: [0, 0], values: [1, 2], repeat: [x]}]\n",
    "a stop too short": PLAN_HEAD + JOINTS + "stops: [{sweep: 1, q: [0]}]\n",
    "stops as a mapping": PLAN_HEAD + JOINTS + "stops: {sweep: 1, q: [0, 0]}\n",
    "sweeps as a number": PLAN_HEAD + JOINTS + "sweeps: 3\n",
    "nothing to measure": PLAN_HEAD + JOINTS,
    "joint 2 beyond its limit": PLAN_HEAD
    + JOINTS
    + "sweeps: [{joint: 2, home: [0, 0], from: 100, to: 170, step: 10}]\n",
    "joint 1 at -200 deg": PLAN_HEAD + JOINTS + "stops: [{sweep: 1, q: [-200, 0]}]\n",
    "joints the robot does not have": PLAN_HEAD
    + "joints: [{name: shoulder, type: revolute}, {name: elbow, type: revolute}]\n"
    + "sweeps: [{joint: 1, home: [0, 0], values: [1, 2]}]\n",
    "a robot of no shipped kind": PLAN_HEAD
    + "joints: [{name: joint1, type: revolute}, {name: joint2, type: prismatic}]\n"
    + "sweeps: [{joint: 1, home: [0, 0], values: [1, 2]}]\n",
}
ROBOT_HEAD = "format: scara_cpa_ros/robot\nformat_version: 1\n"
JOINT_1 = "  - {name: joint1, type: revolute, lower: -2.6, upper: 2.6, velocity: 3, acceleration: 20}\n"
JOINT_2 = "  - {name: joint2, type: revolute, lower: -2.5, upper: 2.5, velocity: 3, acceleration: 20}\n"
ROBOTS = {
    "not yaml": "joints: [\n",
    "format other": "format: scara_cpa_ros/plan\nformat_version: 1\n",
    "format_version 2": "format: scara_cpa_ros/robot\nformat_version: 2\njoints:\n" + JOINT_1 + JOINT_2,
    "an unknown field": ROBOT_HEAD + "limits: {}\njoints:\n" + JOINT_1 + JOINT_2,
    "no joints": ROBOT_HEAD + "joints: []\n",
    "a joint without velocity": ROBOT_HEAD
    + "joints:\n"
    + JOINT_1
    + "  - {name: joint2, type: revolute, lower: -2.5, upper: 2.5, acceleration: 20}\n",
    "limits in degrees": ROBOT_HEAD
    + "joints:\n"
    + JOINT_1
    + "  - {name: joint2, type: revolute, lower: -145, upper: 145, velocity: 3, acceleration: 20}\n",
    "lower above upper": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2.replace("-2.5", "2.6"),
    "a negative velocity": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2.replace("velocity: 3", "velocity: -3"),
    "an infinite acceleration": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2.replace("20}", ".inf}"),
    "a spherical joint": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2.replace("revolute", "spherical"),
    "joint 1 prismatic": ROBOT_HEAD + "joints:\n" + JOINT_1.replace("revolute", "prismatic") + JOINT_2,
    "two joints of one name": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_1,
    "a nominal a1 in mm": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2 + "nominal: {a1: 325, a2: 0.275}\n",
    "a nominal of another robot": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2 + "nominal: {a4: 0.05}\n",
    "a nominal nan": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2 + "nominal: {a1: .nan}\n",
    "a nominal as a list": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2 + "nominal: [0.325, 0.275]\n",
    "a gear ratio below 1": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2.replace("20}", "20, gear_ratio: 0.01}"),
    "a gear ratio as a word": ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2.replace("20}", "20, gear_ratio: high}"),
    "a gear ratio of a prismatic joint": ROBOT_HEAD
    + "joints:\n"
    + JOINT_1
    + JOINT_2
    + "  - {name: joint3, type: prismatic, lower: 0, upper: 0.2, velocity: 0.5, acceleration: 5, gear_ratio: 50}\n",
    "three joints for a 2-joint plan": ROBOT_HEAD
    + "joints:\n"
    + JOINT_1
    + JOINT_2
    + "  - {name: joint3, type: prismatic, lower: 0, upper: 0.2, velocity: 0.5, acceleration: 5}\n",
}


def _cases(tmp: Path) -> dict[str, list]:
    """Each case's command line, its files made under tmp."""
    cases: dict[str, list] = {}
    calibration = tmp / "good.calibration.yaml"
    calibration.write_text(yaml.safe_dump(_calibration()))
    joints = tmp / "joints.csv"
    joints.write_text("q1_deg,q2_deg\n10,-20\n")
    for name, text in POINTS.items():
        path = tmp / f"points {name}.csv"
        path.write_text(text)
        cases[f"identify: {name}"] = ["identify", path]
    for name, data in POINTS_BYTES.items():
        path = tmp / f"points {name}.csv"
        path.write_bytes(data)
        cases[f"identify: {name}"] = ["identify", path]
    for name, edit in CALIBRATIONS.items():
        path = tmp / f"calibration {name}.yaml"
        path.write_text(yaml.safe_dump(_edited(edit)))
        cases[f"predict: {name}"] = ["predict", path, joints]
    for name, text in CALIBRATION_TEXTS.items():
        path = tmp / f"calibration {name}.yaml"
        path.write_text(text)
        cases[f"predict: {name}"] = ["predict", path, joints]
        cases[f"compensate: {name}"] = ["compensate", path, joints]
    for name, text in {
        "a prismatic joint 2": "q1_deg,q2_mm\n1,2\n",
        "three joints": "q1_deg,q2_deg,q3_deg\n1,2,3\n",
        "nan": "q1_deg,q2_deg\nnan,2\n",
        "header only": "q1_deg,q2_deg\n",
    }.items():
        path = tmp / f"joints {name}.csv"
        path.write_text(text)
        cases[f"predict joints: {name}"] = ["predict", calibration, path]
    for name, text in PLANS.items():
        path = tmp / f"plan {name}.yaml"
        path.write_text(text)
        cases[f"campaign plan: {name}"] = ["campaign", "--plan", path, "--bag-directory", tmp / "bags"]
    for name, text in ROBOTS.items():
        path = tmp / f"robot {name}.yaml"
        path.write_text(text)
        cases[f"campaign --check robot: {name}"] = ["campaign", "--check", "--robot", path]
    beyond = tmp / "joints beyond the limits.csv"
    beyond.write_text("q1_deg,q2_deg\n10,-20\n0,175\n")
    existing = tmp / "existing.csv"
    existing.write_text("kept\n")
    points = tmp / "paper.csv"
    shutil.copy(appendix_a_points(), points)
    bag = tmp / "bag"
    shutil.copytree(BAG, bag)
    (tmp / "a directory.csv").mkdir()
    cases |= {
        "no such points file": ["identify", tmp / "missing.csv"],
        "points: a directory": ["identify", tmp / "a directory.csv"],
        "no such calibration": ["predict", tmp / "missing.yaml", joints],
        "calibration: a directory": ["predict", tmp / "a directory.csv", joints],
        "no such joints file": ["predict", calibration, tmp / "missing.csv"],
        "compensate: targets without z": ["compensate", calibration, joints],
        "correct-joints of three joints": ["correct-joints", calibration, tmp / "joints three joints.csv"],
        "correct-joints with nan": ["correct-joints", calibration, tmp / "joints nan.csv"],
        "correct-joints --robot of other joints": [
            "correct-joints",
            calibration,
            joints,
            "--robot",
            tmp / "robot three joints for a 2-joint plan.yaml",
        ],
        "correct-joints of a pose beyond the limits": ["correct-joints", calibration, beyond],
        "compensate --frame world": ["compensate", calibration, joints, "--frame", "world"],
        "urdf --into without --joints": ["urdf", calibration, tmp / "out.urdf", "--into", points],
        "urdf --into a CSV": ["urdf", calibration, tmp / "out.urdf", "--into", points, "--joints", "a,b"],
        "urdf --joints without --into": ["urdf", calibration, tmp / "out.urdf", "--joints", "a,b"],
        "urdf onto the calibration": ["urdf", calibration, calibration, "--force"],
        "urdf --robot of other joints": [
            "urdf",
            calibration,
            tmp / "out.urdf",
            "--robot",
            tmp / "robot three joints for a 2-joint plan.yaml",
        ],
        "compensate --robot of other joints": [
            "compensate",
            calibration,
            joints,
            "--robot",
            tmp / "robot three joints for a 2-joint plan.yaml",
        ],
        "compensate --robot with limits in degrees": [
            "compensate",
            calibration,
            joints,
            "--robot",
            tmp / "robot limits in degrees.yaml",
        ],
        "unknown command": ["calibrate"],
        "identify without points": ["identify"],
        "identify --method neural": ["identify", points, "--method", "neural"],
        "identify --output onto its input": ["identify", points, "--output", points, "--force"],
        "identify --output into a missing directory": ["identify", points, "--output", tmp / "no" / "cal.yaml"],
        "identify --output onto a directory": ["identify", points, "--output", tmp / "a directory.csv", "--force"],
        "identify --output onto a device": ["identify", points, "--output", "/dev/null", "--force"],
        "identify --output under /proc": ["identify", points, "--output", "/proc/cal.yaml"],
        "identify --output onto a file without --force": ["identify", points, "--output", existing],
        "simulate --seed -1": ["simulate", tmp / "sim.csv", "--seed", "-1"],
        "simulate --validation-count 0": ["simulate", tmp / "sim.csv", "--validation-count", "0"],
        "simulate into a missing directory": ["simulate", tmp / "no" / "sim.csv"],
        "simulate onto a device": ["simulate", "/dev/null", "--force"],
        "simulate both outputs into one file": ["simulate", tmp / "sim.csv", "--validation", tmp / "sim.csv"],
        "simulate onto a file without --force": ["simulate", existing],
        "simulate --validation onto a file without --force": ["simulate", tmp / "sim.csv", "--validation", existing],
        "export onto the bag's own file": ["export", bag, bag / "paper_appendix_a.mcap", "--force"],
        "export onto a file without --force": ["export", bag, existing],
        "export of no bag": ["export", tmp / "missing", tmp / "out.csv"],
        "bag info of a directory that is no bag": ["bag", "info", tmp / "a directory.csv"],
        "bag recover of a directory without mcap": ["bag", "recover", tmp / "a directory.csv"],
        "bag recover of a complete bag": ["bag", "recover", bag],
        "bag from-csv onto an existing bag": ["bag", "from-csv", points, bag],
        "campaign --domain-id 500": ["campaign", "--domain-id", "500", "--bag-directory", tmp / "bags"],
        "replay --domain-id 500": ["replay", bag, "--domain-id", "500"],
        "check-tracker --domain-id 500": ["check-tracker", "--domain-id", "500"],
        "campaign --time-scale 0": ["campaign", "--time-scale", "0", "--bag-directory", tmp / "bags"],
        "campaign --time-scale nan": ["campaign", "--time-scale", "nan", "--bag-directory", tmp / "bags"],
        "campaign --method neural": ["campaign", "--method", "neural", "--bag-directory", tmp / "bags"],
        "campaign --beam-breaks 1.5": ["campaign", "--beam-breaks", "1.5", "--bag-directory", tmp / "bags"],
        "campaign --seed -3": ["campaign", "--seed", "-3", "--bag-directory", tmp / "bags"],
        "campaign --timeout -1": ["campaign", "--timeout", "-1", "--bag-directory", tmp / "bags"],
        "campaign --timeout shorter than the plan": ["campaign", "--timeout", "5", "--bag-directory", tmp / "bags"],
        "campaign --check --timeout shorter than the plan": ["campaign", "--check", "--timeout", "5"],
        "campaign --check of no robot file": ["campaign", "--check", "--robot", tmp / "missing.yaml"],
        "campaign --verify-cycles 1": ["campaign", "--verify-cycles", "1", "--bag-directory", tmp / "bags"],
        "campaign --check --verify-cycles -5": ["campaign", "--check", "--verify-cycles", "-5"],
        "report of no bag": ["report", tmp / "missing"],
        "report of a directory that is no bag": ["report", tmp / "a directory.csv"],
    }
    return cases


CAMPAIGN = BAG.parent / "paper_plan_campaign"
XACRO = (
    '<?xml version="1.0"?>\n<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="cell">\n'
    '  <xacro:include filename="included.xacro"/>\n  <link name="base_link"/>\n'
    '  <joint name="j1" type="revolute"><parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/>'
    '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>\n  <link name="l1"/>\n'
    '  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>'
    '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>\n  <link name="l2"/>\n</robot>\n'
)
INCLUDED = (
    '<?xml version="1.0"?>\n<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r"><link name="world"/></robot>\n'
)
SWEEP_1 = "  - {joint: 1, home: [0, -30], from: -15, to: 90, step: 5"
SWEEP_2 = "  - {joint: 2, home: [50, 0], from: -100, to: 30, step: 5"
SECOND_PASS_PLANS = {
    "a misspelt repeat": f"{SWEEP_1}, repaet: [0, 20]}}\n{SWEEP_2}}}\n",
    "a misspelt sweep key": f"{SWEEP_1}, stpe: 1}}\n{SWEEP_2}}}\n",
    "a repeat not among the sweep's values": f"{SWEEP_1}, repeat: [3]}}\n{SWEEP_2}}}\n",
    "a skip not among the sweep's values": f"{SWEEP_1}}}\n{SWEEP_2}, skip: [-31]}}\n",
    "a repeat beyond the joint limits": f"{SWEEP_1}}}\n{SWEEP_2}, repeat: [170]}}\n",
    "joint 1 swept only": f"{SWEEP_1}}}\n",
    "ten-thousandth-degree steps": "  - {joint: 1, home: [0, -30], from: 0, to: 100, step: 0.0001}\n",
}
INCH = 25.4


def _calibration_with(**values: float) -> dict:
    document = _calibration()
    for name, value in values.items():
        document["parameters"][name]["value"] = value
    return document


def _in_inches(lines: list[str]) -> list[str]:
    """The paper's points with the coordinates in inches, the header still saying mm."""
    rows = [lines[0]]
    for line in lines[1:]:
        cells = line.rstrip("\n").split(",")
        rows.append(",".join(cells[:3] + [f"{float(v) / INCH:.6f}" for v in cells[3:]]) + "\n")
    return rows


def _second_pass_cases(tmp: Path) -> dict[str, list]:
    """Issue 18's classes, on the files _cases made: outputs over inputs, names that escape, unbounded
    counts, geometries no SCARA has, plans read otherwise than they are written."""
    calibration, joints, points = tmp / "good.calibration.yaml", tmp / "joints.csv", tmp / "paper.csv"
    campaign = tmp / "campaign"
    shutil.copytree(CAMPAIGN, campaign)
    for side in (".calibration.yaml", ".verification.json"):
        shutil.copy(CAMPAIGN.with_name(CAMPAIGN.name + side), tmp / f"campaign{side}")
    (tmp / "cell.xacro").write_text(XACRO)
    (tmp / "included.xacro").write_text(INCLUDED)
    plan = tmp / "plan.yaml"
    plan.write_text(PLAN_HEAD + JOINTS + f"sweeps:\n{SWEEP_1}}}\n{SWEEP_2}}}\n")
    robot = Path(__file__).resolve().parents[1] / "scara_cpa_ros" / "config" / "paper_robot.yaml"
    a_file = tmp / "a file"
    a_file.write_text("kept\n")
    cases: dict[str, list] = {
        "report onto the bag's calibration": ["report", campaign, "-o", tmp / "campaign.calibration.yaml", "--force"],
        "report onto the bag's verification": ["report", campaign, "-o", tmp / "campaign.verification.json", "--force"],
        "report onto the bag's metadata": ["report", campaign, "-o", campaign / "metadata.yaml", "--force"],
        "report onto the bag's mcap": ["report", campaign, "-o", campaign / "paper_plan_campaign.mcap", "--force"],
        "simulate onto its plan": ["simulate", plan, "--plan", plan, "--force"],
        "simulate --validation onto its plan": [
            "simulate", tmp / "sim.csv", "--plan", plan, "--validation", plan, "--force",
        ],
        "urdf onto a file the xacro includes": [
            "urdf", calibration, tmp / "included.xacro", "--into", tmp / "cell.xacro", "--joints", "j1,j2", "--force",
        ],
        "urdf onto the xacro it merges into": [
            "urdf", calibration, tmp / "cell.xacro", "--into", tmp / "cell.xacro", "--joints", "j1,j2", "--force",
        ],
        "export onto the bag's metadata": ["export", campaign, campaign / "metadata.yaml", "--force"],
        "plan -o onto its robot": ["plan", robot, "-o", robot, "--force"],
        "plan --evaluate -o onto the plan": ["plan", robot, "--evaluate", plan, "-o", plan, "--force"],
        "bag from-csv into the CSV": ["bag", "from-csv", points, points],
        "campaign --name ../escape": ["campaign", "--name", "../escape", "--bag-directory", tmp / "bags"],
        "campaign --name of a path": ["campaign", "--name", tmp / "abs", "--bag-directory", tmp / "bags"],
        "campaign --name a/b": ["campaign", "--name", "a/b", "--bag-directory", tmp / "bags"],
        "campaign --name ..": ["campaign", "--name", "..", "--bag-directory", tmp / "bags"],
        "campaign --name empty": ["campaign", "--name", "", "--bag-directory", tmp / "bags"],
        "campaign --name with a space and a star": ["campaign", "--name", "my run*", "--bag-directory", tmp / "bags"],
        "campaign --check --name ../escape": ["campaign", "--check", "--name", "../escape"],
        "campaign --check --name of a path": ["campaign", "--check", "--name", "/tmp/abs"],
        "campaign --bag-directory /dev/null": ["campaign", "--bag-directory", "/dev/null"],
        "campaign --check --bag-directory /dev/null": ["campaign", "--check", "--bag-directory", "/dev/null"],
        "campaign --bag-directory a file": ["campaign", "--bag-directory", a_file],
        "campaign --check --bag-directory under a file": ["campaign", "--check", "--bag-directory", a_file / "bags"],
        "launch --name ../escape": ["launch", "--name", "../escape", "--bag-directory", tmp / "bags"],
        "simulate --validation-count 10^8": ["simulate", tmp / "sim.csv", "--validation-count", "100000000"],
        "identify --monte-carlo 10^6": ["identify", points, "--monte-carlo", "1000000"],
        "identify --monte-carlo 1": ["identify", points, "--monte-carlo", "1"],
        "plan --stops 10^6": ["plan", robot, "--stops", "1000000"],
        "plan --stops 0": ["plan", robot, "--stops", "0"],
        "bag from-csv of sweep 1 only": ["bag", "from-csv", tmp / "points only sweep 1.csv", tmp / "new bag"],
        "bag from-csv of every point the same": [
            "bag", "from-csv", tmp / "points every point the same.csv", tmp / "new bag",
        ],
    }  # fmt: skip
    rows = tmp / "points of a million rows and one.csv"
    rows.write_text(HEADER + "1,0,-30,100,200,300\n" * 1_000_001)
    cases["identify: a million rows and one"] = ["identify", rows]
    many_joints = tmp / "joints of a million rows and one.csv"
    many_joints.write_text("q1_deg,q2_deg\n" + "10,-20\n" * 1_000_001)
    cases["predict: a million joint rows and one"] = ["predict", calibration, many_joints]
    inches = tmp / "points in inches.csv"
    inches.write_text(_csv(_in_inches))
    cases["identify: inches labelled mm"] = ["identify", inches]
    cases["identify --method cpa: inches labelled mm"] = ["identify", inches, "--method", "cpa"]
    cases["bag from-csv: inches labelled mm"] = ["bag", "from-csv", inches, tmp / "new bag"]
    for name, document in {
        "a1 negative": _calibration_with(a1=-0.325),
        "a1 of 12.8 mm": _calibration_with(a1=0.0128),
        "a2 of 5 m": _calibration_with(a2=5.0),
    }.items():
        path = tmp / f"calibration {name}.yaml"
        path.write_text(yaml.safe_dump(document))
        for command in ("predict", "correct-joints"):
            cases[f"{command}: {name}"] = [command, path, joints]
        cases[f"urdf: {name}"] = ["urdf", path, tmp / "out.urdf"]
        cases[f"compensate: {name}"] = ["compensate", path, tmp / "targets.csv"]
    far = _calibration()
    far["base_in_tracker"][0][3] = 300.0
    (tmp / "calibration base 300 m away.yaml").write_text(yaml.safe_dump(far))
    cases["predict: base 300 m away"] = ["predict", tmp / "calibration base 300 m away.yaml", joints]
    (tmp / "targets.csv").write_text("x_mm,y_mm,z_mm\n-600,1500,-410\n")
    for name, nominal in {
        "a nominal a1 in inches": "{a1: 0.0128, a2: 0.275}",
        "a nominal a1 negative": "{a1: -0.325, a2: 0.275}",
        "no nominal a2": "{a1: 0.325}",
    }.items():
        path = tmp / f"robot {name}.yaml"
        path.write_text(ROBOT_HEAD + "joints:\n" + JOINT_1 + JOINT_2 + f"nominal: {nominal}\n")
        cases[f"campaign --check robot: {name}"] = ["campaign", "--check", "--robot", path]
    for name, sweeps in SECOND_PASS_PLANS.items():
        path = tmp / f"plan {name}.yaml"
        path.write_text(PLAN_HEAD + JOINTS + "sweeps:\n" + sweeps)
        cases[f"campaign --check plan: {name}"] = ["campaign", "--check", "--plan", path]
        cases[f"plan --evaluate: {name}"] = ["plan", robot, "--evaluate", path]
    unknown = tmp / "plan with an unknown top-level key.yaml"
    unknown.write_text(plan.read_text() + "cycles: 3\n")
    cases["campaign --check plan: an unknown top-level key"] = ["campaign", "--check", "--plan", unknown]
    singular = tmp / "plan every stop at home.yaml"
    singular.write_text(
        PLAN_HEAD + JOINTS + "stops:\n" + "".join(f"  - {{sweep: {k}, q: [0, 0]}}\n" for k in (1, 2) * 4)
    )
    cases["plan --evaluate: every stop at home"] = ["plan", robot, "--evaluate", singular]
    cases["campaign --check plan: every stop at home"] = ["campaign", "--check", "--plan", singular]
    return cases


CONTINUOUS_HEADER = "sweep,q1_deg,q2_deg,dq1_deg_s,dq2_deg_s,x_mm,y_mm,z_mm\n"
CONTINUOUS = (
    "  - {joint: 1, mode: continuous, home: [0, -30], from: -15, to: 90, speed: 20}\n"
    "  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, speed: 20}\n"
)


def _continuous_cases(tmp: Path) -> dict[str, list]:
    """Continuous acquisition's inputs: speed columns, continuous sweeps, a calibration's time offset."""
    joints, robot = (
        tmp / "joints.csv",
        Path(__file__).resolve().parents[1] / "scara_cpa_ros" / "config" / "paper_robot.yaml",
    )
    cases: dict[str, list] = {}
    for name, text in {
        "a speed for joint 1 only": "sweep,q1_deg,q2_deg,dq1_deg_s,x_mm,y_mm,z_mm\n1,0,0,5,1,2,3\n",
        "a prismatic speed for joint 2": "sweep,q1_deg,q2_deg,dq1_deg_s,dq2_mm_s,x_mm,y_mm,z_mm\n1,0,0,5,0,1,2,3\n",
        "a speed of 1e6 deg a s": CONTINUOUS_HEADER + "1,0,-30,1e6,0,100,200,300\n",
        "a speed of nan": CONTINUOUS_HEADER + "1,0,-30,nan,0,100,200,300\n",
    }.items():
        path = tmp / f"continuous points {name}.csv"
        path.write_text(text)
        cases[f"identify continuous: {name}"] = ["identify", path]
    plan = tmp / "continuous plan.yaml"
    plan.write_text(PLAN_HEAD + JOINTS + "sweeps:\n" + CONTINUOUS)
    for name, (old, new) in {
        "a step": ("speed: 20}", "speed: 20, step: 5}"),
        "no speed": (", speed: 20}", "}"),
        "speed 0": ("speed: 20}", "speed: 0}"),
        "a mode of its own": ("mode: continuous", "mode: sweep"),
        "faster than the joint": ("speed: 20}", "speed: 500}"),
        "from above to": ("from: -15, to: 90", "from: 90, to: -15"),
        "ramps beyond the limit": ("to: 90", "to: 150"),
    }.items():
        path = tmp / f"continuous plan {name}.yaml"
        path.write_text(plan.read_text().replace(old, new, 1))
        cases[f"plan --evaluate continuous: {name}"] = ["plan", robot, "--evaluate", path]
        cases[f"simulate --plan continuous: {name}"] = ["simulate", tmp / "sim.csv", "--plan", path]
        cases[f"campaign --check continuous: {name}"] = ["campaign", "--check", "--plan", path]
    cases |= {
        "campaign --tracker-clock-offset-ms nan": [
            "campaign",
            "--check",
            "--plan",
            plan,
            "--tracker-clock-offset-ms",
            "nan",
        ],
        "campaign --tracker-clock-offset-ms 20000": [
            "campaign",
            "--check",
            "--plan",
            plan,
            "--tracker-clock-offset-ms",
            "20000",
        ],
        "plan --continuous --speed-deg-s -1": [
            "plan",
            robot,
            "-o",
            tmp / "designed.yaml",
            "--continuous",
            "--speed-deg-s",
            "-1",
        ],
        "simulate --time-offset-ms nan": ["simulate", tmp / "sim.csv", "--plan", plan, "--time-offset-ms", "nan"],
        "simulate --time-offset-ms 20000": ["simulate", tmp / "sim.csv", "--plan", plan, "--time-offset-ms", "20000"],
        "simulate --rate-hz 0": ["simulate", tmp / "sim.csv", "--plan", plan, "--rate-hz", "0"],
    }
    slow = tmp / "continuous plan at 0.01 deg a s.yaml"
    slow.write_text(plan.read_text().replace("speed: 20", "speed: 0.01"))
    cases["simulate of a billion readings"] = ["simulate", tmp / "sim.csv", "--plan", slow]
    for name, entry in {
        "in hours": {"value": 0.001, "std": 1e-6, "unit": "h"},
        "of 100 s": {"value": 100.0, "std": 1e-6, "unit": "s"},
        "of a negative std": {"value": 0.001, "std": -1e-6, "unit": "s"},
        "as text": {"value": "3.7 ms", "std": None, "unit": "s"},
        "as a number": 0.0037,
    }.items():
        document = _calibration()
        document["time_offset"] = entry
        path = tmp / f"calibration time offset {name}.yaml"
        path.write_text(yaml.safe_dump(document))
        cases[f"predict: a time offset {name}"] = ["predict", path, joints]
    document = _calibration()
    document["frames"] = {"tracker": "map", "base": "world"}
    elsewhere = tmp / "calibration in map and world.yaml"
    elsewhere.write_text(yaml.safe_dump(document))
    robot = Path(__file__).resolve().parents[1] / "scara_cpa_ros" / "config" / "paper_robot.yaml"
    for command in (["predict", elsewhere, joints], ["compensate", elsewhere, joints],
                    ["correct-joints", elsewhere, joints], ["urdf", elsewhere, tmp / "frames.urdf"],
                    ["registry", "add", elsewhere, "--robot", robot, "--registry", tmp / "frames.sqlite"]):  # fmt: skip
        cases[f"{command[0]} {command[1] if command[0] == 'registry' else ''}: frames map and world"] = command
    return cases


def _third_pass_cases(tmp: Path) -> dict[str, list[object]]:
    """Issue 26's: registries named so that they cannot be used, and documents that would be read otherwise
    than written (a key given twice, true for a joint number)."""
    cases: dict[str, list[object]] = {
        f"registry list --registry {url}": ["registry", "list", "--registry", url]
        for url in ("postgresql://u@127.0.0.1:abc/db", "postgresql://u@[::1/db", "sqlite://",
                    "postgresql://u@127.0.0.1:70000/db")
    }  # fmt: skip
    robot = Path(__file__).resolve().parents[1] / "scara_cpa_ros" / "config" / "paper_robot.yaml"
    for name, sweeps in {
        "a key given twice": "sweeps:\n  - {joint: 1, home: [0, -30], from: -15, to: 90, step: 5, step: 50}\n",
        "joint: true": "sweeps:\n  - {joint: true, home: [0, -30], from: -15, to: 90, step: 5}\n",
    }.items():
        path = tmp / f"plan read otherwise {name}.yaml"
        path.write_text(PLAN_HEAD + JOINTS + sweeps)
        cases[f"plan --evaluate: {name}"] = ["plan", robot, "--evaluate", path]
        cases[f"campaign --check: {name}"] = ["campaign", "--check", "--plan", path]
    cases["history of a serial with a newline"] = ["history", "SER\nIAL", "--registry", tmp / "none.sqlite"]
    cases["registry add --serial ''"] = ["registry", "add", tmp / "none.yaml", "--robot", robot, "--serial", ""]
    bag = tmp / "sides" / BAG.name
    shutil.copytree(BAG, bag)
    (bag.parent / f"{bag.name}.calibration.yaml").write_text("a calibration\n")
    (bag.parent / f"{bag.name}.verification.json").write_text("{}\n")
    for side in (f"{bag.name}.calibration.yaml", f"{bag.name}.verification.json", "metadata.yaml"):
        at = bag / side if side == "metadata.yaml" else bag.parent / side
        cases[f"export BAG onto {side} --force"] = ["export", bag, at, "--force"]
    cases["identify BAG --output BAG.verification.json --force"] = [
        "identify", bag, "--output", bag.parent / f"{bag.name}.verification.json", "--force"]  # fmt: skip
    (tmp / "drift" / "X.logs").mkdir(parents=True)
    cases["check-drift --name X with X.logs there"] = ["check-drift", "--name", "X", "--bag-directory", tmp / "drift",
                                                       "--registry", tmp / "none.sqlite"]  # fmt: skip
    cases["campaign --check --name X with X.logs there"] = ["campaign", "--check", "--name", "X", "--bag-directory",
                                                            tmp / "drift"]  # fmt: skip
    simulated = tmp / "continuous simulated.csv"
    assert main(["simulate", str(simulated), "--plan", str(CONTINUOUS_PLAN), "--time-offset-ms", "3.7"]) == 0
    rows = [line.split(",") for line in simulated.read_text().splitlines()]
    header, first_of_2 = rows[0], next(r for r in rows[1:] if r[0] == "2")
    edits = {
        "every speed in millionths": lambda column, row: (
            str(float(row[column]) * 1e-6) if header[column].startswith("dq") else row[column]
        ),
        "joint 2 given a speed but never moving": lambda column, row: (
            first_of_2[column] if header[column] == "q2_deg" and row[0] == "2" else row[column]
        ),
    }
    for name, edit in edits.items():
        path = tmp / f"continuous points {name}.csv"
        lines = [",".join(header), *(",".join(edit(c, row) for c in range(len(row))) for row in rows[1:])]
        path.write_text("\n".join(lines) + "\n")
        cases[f"identify continuous: {name}"] = ["identify", path, "--output", tmp / "offset.yaml"]
    simulated.unlink()
    endless = tmp / "continuous plan at 1e-300 deg a s.yaml"
    endless.write_text(PLAN_HEAD + JOINTS + "sweeps:\n  - {joint: 1, mode: continuous, home: [0, -30], from: -15, "
                       "to: 90, speed: 1.0e-300}\n  - {joint: 2, mode: continuous, home: [50, 0], from: -100, to: 30, "
                       "speed: 60}\n")  # fmt: skip
    cases["plan --evaluate: a sweep of 1e-300 deg a s"] = ["plan", robot, "--evaluate", endless]
    cases["campaign --check: a sweep of 1e-300 deg a s"] = ["campaign", "--check", "--plan", endless]
    joint_2 = "  - {joint: 2, home: [50, 0], from: -100, to: 30, step: 5}\n"
    for name, sweep_1 in {
        "continuous from -15 to -14.999 deg": "{joint: 1, mode: continuous, home: [0, -30], from: -15, to: -14.999, "
        "speed: 60}",
        "values 0, 10 three times": "{joint: 1, home: [0, -30], values: [0, 10, 0, 10, 0, 10]}",
        "a 0.5 deg sweep": "{joint: 1, home: [0, -30], from: 0, to: 0.5, step: 0.1}",
        "continuous, 0.088 s at constant speed": "{joint: 1, mode: continuous, home: [0, -30], from: -15, to: 0, "
        "speed: 170}",
    }.items():
        path = tmp / f"plan the identification refuses {name}.yaml"
        path.write_text(PLAN_HEAD + JOINTS + f"sweeps:\n  - {sweep_1}\n" + joint_2)
        cases[f"plan --evaluate: {name}"] = ["plan", robot, "--evaluate", path]
        cases[f"campaign --check: {name}"] = ["campaign", "--check", "--plan", path]
        cases[f"simulate --plan: {name}"] = ["simulate", tmp / "never.csv", "--plan", path]
    lines = appendix_a_points().read_text().splitlines()
    for name, (columns, cells) in {"five covariance columns": ("cov_xx_mm2,cov_xy_mm2,cov_xz_mm2,cov_yy_mm2,"
                                                               "cov_yz_mm2", "1e-4,0,0,1e-4,0"),
                                   "a covariance not positive definite": (",".join(
                                       ["cov_xx_mm2", "cov_xy_mm2", "cov_xz_mm2", "cov_yy_mm2", "cov_yz_mm2",
                                        "cov_zz_mm2"]), "1e-4,0,0,-1e-4,0,1e-4")}.items():  # fmt: skip
        path = tmp / f"points with {name}.csv"
        path.write_text("\n".join([f"{lines[0]},{columns}", *(f"{line},{cells}" for line in lines[1:])]) + "\n")
        cases[f"identify: {name}"] = ["identify", path]
    cases["campaign --check --tracker emscon of a continuous plan at time scale 12"] = [
        "campaign", "--check", "--tracker", "emscon", "--plan", CONTINUOUS_PLAN]  # fmt: skip
    calibration = BAG.parent / "paper_plan_campaign.calibration.yaml"
    from_csv = tmp / "calibration of a points file.yaml"
    assert main(["identify", str(appendix_a_points()), "--output", str(from_csv)]) == 0
    paper_bag = BAG.parent / "paper_plan_campaign"
    for name, (of, bag) in {"another campaign's bag": (calibration, BAG),
                            "a points file's calibration": (from_csv, paper_bag)}.items():  # fmt: skip
        cases[f"registry add CAL --bag of {name}"] = ["registry", "add", of, "--robot", robot, "--bag", bag,
                                                      "--registry", tmp / "none.sqlite"]  # fmt: skip
    return cases


def _snapshot(directory: Path) -> dict[str, tuple[int, ...]]:
    """Every path under `directory` with what a write, a replacement or a chmod changes (hashing the
    corpus's 30 MB of bags twice a case took longer than the cases)."""
    state = {}
    for path in directory.rglob("*"):
        status = path.lstat()
        state[str(path)] = (status.st_ino, status.st_mode, status.st_size, status.st_mtime_ns, status.st_ctime_ns)
    return state


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("corpus")
    cases = _cases(tmp)
    second_pass = _second_pass_cases(tmp) | _continuous_cases(tmp) | _third_pass_cases(tmp)
    assert not cases.keys() & second_pass.keys()
    return tmp, cases | second_pass, len(second_pass)


def test_the_corpus_is_large(corpus):
    assert len(corpus[1]) >= 80
    assert corpus[2] >= 40


def test_every_bad_input_is_one_line_exit_2_and_touches_nothing(corpus, capsys):
    tmp, cases, _ = corpus
    failures = []
    for name, args in cases.items():
        before = _snapshot(tmp)
        null = Path("/dev/null").stat()
        capsys.readouterr()
        try:
            code = main([str(a) for a in args])
        except SystemExit as exit_:  # argparse's usage errors
            code = exit_.code
        captured = capsys.readouterr()
        lines = captured.err.splitlines()
        if code != 2 or len(lines) != 1 or "Traceback" in captured.err or captured.out:
            failures.append(f"{name}: exit {code}, stderr {captured.err!r}, stdout {captured.out[:200]!r}")
        elif _snapshot(tmp) != before or not Path("/dev/null").is_char_device() or Path("/dev/null").stat() != null:
            failures.append(f"{name}: a file was written or changed")
    assert not failures, "\n".join(failures)


@pytest.mark.parametrize(
    "environment, expected",
    [({"XDG_DATA_HOME": "/dev/null"}, "the default registry's directory /dev/null/scara_cpa_ros cannot be made"),
     ({"SCARA_CPA_REGISTRY": "  "}, "SCARA_CPA_REGISTRY is '  ': give an SQLite file")],
)  # fmt: skip
def test_a_registry_the_environment_names_badly_is_refused_in_one_line(environment, expected, monkeypatch, capsys):
    monkeypatch.delenv("SCARA_CPA_REGISTRY", raising=False)
    for name, value in environment.items():
        monkeypatch.setenv(name, value)
    assert main(["registry", "list"]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and expected in err, err


@pytest.mark.parametrize(
    "url", ["postgresql://u:s3cret@127.0.0.1:1/db", "postgresql://u@127.0.0.1:1/db?password=s3cret&sslmode=disable",
            "postgresql://u:s3cret@127.0.0.1:abc/db"]
)  # fmt: skip
def test_a_registry_s_password_is_never_printed(url, capsys):
    assert main(["registry", "list", "--registry", url]) == 2
    captured = capsys.readouterr()
    assert "s3cret" not in captured.out + captured.err and "***" in captured.out + captured.err, captured


@pytest.mark.parametrize("value", ["999", "-1", "233", "abc", "1e2"])
def test_a_ros_domain_id_in_the_environment_is_checked_as_domain_id_is(value, monkeypatch, capsys):
    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    assert main(["campaign", "--check"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"scara-cpa: error: ROS_DOMAIN_ID={value!r} in the environment is not one of 0-232, the ROS "
        "domains of one machine: set it to one of them, or unset it\n"
    )

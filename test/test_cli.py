"""The scara-cpa command as other tools use it: identify, predict, compare, compensate, simulate."""

import json
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from scara_cpa_ros.config import config_file
from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.paper import appendix_a_points

PAPER = appendix_a_points()


def test_identify_prints_a_readable_table(scara_cpa):
    run = scara_cpa("identify", PAPER)
    # The paper's real arm leaves structure against each joint's value (test_lack_of_fit): one line each.
    assert run.code == 0 and [line.split("joint ")[1][:1] for line in run.err.splitlines()] == ["1", "2"]
    lines = run.out.splitlines()
    assert lines[1].split() == ["parameter", "value", "unit", "std"]
    a1 = next(line for line in lines if line.startswith("a1 "))
    assert a1.split()[2] == "mm" and float(a1.split()[1]) == pytest.approx(325.03, abs=0.01)
    assert any(line.startswith("residuals (mm): mean") for line in lines)
    assert any("joint 1 (mm): flatness" in line for line in lines)
    assert any("eq. 13" in line or "least-squares values" in line for line in lines)


@pytest.mark.parametrize("method", ["vector", "cpa", "dh1", "dh2"])
def test_identify_json_is_one_object_in_si(method, scara_cpa):
    run = scara_cpa("identify", PAPER, "--method", method, "--json")
    assert run.code == 0
    document = json.loads(run.out)
    assert document["format_version"] == 3 and document["method"] == method
    geometry = {n for n in document["parameters"] if not n.startswith(("te", "lm"))}  # the lack of fit counted
    assert geometry == {"a1", "a2", "d2", "dtheta1", "dtheta2", "I2", "J2"}
    a1 = document["parameters"]["a1"]
    assert a1["unit"] == "m" and a1["value"] == pytest.approx(0.325034, abs=1e-5)
    assert document["parameters"]["dtheta2"]["unit"] == "rad"
    assert document["parameters"]["I2"]["unit"] == "1"
    if method == "vector":
        assert all(entry["std"] is not None for entry in document["parameters"].values())
    if method == "cpa":
        assert document["parameters"]["a1"]["std"] is None
    base = np.array(document["base_in_tracker"])
    assert base.shape == (4, 4) and base[3].tolist() == [0, 0, 0, 1]
    assert base[1, 3] == pytest.approx(2.0446, abs=1e-3)  # metres
    residuals = document["residuals"]
    assert 0 < residuals["overall"]["mean"] < residuals["overall"]["max"] < 2e-4
    assert set(residuals["per_sweep"]) == {"1", "2"}
    assert {"mean", "max"} <= set(residuals["per_sweep"]["2"])


def test_units_are_read_column_by_column(scara_cpa, write_csv):
    rows = [line.split(",") for line in PAPER.read_text().strip().splitlines()[1:]]
    text = "sweep,q1_rad,q2_deg,x_m,y_mm,z_m\n" + "".join(
        f"{r[0]},{np.deg2rad(float(r[1])):.12f},{r[2]},{float(r[3]) / 1e3:.9f},{r[4]},{float(r[5]) / 1e3:.9f}\n"
        for r in rows
    )
    mixed = json.loads(scara_cpa("identify", write_csv(text), "--json").out)
    plain = json.loads(scara_cpa("identify", PAPER, "--json").out)
    for name, entry in plain["parameters"].items():
        assert mixed["parameters"][name]["value"] == pytest.approx(entry["value"], abs=1e-10)


def test_output_calibration_round_trips_and_is_not_overwritten(scara_cpa, tmp_path):
    output = tmp_path / "cal.yaml"
    assert scara_cpa("identify", PAPER, "--output", output).code == 0
    document = yaml.safe_load(output.read_text())
    # The paper's arm leaves structure: its u counts harmonics not fitted, at 0, carried as joint errors.
    assert document["format"] == "scara_cpa_ros/calibration" and document["format_version"] == 3
    assert {e["value"] for n, e in document["parameters"].items() if n.startswith(("te", "lm"))} == {0.0}
    assert document["frames"] == {"tracker": "laser_tracker", "base": "scara_base"}
    model = read_calibration(output)
    assert model.parameters["a2"] == pytest.approx(document["parameters"]["a2"]["value"])
    before = output.read_bytes()
    run = scara_cpa("identify", PAPER, "--method", "cpa", "--output", output)
    assert run.code == 2 and "exists: choose another path or pass --force to replace it" in run.err
    assert output.read_bytes() == before
    assert scara_cpa("identify", PAPER, "--method", "cpa", "--output", output, "--force").code == 0
    assert yaml.safe_load(output.read_text())["method"] == "cpa"


def test_predict_reproduces_the_measured_points(scara_cpa, tmp_path):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    run = scara_cpa("predict", output, PAPER)
    assert run.code == 0
    lines = run.out.strip().splitlines()
    assert lines[0] == "x_mm,y_mm,z_mm,u_x_mm,u_y_mm,u_z_mm"
    predicted = np.array([[float(v) for v in line.split(",")[:3]] for line in lines[1:]])
    measured = np.genfromtxt(PAPER, delimiter=",", names=True)
    measured = np.column_stack([measured["x_mm"], measured["y_mm"], measured["z_mm"]])
    assert np.linalg.norm(predicted - measured, axis=1).max() < 0.06  # mm: the vector model's max residual


def test_a_calibration_of_format_version_2_naming_its_method_model_predicts_as_the_latest(scara_cpa, tmp_path):
    latest = tmp_path / "cal.yaml"
    assert scara_cpa("identify", PAPER, "--output", latest).code == 0
    document = yaml.safe_load(latest.read_text())
    document["model"] = document.pop("method")
    document["format_version"] = 2
    earlier = tmp_path / "earlier.yaml"
    earlier.write_text(yaml.safe_dump(document))
    assert scara_cpa("predict", earlier, PAPER).out == scara_cpa("predict", latest, PAPER).out != ""


def test_the_option_model_of_earlier_versions_is_refused_naming_method(capsys):
    from scara_cpa_ros.cli.main import main

    for command in (["identify", str(PAPER)], ["campaign"]):
        with pytest.raises(SystemExit) as exit_info:
            main([*command, "--model", "cpa"])
        assert exit_info.value.code == 2
        assert capsys.readouterr().err == (f"scara-cpa {command[0]}: error: --model is now --method: give --method "
                                           f"vector|cpa|dh1|dh2 (see scara-cpa {command[0]} --help)\n")  # fmt: skip


def test_predict_errors(scara_cpa, tmp_path, write_csv):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    joints = write_csv("q1_deg,q2_deg,q3_mm\n0,0,0\n", "joints.csv")
    run = scara_cpa("predict", output, joints)
    assert run.code == 2
    assert "joints are RRP (from the column units), the calibration is of a RR robot" in run.err
    bad = write_csv("format: something-else\n", "bad.yaml")
    run = scara_cpa("predict", bad, PAPER)
    assert run.code == 2 and "not a scara_cpa_ros calibration file" in run.err
    run = scara_cpa("predict", tmp_path / "missing.yaml", PAPER)
    assert run.code == 2 and "no such file: give a calibration written by scara-cpa identify --output" in run.err
    document = yaml.safe_load(output.read_text())
    document["base_in_tracker"][0][0] = 3.0
    broken = write_csv(yaml.safe_dump(document), "broken.yaml")
    run = scara_cpa("predict", broken, PAPER)
    assert run.code == 2 and "rotation is not orthonormal" in run.err


def test_compare_prints_table_6(scara_cpa, tmp_path):
    points, validation = tmp_path / "points.csv", tmp_path / "validation.csv"
    run = scara_cpa("simulate", points, "--validation", validation, "--seed", "3")
    assert run.code == 0 and points.exists() and validation.exists()
    run = scara_cpa("compare", points, validation)
    assert run.code == 0
    lines = run.out.strip().splitlines()
    assert lines[1].split() == ["method", "max", "error", "(mm)", "mean", "error", "(mm)"]
    table = {line.split()[0]: (float(line.split()[1]), float(line.split()[2])) for line in lines[2:]}
    assert set(table) == {"vector", "cpa", "dh1", "dh2"}
    assert table["vector"][1] < table["dh1"][1]


def test_simulate_refuses_to_overwrite(scara_cpa, tmp_path):
    points = tmp_path / "points.csv"
    points.write_text("keep")
    run = scara_cpa("simulate", points)
    assert run.code == 2 and "exists" in run.err and points.read_text() == "keep"


def test_compensate_puts_the_target_on_the_requested_points(scara_cpa, tmp_path, write_csv):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    model = read_calibration(output)
    q = np.deg2rad([[20.0, -40.0], [60.0, -90.0]])
    goal_mm = model.target_in_tracker(q) * 1e3
    targets = write_csv("x_mm,y_mm,z_mm\n" + "".join(",".join(f"{v:.6f}" for v in p) + "\n" for p in goal_mm))
    run = scara_cpa("compensate", output, targets)
    assert run.code == 0
    lines = run.out.strip().splitlines()
    assert lines[0] == "q1_deg,q2_deg,error_mm,u_x_mm,u_y_mm,u_z_mm"
    solved = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    np.testing.assert_allclose(solved[:, :2], np.rad2deg(q), atol=1e-6)
    assert solved[:, 2].max() < 1e-5


def test_demo_runs_the_main_job(scara_cpa):
    run = scara_cpa("demo", "--seed", "2")
    assert run.code == 0
    assert "a simulated campaign (seed 2)" in run.out
    assert "vector model against the true robot" in run.out


def test_a_calibration_in_mm_and_degrees_is_converted_not_ignored(scara_cpa, tmp_path):
    si = tmp_path / "si.yaml"
    assert scara_cpa("identify", appendix_a_points(), "--output", si).code == 0
    document = yaml.safe_load(si.read_text())
    for entry in document["parameters"].values():
        if entry["unit"] == "m":
            entry.update(value=entry["value"] * 1e3, unit="mm")
        elif entry["unit"] == "rad":
            entry.update(value=float(np.rad2deg(entry["value"])), unit="deg")
    human = tmp_path / "human.yaml"
    human.write_text(yaml.safe_dump(document))
    joints = tmp_path / "joints.csv"
    joints.write_text("q1_deg,q2_deg\n10,-20\n45,60\n")
    from_si, from_human = scara_cpa("predict", si, joints), scara_cpa("predict", human, joints)
    assert from_si.code == from_human.code == 0
    np.testing.assert_allclose(
        np.loadtxt(from_human.out.splitlines()[1:], delimiter=","),
        np.loadtxt(from_si.out.splitlines()[1:], delimiter=","),
        atol=1e-6,
    )


def test_compensate_refuses_targets_out_of_reach_naming_their_lines(scara_cpa, tmp_path, write_csv):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    model = read_calibration(output)
    reachable = model.target_in_tracker(np.deg2rad([[20.0, -40.0]]))[0]
    far = model.T_tracker_base.apply([2.0, 0.0, 0.0])
    on_axis = model.T_tracker_base.apply([0.0, 0.0, 0.0])
    folded = model.T_tracker_base.apply([0.02, 0.0, 0.0])
    rows = [reachable, far, on_axis, folded]
    targets = write_csv("x_mm,y_mm,z_mm\n" + "".join(",".join(f"{v * 1e3:.6f}" for v in p) + "\n" for p in rows))
    run = scara_cpa("compensate", output, targets)
    assert run.code == 2 and run.out == ""
    (line,) = run.err.splitlines()
    assert "3 targets out of reach: line 3 is 2000.000 mm from axis 1, the arm reaches" in line
    assert "line 4 is on axis 1 (a singularity" in line and "line 5 is 20.000 mm from axis 1, the arm folded" in line


def test_compensate_gives_each_angle_within_half_a_turn(scara_cpa, tmp_path, write_csv):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    model = read_calibration(output)
    q = np.deg2rad([[170.0, -150.0], [-175.0, 160.0], [90.0, -179.0]])
    goal_mm = model.target_in_tracker(q) * 1e3
    targets = write_csv("x_mm,y_mm,z_mm\n" + "".join(",".join(f"{v:.6f}" for v in p) + "\n" for p in goal_mm))
    for elbow in ("negative", "positive"):
        run = scara_cpa("compensate", output, targets, "--elbow", elbow)
        assert run.code == 0, run.err
        solved = np.array([[float(v) for v in line.split(",")] for line in run.out.strip().splitlines()[1:]])
        # Within half a turn; the other elbow leaves the 2R arm's small height difference (error_mm).
        assert np.all(np.abs(solved[:, :2]) <= 180.0) and solved[:, 2].max() < 0.05


def test_compensate_with_a_robot_turns_angles_into_its_limits_and_refuses_beyond(scara_cpa, tmp_path, write_csv):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    model = read_calibration(output)
    robot = tmp_path / "robot.yaml"
    # Joint 1 from 90 to 400 deg: 20 deg is reached as 380 deg; joint 2 within +-145 deg.
    robot.write_text(
        config_file("paper_robot.yaml").read_text().replace("lower: -2.6179938780, upper: 2.6179938780",
                                                             "lower: 1.5707963268, upper: 6.9813170080")
    )  # fmt: skip
    q = np.deg2rad([[20.0, -40.0], [120.0, -100.0]])
    goal_mm = model.target_in_tracker(q) * 1e3
    targets = write_csv("x_mm,y_mm,z_mm\n" + "".join(",".join(f"{v:.6f}" for v in p) + "\n" for p in goal_mm))
    run = scara_cpa("compensate", output, targets, "--robot", robot)
    assert run.code == 0, run.err
    solved = np.loadtxt(run.out.splitlines()[1:], delimiter=",")
    np.testing.assert_allclose(solved[:, :2], [[380.0, -40.0], [120.0, -100.0]], atol=1e-6)
    # The other elbow puts joint 2 at +150 deg for the second target: beyond its +-145 deg.
    far = np.deg2rad([[120.0, -150.0]])
    targets = write_csv("x_mm,y_mm,z_mm\n" + ",".join(f"{v:.6f}" for v in model.target_in_tracker(far)[0] * 1e3))
    run = scara_cpa("compensate", output, targets, "--robot", config_file("paper_robot.yaml"))
    assert run.code == 2 and run.out == ""
    assert run.err.strip().endswith(
        "1 targets need a joint beyond the limits of the robot paper_scara: line 2 needs joint2 at -150.000 deg: "
        "try the other --elbow, or remove them"
    )


def test_compensate_refuses_a_robot_of_other_joints(scara_cpa, tmp_path, write_csv):
    output = tmp_path / "cal.yaml"
    scara_cpa("identify", PAPER, "--output", output)
    targets = write_csv("x_mm,y_mm,z_mm\n1,2,3\n")
    run = scara_cpa("compensate", output, targets, "--robot", config_file("four_axis_robot.yaml"))
    assert run.code == 2 and "the robot four_axis_scara has RRPR joints, the calibration" in run.err


@pytest.mark.parametrize(("umask", "mode"), [(0o022, 0o644), (0o027, 0o640)])
def test_every_file_written_is_an_ordinary_file_under_the_umask(umask, mode, scara_cpa, tmp_path):
    """A calibration, an exported CSV, a URDF, a report and a bag's files, as any new file of the user's:
    readable by the robot controller's account or a web server where the umask lets them."""
    bag = Path(__file__).resolve().parents[1] / "bags" / "paper_plan_campaign"
    calibration = tmp_path / "cal.yaml"
    previous = os.umask(umask)
    try:
        assert scara_cpa("identify", appendix_a_points(), "--output", calibration).code == 0
        assert scara_cpa("export", bag, tmp_path / "points.csv").code == 0
        assert scara_cpa("urdf", calibration, tmp_path / "robot.urdf").code == 0
        assert scara_cpa("report", bag, "-o", tmp_path / "report.html").code == 0
        assert scara_cpa("bag", "from-csv", appendix_a_points(), tmp_path / "bag").code == 0
    finally:
        os.umask(previous)
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert len(written) == 6  # the bag: its metadata.yaml and one MCAP file
    assert {p.name: oct(p.stat().st_mode & 0o777) for p in written} == {p.name: oct(mode) for p in written}


# A signal while the commands' modules load, as CPython and rclpy let it out: across an exec() (a dataclass or a
# namedtuple being made: CPython then ends the process by SIGINT unless told otherwise), and wrapped in an
# ImportError (rclpy's C extension, when it comes during its initialization).
_INTERRUPTED_IMPORT = {
    "across an exec": 'exec("import os, signal, time\\nos.kill(os.getpid(), signal.SIGINT)\\ntime.sleep(5)")',
    "wrapped in an ImportError": (
        "import os, signal, time\n"
        "try:\n    os.kill(os.getpid(), signal.SIGTERM); time.sleep(5)\n"
        "except KeyboardInterrupt:\n    raise ImportError('initialization failed') from None"
    ),
}


# Where the interrupted import is: as the commands' modules load, or in a command (a campaign's rclpy).
_INTERRUPTED_PHASE = {
    "while the command starts": (
        "cli.build_parser = interrupted",
        "scara-cpa: interrupted while starting: nothing was run, no bag was recorded\n",
    ),
    "while the command runs": (
        "import argparse\nparser = argparse.ArgumentParser()\nparser.set_defaults(run=lambda _args: interrupted())\n"
        "cli.build_parser = lambda: parser",
        "",
    ),
}


@pytest.mark.timeout(120)
@pytest.mark.parametrize("phase", list(_INTERRUPTED_PHASE))
@pytest.mark.parametrize("how", list(_INTERRUPTED_IMPORT))
def test_a_signal_in_an_import_is_the_quiet_exit_130(how, phase, tmp_path):
    import subprocess
    import sys

    interrupted = "\n".join(["def interrupted():", *("    " + line for line in _INTERRUPTED_IMPORT[how].split("\n"))])
    patch, stderr = _INTERRUPTED_PHASE[phase]
    module = f"import scara_cpa_ros.cli.main as cli\n{interrupted}\n{patch}\ncli.run()\n"
    (tmp_path / "interrupted_start.py").write_text(module)
    # Run with -m, as the graph and the tests run scara-cpa: that is where CPython exits by SIGINT.
    command = [sys.executable, "-m", "interrupted_start"]
    run = subprocess.run(command, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert (run.returncode, run.stderr) == (130, stderr), run


@pytest.mark.timeout(120)
@pytest.mark.parametrize("command", ["campaign", "launch", "check-drift"])
def test_a_graph_command_interrupted_before_its_first_node_says_so_and_leaves_nothing(command, tmp_path):
    import subprocess
    import sys

    # The signal comes while the simulated robot is drawn, before the graph: what a loaded machine meets 1 s in.
    module = (
        "import os, signal, sys, time\nimport scara_cpa_ros.cli.main as cli\n"
        "from scara_cpa_ros.cli import drift_commands, graph_commands\n"
        "def interrupted(*_args):\n    os.kill(os.getpid(), signal.SIGTERM)\n    time.sleep(5)\n"
        "graph_commands.simulated_truth = drift_commands.simulated_truth = interrupted\n"
        f"sys.argv[1:] = [{command!r}, '--bag-directory', 'bags', '--name', 'cut']\ncli.run()\n"
    )
    (tmp_path / "interrupted_set_up.py").write_text(module)
    run = subprocess.run([sys.executable, "-m", "interrupted_set_up"], capture_output=True, text=True, timeout=60,
                         cwd=tmp_path)  # fmt: skip
    assert (run.returncode, run.stderr) == (130, "interrupted before any node started; no bag was recorded\n"), run
    assert not (tmp_path / "bags").exists()

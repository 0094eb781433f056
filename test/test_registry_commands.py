"""`scara-cpa registry` and `history` as a user runs them: on the default SQLite registry and on PostgreSQL."""

from __future__ import annotations

import json
import uuid
from pathlib import Path

import numpy as np
import pytest
import yaml

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.cli.registry_commands import record_campaign
from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import points_csv_text
from scara_cpa_ros.registry import Registry, registry_url
from scara_cpa_ros.robot import read_robot
from scara_cpa_ros.sequencing import paper_plan
from scara_cpa_ros.sim.campaign import defective, paper_truth, simulate_campaign

ROBOT = config_file("paper_robot.yaml")


@pytest.fixture(scope="module")
def calibrations(tmp_path_factory):
    """Two calibrations of one robot from CSVs (two simulated campaigns of the same robot, other noise)."""
    from scara_cpa_ros.cli.main import main

    directory = tmp_path_factory.mktemp("calibrations")
    truth = defective(paper_truth(), np.random.default_rng(4))
    made = []
    for noise in (1, 2):
        points, calibration = directory / f"points_{noise}.csv", directory / f"cal_{noise}.yaml"
        points.write_text(points_csv_text(simulate_campaign(truth, paper_plan(), np.random.default_rng(noise))))
        assert main(["identify", str(points), "--output", str(calibration)]) in (0, None)
        made.append(calibration)
    return made


@pytest.fixture(params=["sqlite", "postgresql"])
def registry(request):
    """--registry for the test: the default (SCARA_CPA_REGISTRY of the test's own), or a PostgreSQL database."""
    if request.param == "sqlite":
        return []
    server = request.getfixturevalue("postgres")
    return ["--registry", server.create_database(f"commands_{uuid.uuid4().hex[:12]}")]


def test_a_calibration_is_added_once_listed_and_given_back_whole(calibrations, registry, scara_cpa, tmp_path,
                                                                  own_registry):  # fmt: skip
    first, second = calibrations
    run = scara_cpa("registry", "add", first, "--robot", ROBOT, *registry)
    assert run.code == 0, run.err
    assert "calibration #1 of robot SIM-PAPER-SCARA recorded in the registry" in run.out
    assert run.err.startswith(f"registry: {registry[1] if registry else own_registry}")
    again = scara_cpa("registry", "add", first, "--robot", ROBOT, *registry)
    assert again.code == 0 and "#1 of robot SIM-PAPER-SCARA was recorded already" in again.out
    assert scara_cpa("registry", "add", second, "--robot", ROBOT, *registry).code == 0
    listing = json.loads(scara_cpa("registry", "list", "--json", *registry).out)
    (robot,) = listing["robots"]
    assert robot["serial"] == "SIM-PAPER-SCARA" and [c["id"] for c in robot["calibrations"]] == [1, 2]
    got = tmp_path / "got.yaml"
    run = scara_cpa("registry", "get", "SIM-PAPER-SCARA", "-o", got, *registry)
    assert run.code == 0, run.err
    assert got.read_bytes() == second.read_bytes()
    date = robot["calibrations"][0]["date"]
    run = scara_cpa("registry", "get", "SIM-PAPER-SCARA", "--at", "2000-01-01", "-o", tmp_path / "x.yaml", *registry)
    assert run.code == 2 and "no calibration at or before 2000-01-01" in run.err
    # The very date the listing shows (to the second; the record keeps its microseconds) takes its calibration.
    for at in (date, date.replace("-", "").replace(":", "")[:8]):
        run = scara_cpa("registry", "get", "SIM-PAPER-SCARA", "--at", at, "-o", tmp_path / "at.yaml", "--force",
                        *registry)  # fmt: skip
        assert run.code == 0 and ("calibration #1 " in run.out or "calibration #2 " in run.out), run.err
    if not registry:  # the registry's own files are never an output, --force or not, there yet or not
        for own in (
            own_registry,
            *(own_registry.with_name(own_registry.name + x) for x in ("-wal", "-shm", "-journal")),
        ):
            for command in (["registry", "get", "SIM-PAPER-SCARA"], ["history", "SIM-PAPER-SCARA"]):
                run = scara_cpa(*command, "-o", own, "--force")
                assert run.code == 2 and f"{own} is one of the registry {own_registry}'s files" in run.err, run.err
        assert scara_cpa("registry", "list").code == 0 and own_registry.exists()
    run = scara_cpa("history", "NO-SUCH", *registry)
    assert run.code == 2 and "robot NO-SUCH: no calibration in the registry" in run.err
    assert "(robots: SIM-PAPER-SCARA)" in run.err
    assert date.endswith("Z")


def test_history_shows_each_parameter_s_change_and_its_significance(calibrations, registry, scara_cpa, tmp_path):
    for calibration in calibrations:
        assert scara_cpa("registry", "add", calibration, "--robot", ROBOT, *registry).code == 0
    page = tmp_path / "history.html"
    run = scara_cpa("history", "SIM-PAPER-SCARA", "--json", "-o", page, *registry)
    assert run.code == 0, run.err
    history = json.loads(run.out)
    first, second = history["calibrations"]
    assert first["parameters"]["a2"]["change"] is None and first["position_change"] is None
    a2 = second["parameters"]["a2"]
    documents = [yaml.safe_load(c.read_text())["parameters"]["a2"] for c in calibrations]
    assert a2["change"] == pytest.approx(documents[1]["value"] - documents[0]["value"], abs=1e-12)
    assert a2["significance"] == pytest.approx(a2["change"] / a2["change_std"])  # signed as the change
    fixed = [p for p in second["parameters"].values() if p["change_std"] == 0]
    assert fixed and all(p["significance"] is None for p in fixed)  # dtheta1 = 0 by convention: no figure
    # The same robot measured twice: no parameter moved beyond its uncertainty, nor did the target.
    assert all(abs(p["significance"]) < 4 for p in second["parameters"].values() if p["significance"] is not None)
    change = second["position_change"]
    assert 0 < change["largest_m"] < 4 * change["u_m"]
    html = page.read_text()
    assert html.startswith("<!DOCTYPE html>") and "Calibration history: SIM-PAPER-SCARA" in html
    assert html.count("<img") >= 5  # a figure per parameter not fixed by convention
    text = scara_cpa("history", "SIM-PAPER-SCARA", *registry).out
    assert "calibration #2" in text and "the predicted target moved at most" in text


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["registry", "get", "NO-SUCH", "-o", "x.yaml"], "no registry there yet (a campaign or scara-cpa registry add"),
        (["history", "NO-SUCH"], "no registry there yet"),
        (["registry", "add", "{cal}", "--robot", "{robot_without_serial}"], "has no serial: add the robot's serial"),
        (["registry", "add", "{bad}", "--robot", str(ROBOT)], "not a scara_cpa_ros calibration file"),
        (["registry", "add", "{cal}", "--robot", str(ROBOT), "--serial", "bad serial!"], "--serial 'bad serial!'"),
        (["registry", "list", "--registry", "mysql://x/y"], "give an SQLite file"),
        (["registry", "get", "SIM-PAPER-SCARA", "--at", "yesterday", "-o", "x.yaml"], "is not a date"),
    ],
)
def test_a_bad_request_is_one_line_and_writes_nothing(arguments, message, calibrations, scara_cpa, tmp_path,
                                                       own_registry):  # fmt: skip
    robot = tmp_path / "robot.yaml"
    robot.write_text(ROBOT.read_text().replace("serial: SIM-PAPER-SCARA\n", ""))
    bad = tmp_path / "bad.yaml"
    bad.write_text("format: something else\n")
    values = {"cal": str(calibrations[0]), "robot_without_serial": str(robot), "bad": str(bad)}
    run = scara_cpa(*[a.format(**values) for a in arguments])
    lines = run.err.strip().splitlines()
    assert run.code == 2 and message in lines[-1] and len([x for x in lines if "error" in x]) == 1, run.err
    assert not (tmp_path / "x.yaml").exists()
    if own_registry.exists():
        listing = json.loads(scara_cpa("registry", "list", "--json").out)
        assert listing == {"robots": []}


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["--poses", "0"], "--poses 0: give 1 to 200 poses"),
        (["--false-alarm", "0.7"], "--false-alarm 0.7: give a probability in (0, 0.5)"),
        (["--sim-drift", "a9=0.001"], "--sim-drift 'a9=0.001': give NAME=VALUE with NAME one of a1"),
        (["--sim-drift", "a2=long"], "VALUE is not a number"),
        (["--sim-drift", "a2=0.5"], "give a change of at most 0.01"),
        (["--time-scale", "nan"], "--time-scale nan"),
        (["--robot", "{robot_without_serial}"], "has no serial"),
        ([], "no registry there yet"),
        (["--seed", "3", "--registry", "{registry}"], "robot SIM-PAPER-SCARA-seed3: no calibration in the registry"),
    ],
)
def test_a_drift_check_that_cannot_run_is_one_line_and_starts_nothing(arguments, message, calibrations, scara_cpa,
                                                                       tmp_path):  # fmt: skip
    robot = tmp_path / "robot.yaml"
    robot.write_text(ROBOT.read_text().replace("serial: SIM-PAPER-SCARA\n", ""))
    registry = tmp_path / "other.sqlite"
    assert scara_cpa("registry", "add", calibrations[0], "--robot", ROBOT, "--registry", registry).code == 0
    values = {"robot_without_serial": str(robot), "registry": str(registry)}
    run = scara_cpa("check-drift", "--bag-directory", tmp_path, *[a.format(**values) for a in arguments])
    assert run.code == 2 and message in run.err.strip().splitlines()[-1], run.err
    assert not list(tmp_path.glob("drift_*"))


BAG = Path(__file__).resolve().parents[1] / "bags" / "paper_plan_campaign"


def test_a_campaign_whose_registry_is_unreachable_says_so_in_one_line_and_keeps_its_calibration(capsys, tmp_path):

    calibration = BAG.with_name("paper_plan_campaign.calibration.yaml")
    before = calibration.read_bytes()
    robot = (read_robot(ROBOT), ROBOT)
    unreachable = registry_url("postgresql://scara@127.0.0.1:1/fleet")
    assert not record_campaign(unreachable, "SIM-PAPER-SCARA-seed1", robot, calibration, BAG)
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("scara-cpa: registry: not recorded: registry postgresql://scara@127.0.0.1:1/fleet: cannot")
    assert f"record it later with scara-cpa registry add {calibration} --robot {ROBOT} --bag {BAG}" in line
    assert calibration.read_bytes() == before
    # The same campaign into a registry that takes it: its bag's facts and its pose test come along.
    registry = registry_url(str(tmp_path / "r.sqlite"))
    assert record_campaign(registry, "SIM-PAPER-SCARA-seed1", robot, calibration, BAG)
    with Registry.open(registry) as opened:
        (stored,) = opened.calibrations("SIM-PAPER-SCARA-seed1")
    assert stored.campaign_id and stored.bag_sha256 and stored.iso9283 and stored.tracker
    assert stored.document == calibration.read_text()


def test_a_calibration_identified_from_a_bag_names_its_campaign_and_is_recorded_with_that_bag_only(
    scara_cpa, tmp_path, own_registry
):
    own, other = BAG, BAG.with_name("paper_appendix_a")
    calibration = tmp_path / "of the bag.yaml"
    assert scara_cpa("identify", own, "--output", calibration).code == 0
    named = yaml.safe_load(calibration.read_text())["campaign_id"]
    assert named == read_campaign(own).campaign_id != read_campaign(other).campaign_id
    refused = scara_cpa("registry", "add", calibration, "--robot", ROBOT, "--bag", other)
    assert refused.code == 2 and f"a calibration of campaign {named}, and {other} is the bag of campaign" in refused.err
    assert not own_registry.exists()
    assert scara_cpa("registry", "add", calibration, "--robot", ROBOT, "--bag", own).code == 0


@pytest.mark.parametrize(
    "damage, problem",
    [("a bit flipped in a1", "its document does not match"), ("a document replaced by a: 1", "its document does not"),
     ("date_ns of 1e30", "its date_ns is 1e+30, not an instant"), ("date_ns as text", "its date_ns is 'soon'"),
     ("a control character in the document", "its document does not match")],
)  # fmt: skip
def test_a_stored_calibration_changed_outside_scara_cpa_is_refused_naming_the_record(
    damage, problem, calibrations, scara_cpa, tmp_path, own_registry
):
    import sqlite3

    first, _ = calibrations
    assert scara_cpa("registry", "add", first, "--robot", ROBOT).code == 0
    with sqlite3.connect(own_registry) as database:
        (document,) = database.execute("SELECT document FROM calibrations WHERE id = 1").fetchone()
        a1 = yaml.safe_load(document)["parameters"]["a1"]["value"]
        if damage.startswith("date_ns"):
            database.execute(
                "UPDATE calibrations SET date_ns = ? WHERE id = 1", (1e30 if "1e30" in damage else "soon",)
            )
        else:
            changed = {"a bit flipped in a1": document.replace(repr(a1), repr(a1 - 0.001), 1),
                       "a document replaced by a: 1": "a: 1\n",
                       "a control character in the document": document.replace("method: ", "method: \x01", 1),
                       }[damage]  # fmt: skip
            assert changed != document
            database.execute("UPDATE calibrations SET document = ? WHERE id = 1", (changed,))
    for command in (["registry", "get", "SIM-PAPER-SCARA", "-o", tmp_path / "got.yaml"],
                    ["history", "SIM-PAPER-SCARA"]):  # fmt: skip
        run = scara_cpa(*command)
        assert run.code == 2 and f"calibration #1 of robot SIM-PAPER-SCARA: {problem}" in run.err, run.err
        assert len(run.err.strip().splitlines()) <= 2 and "Traceback" not in run.err  # the registry: line, the error
    assert not (tmp_path / "got.yaml").exists()
    # A listing lists every record it can read and names the others: nothing is skipped silently.
    assert scara_cpa("registry", "add", first, "--robot", ROBOT, "--serial", "SN-2").code == 0
    listed = scara_cpa("registry", "list")
    assert listed.code == 2 and "SN-2 (paper_scara): 1 calibrations" in listed.out, listed.out + listed.err
    assert "SIM-PAPER-SCARA (paper_scara): 0 calibrations, 0 drift checks (1 records unreadable)" in listed.out
    unreadable = f"scara-cpa: unreadable: calibration #1 of robot SIM-PAPER-SCARA: {problem}"
    assert unreadable in listed.err and "1 records could not be read" in listed.err.splitlines()[-1], listed.err
    robots = json.loads(scara_cpa("registry", "list", "--json").out)["robots"]
    assert [(r["serial"], len(r["unreadable"])) for r in robots] == [("SIM-PAPER-SCARA", 1), ("SN-2", 0)]


@pytest.mark.parametrize(
    "damage, problem",
    [("0000", "its schema revision '0000' is none scara-cpa ever wrote"), ("abc", "its schema revision 'abc' is"),
     ("two rows", "its alembic_version table holds 2 schema revisions (0001, 0002), not one")],
)  # fmt: skip
def test_a_schema_revision_scara_cpa_never_wrote_is_refused_in_one_line(damage, problem, calibrations, scara_cpa,
                                                                         own_registry):  # fmt: skip
    import sqlite3

    assert scara_cpa("registry", "add", calibrations[0], "--robot", ROBOT).code == 0
    with sqlite3.connect(own_registry) as database:
        if damage == "two rows":
            database.execute("INSERT INTO alembic_version VALUES ('0001')")
        else:
            database.execute("UPDATE alembic_version SET version_num = ?", (damage,))
    for command in (["registry", "list"], ["registry", "upgrade"], ["history", "SIM-PAPER-SCARA"]):
        run = scara_cpa(*command)
        assert run.code == 2 and problem in run.err and "Traceback" not in run.err, run.err
        assert "restore the registry from a backup" in run.err.strip().splitlines()[-1]


@pytest.mark.parametrize("kind", ["another application's database", "an empty file"])
def test_a_file_that_is_not_a_registry_is_refused_and_left_as_it_was(kind, calibrations, scara_cpa, tmp_path):
    import sqlite3

    other = tmp_path / "other.db"
    if kind == "an empty file":
        other.touch()
    else:
        with sqlite3.connect(other) as database:  # DELETE journal mode, as most applications leave it
            database.execute("CREATE TABLE notes (text TEXT)")
            database.execute("INSERT INTO notes VALUES ('kept')")
    before = other.read_bytes()
    for command in (["registry", "list"], ["history", "SIM-PAPER-SCARA"], ["registry", "upgrade"],
                    ["registry", "get", "SIM-PAPER-SCARA", "-o", tmp_path / "got.yaml"],
                    ["registry", "add", calibrations[0], "--robot", ROBOT]):  # fmt: skip
        run = scara_cpa(*command, "--registry", other)
        assert (
            run.code == 2
            and f"registry {other}: " in run.err
            and "not a registry" in run.err.replace("its tables are not a registry's", "not a registry")
        ), run.err
    assert other.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["other.db"]

"""A campaign leaves its calibration in the registry; `check-drift` on the graph tells the unchanged robot from
one whose arm 2 grew 0.05 mm, on SQLite and on PostgreSQL, and `history` shows the checks."""

from __future__ import annotations

import json
import uuid

import pytest
from graph_helpers import run_campaign, run_scara_cpa

from scara_cpa_ros.config import config_file

SEED = 6
SERIAL = f"SIM-PAPER-SCARA-seed{SEED}"
ROBOT = config_file("paper_robot.yaml")


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    directory = tmp_path_factory.mktemp("drift")
    registry = directory / "registry.sqlite"
    run = run_campaign(directory, "calibrated", "--no-verify", "--seed", SEED, "--registry", registry)
    return {"run": run, "directory": directory, "registry": registry}


@pytest.mark.timeout(300)
def test_the_campaign_records_its_calibration_and_an_unchanged_robot_checks_unchanged(campaign, domain):
    assert f"calibration #1 of robot {SERIAL} recorded in the registry {campaign['registry']}" in campaign["run"].stdout
    run = run_scara_cpa("check-drift", "--seed", SEED, "--registry", campaign["registry"], "--bag-directory",
                        campaign["directory"], "--domain-id", domain, domain=domain, timeout=200)  # fmt: skip
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert "verdict: unchanged (drift check #1 recorded" in run.stdout
    assert "chi-square" in run.stdout and "on 24 degrees of freedom" in run.stdout
    history = run_scara_cpa("history", SERIAL, "--json", "--registry", campaign["registry"], domain=domain, timeout=60)
    (check,) = json.loads(history.stdout)["drift_checks"]
    assert check["calibration_id"] == 1 and not check["changed"] and check["poses"] == 8


@pytest.mark.timeout(300)
def test_on_postgresql_a_longer_arm_2_is_found_and_named(campaign, domain, postgres):
    registry = postgres.create_database(f"drift_{uuid.uuid4().hex[:12]}")
    directory = campaign["directory"]
    added = run_scara_cpa("registry", "add", directory / "calibrated.calibration.yaml", "--robot", ROBOT, "--bag",
                          directory / "calibrated", "--serial", SERIAL, "--registry", registry, domain=domain,
                          timeout=60)  # fmt: skip
    assert added.returncode == 0, added.stderr
    run = run_scara_cpa("check-drift", "--seed", SEED, "--sim-drift", "a2=0.00005", "--registry", registry,
                        "--bag-directory", directory, "--domain-id", domain, domain=domain, timeout=200)  # fmt: skip
    assert run.returncode == 1, run.stdout[-2000:] + run.stderr[-2000:]
    assert "verdict: CHANGED: recalibrate" in run.stdout
    suspects = next(line for line in run.stdout.splitlines() if line.startswith("most likely moved"))
    assert suspects.split(": ", 1)[1].startswith("a2 +0.0"), suspects
    listing = json.loads(run_scara_cpa("registry", "list", "--json", "--registry", registry, domain=domain,
                                       timeout=60).stdout)  # fmt: skip
    (robot,) = listing["robots"]
    assert robot["drift_checks"] == 1 and robot["calibrations"][0]["bag_sha256"]

"""The calibration registry on both of its backends: an SQLite file, and a real PostgreSQL server."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
import uuid
from pathlib import Path

import pytest
import yaml
from alembic import command
from sqlalchemy import inspect, text

from scara_cpa_ros.errors import RegistryError
from scara_cpa_ros.registry import CalibrationEntry, DriftCheckEntry, Registry, document_sha256, registry_url
from scara_cpa_ros.registry.store import _alembic

DOCUMENT = yaml.safe_dump({"format": "scara_cpa_ros/calibration", "source": "points.csv", "parameters": {}})


@pytest.fixture(params=["sqlite", "postgresql"])
def url(request, tmp_path):
    if request.param == "sqlite":
        return str(tmp_path / "fleet.sqlite")
    server = request.getfixturevalue("postgres")
    return server.create_database(f"registry_{uuid.uuid4().hex[:12]}")


def _entry(k: int = 0, campaign: str | None = "c0", serial: str = "SN-1", date_ns: int = 1_000) -> CalibrationEntry:
    document = DOCUMENT.replace("points.csv", f"points_{k}.csv")
    return CalibrationEntry(
        serial=serial, robot_name="paper_scara", robot_description="format: scara_cpa_ros/robot\n", document=document,
        method="vector", points=56, sigma_m=1e-5, campaign_id=campaign, date_ns=date_ns, plan="format: plan\n",
        tracker="simulated", bag_path=None, bag_sha256=None, iso9283=None,
    )  # fmt: skip


def test_a_calibration_is_recorded_once_and_read_back_whole(url):
    with Registry.open(registry_url(url)) as registry:
        first = registry.record_calibration(_entry(0, "c0"))
        assert first.new
        assert registry.record_calibration(_entry(0, "c0")) == first.__class__(first.id, new=False)
        # From a CSV (no campaign id): the same document is the same calibration.
        csv = registry.record_calibration(_entry(1, None))
        assert csv.new and not registry.record_calibration(_entry(1, None)).new
        with pytest.raises(RegistryError, match="campaign c0 of robot SN-1 is recorded already with another"):
            registry.record_calibration(_entry(2, "c0"))
        stored = registry.calibrations("SN-1")
        assert [c.id for c in stored] == [first.id, csv.id]
        assert stored[0].document == _entry(0).document and stored[0].robot_name == "paper_scara"
        assert stored[0].software == "0.1.0"
        summary = registry.robots()
        assert [(r.serial, r.calibrations, r.drift_checks) for r in summary] == [("SN-1", 2, 0)]
        check = DriftCheckEntry("SN-1", first.id, 2_000, False, 20.0, 43.0, 0.01, 8, 1e-5, "{}")
        registry.record_drift_check(check)
        assert [c.statistic for c in registry.drift_checks("SN-1")] == [20.0]


def test_an_unreachable_server_is_one_line():
    url = registry_url("postgresql://scara@127.0.0.1:1/none")
    with pytest.raises(RegistryError) as error:
        Registry.open(url)
    message = str(error.value)
    assert "\n" not in message and "cannot connect" in message and message.startswith("registry postgresql://")


@pytest.mark.parametrize(
    "given, problem",
    [
        ("mysql://host/db", "give an SQLite file"),
        ("sqlite://", "give an SQLite file"),
        ("/no/such/dir/r.sqlite", "no directory"),
    ],
)
def test_a_registry_url_of_another_kind_is_refused(given, problem):
    with pytest.raises(RegistryError, match=problem):
        registry_url(given)


_WRITER = textwrap.dedent("""
    import sys, time
    from scara_cpa_ros.registry import CalibrationEntry, Registry, registry_url
    url, writer = sys.argv[1], int(sys.argv[2])
    while time.time() < float(sys.argv[3]):
        time.sleep(0.01)  # both start at the same instant
    for k in range(50):
        with Registry.open(registry_url(url)) as registry:
            registry.record_calibration(CalibrationEntry(
                f"SN-{k % 3}", "paper_scara", "robot", f"source: writer {writer} calibration {k}\\n", "vector", 56,
                1e-5, f"w{writer}-{k}", k, None, None, None, None, None))
""")


@pytest.mark.timeout(300)
def test_two_writers_recording_50_calibrations_each_record_100(url):
    start = time.time() + 3.0
    writers = [
        subprocess.Popen([sys.executable, "-c", _WRITER, url, str(w), str(start)], stderr=subprocess.PIPE, text=True)
        for w in (1, 2)
    ]
    try:
        for writer in writers:
            _, err = writer.communicate(timeout=240)
            assert writer.returncode == 0, err
    finally:
        for writer in writers:
            if writer.poll() is None:
                os.kill(writer.pid, signal.SIGKILL)
                writer.wait()
    with Registry.open(registry_url(url)) as registry:
        recorded = [c.campaign_id for serial in ("SN-0", "SN-1", "SN-2") for c in registry.calibrations(serial)]
    assert sorted(recorded) == sorted(f"w{w}-{k}" for w in (1, 2) for k in range(50))


_KILLED_MID_WAY = textwrap.dedent("""
    import sys, time
    from scara_cpa_ros.registry import Registry, registry_url
    from scara_cpa_ros.registry.store import Registry as Store
    from test_registry import _entry
    def stalled(connection, entry):
        print("robot written", flush=True)
        time.sleep(600)
    Store._same = staticmethod(stalled)
    with Registry.open(registry_url(sys.argv[1])) as registry:
        registry.record_calibration(_entry())
""")


@pytest.mark.timeout(120)
def test_a_writer_killed_mid_way_leaves_no_partial_record(url):
    Registry.open(registry_url(url)).close()
    here = os.path.dirname(__file__)
    writer = subprocess.Popen([sys.executable, "-c", _KILLED_MID_WAY, url], stdout=subprocess.PIPE, text=True,
                              env={**os.environ, "PYTHONPATH": here})  # fmt: skip
    try:
        assert writer.stdout is not None and writer.stdout.readline().strip() == "robot written"
    finally:
        os.kill(writer.pid, signal.SIGKILL)
        writer.wait()
    with Registry.open(registry_url(url)) as registry:
        assert registry.robots() == []
        assert registry.record_calibration(_entry()).new  # the lock went with the writer
        assert len(registry.robots()) == 1


def test_an_older_schema_is_refused_until_upgraded_and_keeps_every_record(url, scara_cpa):
    registry = Registry(registry_url(url))
    with registry.engine.begin() as connection:
        command.upgrade(_alembic(connection), "0001")
        connection.execute(text("INSERT INTO robots VALUES ('SN-9', 'old robot', 5)"))
        connection.execute(text(
            "INSERT INTO calibrations (serial, campaign_id, date_ns, recorded_ns, robot_description, document, "
            "document_sha256, method, points) VALUES ('SN-9', 'old', 5, 6, 'robot', 'source: old', :sha, 'cpa', 56)"
        ), {"sha": document_sha256("source: old")})  # fmt: skip
    registry.close()
    with pytest.raises(RegistryError, match="schema 0001 is older than this version's 0002: run scara-cpa registry"):
        Registry.open(registry_url(url))
    run = scara_cpa("registry", "upgrade", "--registry", url)
    assert run.code == 0, run.err
    assert "schema 0001 -> 0002" in run.out
    with Registry.open(registry_url(url)) as upgraded:
        (old,) = upgraded.calibrations("SN-9")
    assert (old.campaign_id, old.document, old.method, old.software) == ("old", "source: old", "cpa", None)


def test_upgrade_refuses_a_registry_that_is_not_there_and_makes_none(url, scara_cpa):
    run = scara_cpa("registry", "upgrade", "--registry", url)
    assert run.code == 2 and run.err.splitlines()[-1].endswith(
        "no registry there yet (a campaign or scara-cpa registry add makes one)"
    )
    if "://" not in url:
        assert not Path(url).exists()
    else:
        with Registry(registry_url(url)).engine.connect() as connection:
            assert inspect(connection).get_table_names() == []  # the empty database left as it was


def test_an_empty_registry_option_is_refused_not_taken_for_the_default(scara_cpa):
    run = scara_cpa("registry", "list", "--registry", "")
    assert run.code == 2
    assert run.err.strip() == (
        "scara-cpa: error: registry '': give an SQLite file (PATH or sqlite:///PATH) or a PostgreSQL server "
        "(postgresql://USER@HOST:PORT/DATABASE)"
    )

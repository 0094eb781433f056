"""Shared fixtures: the paper's points, a ROS domain and a graph of the test's own, a runner of the scara-cpa
command in this process, a registry of the test's own and a PostgreSQL server of the session's."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from graph_helpers import allocate_domain, assert_no_traceback, end_node_processes, release_domain, remove_stale_shm
from postgres_server import PostgresServer, binaries

from scara_cpa_ros.cli.main import main
from scara_cpa_ros.data.points_csv import read_points_csv
from scara_cpa_ros.graph import Graph
from scara_cpa_ros.paper import appendix_a_points


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Tests that share a module fixture (a whole campaign, for some) run on one worker (--dist loadgroup,
    scripts/test.sh), so that it is made once, not once a worker."""
    for item in items:
        if not isinstance(item, pytest.Function):
            continue
        fixtures = item._fixtureinfo.name2fixturedefs
        shared = sorted(name for name, definitions in fixtures.items() if definitions[-1].scope == "module")
        if shared:
            item.add_marker(pytest.mark.xdist_group(f"{item.module.__name__}:{shared[0]}"))


@pytest.fixture(scope="session", autouse=True)
def session_registry(tmp_path_factory):
    """The registry of what runs outside a test's own (module fixtures' campaigns): never the user's."""
    before = os.environ.get("SCARA_CPA_REGISTRY")
    os.environ["SCARA_CPA_REGISTRY"] = str(tmp_path_factory.mktemp("registry") / "registry.sqlite")
    yield
    if before is None:
        del os.environ["SCARA_CPA_REGISTRY"]
    else:
        os.environ["SCARA_CPA_REGISTRY"] = before


@pytest.fixture(autouse=True)
def own_registry(tmp_path, monkeypatch):
    """Every test's commands (and the processes it starts) record into a registry of its own, never the user's."""
    path = tmp_path / "registry.sqlite"
    monkeypatch.setenv("SCARA_CPA_REGISTRY", str(path))
    return path


@pytest.fixture(scope="session")
def postgres():
    """A PostgreSQL server of this session's (each pytest-xdist worker its own), stopped at the end."""
    if binaries() is None:
        pytest.skip("no PostgreSQL here: .ci/run installs Debian's postgresql")
    server = PostgresServer()
    yield server
    server.stop()


@pytest.fixture(scope="session", autouse=True)
def no_stale_shared_memory():
    """After the session, the Fast DDS segments that SIGKILLed nodes of this session left."""
    started = time.time()
    yield
    remove_stale_shm(started)


@pytest.fixture
def domain():
    """A ROS domain held by this test alone (graph tests use localhost-only discovery on it)."""
    held = allocate_domain()
    yield held
    end_node_processes(held)
    release_domain(held)


@pytest.fixture
def graph(domain, tmp_path):
    """Node processes on the test's domain, logging to tmp_path/logs; every one ended after the test."""
    started = Graph(domain, tmp_path / "logs")
    yield started
    started.stop()
    assert_no_traceback(tmp_path / "logs")


@pytest.fixture(scope="session")
def paper_points():
    return read_points_csv(appendix_a_points())


@dataclass
class Run:
    code: int
    out: str
    err: str


@pytest.fixture
def scara_cpa(capsys):
    def run(*args: str | Path) -> Run:
        capsys.readouterr()
        code = main([str(a) for a in args])
        captured = capsys.readouterr()
        return Run(code, captured.out, captured.err)

    return run


@pytest.fixture
def write_csv(tmp_path):
    def write(text: str, name: str = "points.csv") -> Path:
        path = tmp_path / name
        path.write_text(text)
        return path

    return write

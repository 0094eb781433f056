"""Shared fixtures: the paper's points, a ROS domain and a graph of the test's own, a runner of the scara-cpa
command in this process."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import pytest
from graph_helpers import allocate_domain, end_node_processes, release_domain, remove_stale_shm

from scara_cpa_ros.cli.main import main
from scara_cpa_ros.data.points_csv import read_points_csv
from scara_cpa_ros.graph import Graph
from scara_cpa_ros.paper import appendix_a_points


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

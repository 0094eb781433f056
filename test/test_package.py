"""The package builds the way a ROS user builds it: colcon, ament_python, executables where ros2 run looks."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from catkin_pkg.package import parse_package

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = Path(sys.executable).parent


def _copy_sources(destination: Path) -> None:
    tracked = subprocess.run(
        ["git", "ls-files", "--cached", "--others", "--exclude-standard"],
        cwd=ROOT, capture_output=True, text=True, check=True, timeout=60,
    ).stdout.split()  # fmt: skip
    for name in tracked:
        source = ROOT / name
        if source.is_file():
            (destination / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, destination / name)


def test_package_xml_is_format_3_with_its_dependencies():
    package = parse_package(ROOT / "package.xml")
    assert package.package_format == 3
    assert package.name == "scara_cpa_ros"
    assert package.get_build_type() == "ament_python"
    exec_depends = {d.name for d in package.exec_depends}
    assert {"python3-numpy", "python3-scipy", "python3-yaml"} <= exec_depends
    assert (ROOT / "resource" / "scara_cpa_ros").exists()


def test_colcon_build_installs_every_executable_where_ros2_run_looks(tmp_path):
    workspace = tmp_path / "ws"
    _copy_sources(workspace / "src" / "scara_cpa_ros")
    env = {**os.environ, "PATH": f"{VENV_BIN}{os.pathsep}{os.environ['PATH']}"}
    build = subprocess.run(
        [str(VENV_BIN / "colcon"), "build", "--base-paths", "src", "--event-handlers", "console_cohesion+"],
        cwd=workspace, env=env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert build.returncode == 0, build.stdout + build.stderr
    install = workspace / "install" / "scara_cpa_ros"
    entry_points = next(install.glob("lib/python*/site-packages/scara_cpa_ros*.egg-info/entry_points.txt"))
    scripts = [
        line.split("=")[0].strip()
        for line in entry_points.read_text().split("[console_scripts]")[1].split("[")[0].splitlines()
        if "=" in line
    ]
    assert "scara-cpa" in scripts
    for script in scripts:
        executable = install / "lib" / "scara_cpa_ros" / script
        assert executable.is_file() and os.access(executable, os.X_OK), script
    assert (install / "share" / "ament_index" / "resource_index" / "packages" / "scara_cpa_ros").exists()
    assert (install / "share" / "scara_cpa_ros" / "package.xml").exists()
    # What `ros2 run scara_cpa_ros scara-cpa` does: the overlay's environment, then the executable.
    check = subprocess.run(
        ["bash", "-c", "source install/setup.bash && python -c 'import scara_cpa_ros; print(scara_cpa_ros.__file__)'"
         " && install/scara_cpa_ros/lib/scara_cpa_ros/scara-cpa identify --method cpa --json "
         "src/scara_cpa_ros/scara_cpa_ros/paper/appendix_a_identification_points.csv"],
        cwd=workspace, env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert check.returncode == 0, check.stderr
    module_path, document = check.stdout.split("\n", 1)
    assert module_path.startswith(str(install))
    assert '"method": "cpa"' in document


FRAMELESS_NODES = ("sequencer", "recorder", "player", "tracker_sim", "leica_tracker", "emscon_sim")
"""The nodes that never turn a frame: scipy is not theirs to import (0.3 s of every start on this machine)."""


def _imported(nodes: tuple[str, ...]) -> set[str]:
    """The top-level packages (scipy's subpackages apart) that importing these node modules in a fresh Python
    imports."""
    probe = (
        "import importlib, json, sys\n"
        "for node in sys.argv[1:]: importlib.import_module(f'scara_cpa_ros.nodes.{node}')\n"
        "print(json.dumps(sorted({m.split('.')[0] if m.split('.')[0] != 'scipy' else m for m in sys.modules})))\n"
    )
    run = subprocess.run([sys.executable, "-c", probe, *nodes], capture_output=True, text=True, check=True, timeout=120)
    return set(json.loads(run.stdout))


def test_a_node_imports_what_it_uses_and_nothing_that_slows_its_start():
    """A campaign starts its nodes as ros2 run does, each a fresh Python: scipy.stats (0.95 s), the registry's
    SQLAlchemy and Alembic (0.6 s) and matplotlib are no node's; scipy is not imported by the nodes that never
    turn a frame (the model imports scipy.spatial where it uses it). Each set imported together: what none of
    them imports together, none imports alone."""
    from scara_cpa_ros.graph import NODES

    assert not _imported(NODES) & {"scipy.stats", "sqlalchemy", "alembic", "matplotlib"}
    assert "scipy.optimize" not in _imported(("compensator", "verifier"))  # they read a calibration, fit nothing
    assert not [m for m in _imported(FRAMELESS_NODES) if m.startswith("scipy")]


def test_a_graph_gives_each_node_one_blas_thread_unless_the_environment_says_otherwise(monkeypatch):
    from scara_cpa_ros.graph import graph_environment

    monkeypatch.delenv("OPENBLAS_NUM_THREADS", raising=False)
    environment = graph_environment(7)
    assert environment["OPENBLAS_NUM_THREADS"] == "1" and environment["ROS_DOMAIN_ID"] == "7"
    assert environment["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    assert graph_environment(7)["OPENBLAS_NUM_THREADS"] == "4"

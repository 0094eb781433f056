"""Helpers of the tests: a ROS domain of their own, processes ended by PID, a test node, truth checks."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from scara_cpa_ros.graph import end_process
from scara_cpa_ros.identification.adjustment import express_in_gauge_of
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.model.vector_model import VectorModel
from scara_cpa_ros.nodes.service_call import call_asking_again
from scara_cpa_ros.sequencing.plan import Plan
from scara_cpa_ros.sim.campaign import validation_plan

LOCKS = Path("/tmp/scara_cpa_ros_test_domains")
SCARA_CPA = [sys.executable, "-m", "scara_cpa_ros.cli.main"]

ONCE_PLAN = Path(__file__).resolve().parent / "data" / "once_continuous_plan.yaml"
"""The paper's ranges swept continuously once each: where sweeping each range six times does not matter."""
TIME_SCALE = 3.0
"""Simulated seconds per wall second in graph tests: shorter moves, the same logic."""


def plan_text(*sweeps: str) -> str:
    """A plan file of the paper's two joints with these sweeps (YAML flow mappings, degrees)."""
    header = ("format: scara_cpa_ros/plan\nformat_version: 1\nunits: {angle: deg, length: mm}\n"
              "joints: [{name: joint1, type: revolute}, {name: joint2, type: revolute}]\nsweeps:\n")  # fmt: skip
    return header + "".join(f"  - {sweep}\n" for sweep in sweeps)


SHORT_PLAN = plan_text("{joint: 1, home: [0, -30], from: 0, to: 40, step: 10}")
"""Five stops of joint 1: a campaign of a few seconds (not identifiable: no joint-2 sweep)."""
SPARSE_PLAN = plan_text("{joint: 1, home: [0, -30], from: -15, to: 90, step: 15}",
                        "{joint: 2, home: [50, 0], from: -100, to: 20, step: 15}")  # fmt: skip
"""The paper's ranges 15 deg apart: 17 stops, identifiable, a third of the paper's campaign, for the tests of
the graph's behaviour rather than of the calibration's accuracy."""
SPARSE_STOPS = 17


JOINT_ERRORS_OFF = ("--no-sim-joint-errors", "--joint-errors", "none")
"""A campaign's arm purely geometric, and fitted so: for the tests that assert geometric figures (the simulated
arm has joint errors beyond geometry by default, and the identification fits what the data support)."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def allocate_domain() -> int:
    """A ROS domain no other test process on this machine holds (a lock file per domain)."""
    LOCKS.mkdir(exist_ok=True)
    for domain in range(1 + os.getpid() % 100, 233):
        lock = LOCKS / str(domain)
        try:
            fd = os.open(lock, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            try:
                holder = int(lock.read_text() or 0)
            except (OSError, ValueError):
                continue
            if holder and not _alive(holder):
                lock.unlink(missing_ok=True)
            continue
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        return domain
    raise RuntimeError("no free ROS domain for the test")


def release_domain(domain: int) -> None:
    (LOCKS / str(domain)).unlink(missing_ok=True)


def ros_environment(domain: int) -> dict[str, str]:
    return {**os.environ, "ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def run_scara_cpa(*args: object, domain: int, timeout: float) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [*SCARA_CPA, *(str(a) for a in args)],
        env=ros_environment(domain), capture_output=True, text=True, timeout=timeout, stdin=subprocess.DEVNULL,
    )  # fmt: skip


def wait_for(condition: Callable[[], bool], timeout: float, period: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period)
    return False


def log_text(path: Path) -> str:
    return path.read_text() if path.exists() else ""


def wait_for_log(path: Path, text: str, timeout: float, count: int = 1) -> bool:
    """Whether `text` appears `count` times in the log file within `timeout` s."""
    return wait_for(lambda: log_text(path).count(text) >= count, timeout)


def wait_for_recorder(logs: Path, topics: list[str], timeout: float = 60.0) -> None:
    """Until the recorder of the graph logging to `logs` has subscribed to every one of these topics."""
    for topic in topics:
        assert wait_for_log(logs / "recorder.log", f"recording {topic} (", timeout), log_text(logs / "recorder.log")


def assert_within_std(parameters: Mapping[str, float], std: Mapping[str, float | None], truth: VectorModel,
                      k: float) -> None:  # fmt: skip
    """Every parameter that has a std lies within k std of the true robot's (expressed in the same gauge)."""
    z = {name: (value - truth.parameters[name]) / std[name] for name, value in parameters.items() if std.get(name)}
    assert z, "no parameter has a standard deviation"
    beyond = {name: round(score, 2) for name, score in z.items() if abs(score) >= k}
    assert not beyond, f"beyond {k} std of the truth: {beyond}"


def assert_calibration_near_truth(document: Mapping[str, Any], truth: VectorModel, plan: Plan, k: float = 4.0,
                                  mean_m: float | None = None, max_m: float | None = None) -> None:  # fmt: skip
    """A calibration document against the simulator's truth: parameters within k std, and the
    prediction error at random poses of the plan's ranges below mean_m / max_m (when given)."""
    model = decode_calibration(dict(document), "calibration").model
    check = validation_plan(plan, 300, np.random.default_rng(0))
    truth_here = express_in_gauge_of(truth, model, check.q)
    values = {name: entry["value"] for name, entry in document["parameters"].items()}
    assert_within_std(values, {name: entry["std"] for name, entry in document["parameters"].items()}, truth_here, k)
    errors = np.linalg.norm(model.target_in_tracker(check.q) - truth.target_in_tracker(check.q), axis=1)
    assert mean_m is None or errors.mean() < mean_m, errors.mean()
    assert max_m is None or errors.max() < max_m, errors.max()


@dataclass
class ProbeNode:
    """An rclpy node of the test's own, in a context of its own, on the test's domain."""

    node: Any
    executor: Any

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def spin_until(self, condition: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if condition():
                return True
            self.executor.spin_once(timeout_sec=0.02)
        return condition()

    def call(self, client: Any, request: Any, timeout: float = 30.0) -> Any:
        """The service's response to `request` (None after `timeout`), asked again where it was lost
        (nodes.service_call)."""
        return call_asking_again(client, request, self.spin, timeout)


@contextmanager
def probe_node(domain: int, name: str = "test_node") -> Iterator[ProbeNode]:
    """A node for publishing to, and subscribing from, the graph under test (localhost discovery)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node(name, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    try:
        yield ProbeNode(node, executor)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)


def wait_for_target_in_view(domain: int, timeout: float = 30.0) -> None:
    """Until scara_sim's true target flows and tracker_sim is matched to it: a tracker asked before then
    answers 'no target in view' (a check run at once on a loaded machine would fail every request)."""
    from sensor_msgs.msg import PointCloud2

    from scara_cpa_ros.topics import SIM_TRUE_TARGET

    batches: list[PointCloud2] = []
    with probe_node(domain, "target_probe") as probe:
        probe.node.create_subscription(PointCloud2, SIM_TRUE_TARGET, batches.append, 10)
        assert probe.spin_until(lambda: bool(batches) and probe.node.count_subscribers(SIM_TRUE_TARGET) >= 2, timeout)
        probe.spin(0.5)  # the tracker's own match follows its discovery


@contextmanager
def scara_cpa_process(*args: object, domain: int, sigint_ignored: bool = False) -> Iterator[subprocess.Popen[str]]:
    """scara-cpa running in the background on the test's domain; killed by its PID if still running. With
    `sigint_ignored`, it starts as from a non-interactive script's `&`: SIGINT inherited as ignored."""
    process = subprocess.Popen(
        [*SCARA_CPA, *(str(a) for a in args)],
        env=ros_environment(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        stdin=subprocess.DEVNULL,
        preexec_fn=(lambda: signal.signal(signal.SIGINT, signal.SIG_IGN)) if sigint_ignored else None,
    )  # fmt: skip
    try:
        yield process
    finally:
        # Ctrl-C first, so that it ends its nodes; only then, by force.
        end_process(process, 30.0)


def node_processes(domain: int) -> list[int]:
    """PIDs of node processes on this domain: those the test holding it started."""
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            command = (proc / "cmdline").read_bytes()
            environment = (proc / "environ").read_bytes().split(b"\0")
        except OSError:
            continue
        if b"scara_cpa_ros.nodes." in command and f"ROS_DOMAIN_ID={domain}".encode() in environment:
            pids.append(int(proc.name))
    return pids


def node_pid(domain: int, node: str) -> int:
    """The node's PID, as the graph starts it (`python -m scara_cpa_ros.nodes.start <node> --ros-args ...`)."""
    for pid in node_processes(domain):
        if f"scara_cpa_ros.nodes.start\0{node}\0".encode() in Path(f"/proc/{pid}/cmdline").read_bytes():
            return pid
    raise AssertionError(f"no {node} process on domain {domain}")


def end_node_processes(domain: int) -> list[int]:
    """Ends, by PID, any node still running on the domain (a test that failed halfway)."""
    left = node_processes(domain)
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            continue
    return left


def run_campaign(directory: Path, name: str, *args: object, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    """`scara-cpa campaign` writing `directory/name`, on a ROS domain of its own (every node it left running
    ended after it); asserted to succeed."""
    held = allocate_domain()
    try:
        run = run_scara_cpa("campaign", "--bag-directory", directory, "--name", name, "--domain-id", held, *args,
                            domain=held, timeout=timeout)  # fmt: skip
    finally:
        end_node_processes(held)
        release_domain(held)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    assert_no_traceback(directory / f"{name}.logs")
    return run


_FUTURE_DEL_REPORT = r"Exception ignored in: <function Future\.__del__[^\n]*\nTraceback[^\n]*\n(?:  [^\n]*\n)*[^\n]*"


def assert_no_traceback(logs: Path) -> None:
    """No node's log in `logs` holds a traceback: a bug, even one at the node's end. Python's report of an
    exception ignored in a finalizer is left aside: rclpy's own Future.__del__ raises one at exit now and
    then ('Task' object has no attribute '_exception'), after the node has ended."""
    for log in sorted(logs.glob("*.log")):
        text = re.sub(_FUTURE_DEL_REPORT, "", log.read_text())
        assert "Traceback" not in text, f"{log}:\n{log.read_text()[-3000:]}"


def read_until(process: subprocess.Popen[str], prefix: str) -> list[str]:
    """The lines the process prints, up to the first that starts with `prefix`."""
    lines = []
    for line in process.stdout:
        lines.append(line)
        if line.startswith(prefix):
            break
    return lines


def read_until_measured(process: subprocess.Popen[str], stops: int) -> list[str]:
    """The lines the campaign prints, up to its progress line of `stops` stops measured or more (the line
    shows the count when it looks, and stops come faster than it looks)."""
    lines = []
    for line in process.stdout:
        lines.append(line)
        if line.startswith("measured ") and int(line.split()[1]) >= stops:
            break
    return lines


def _mapped_shm() -> set[str]:
    mapped = set()
    for maps in Path("/proc").glob("[0-9]*/maps"):
        try:
            mapped |= {line.split()[-1] for line in maps.read_text().splitlines() if "/dev/shm/" in line}
        except OSError:
            continue
    return mapped


def remove_stale_shm(since: float) -> int:
    """Fast DDS segments (and their lock files) created since `since` that no live process maps:
    what the nodes a test SIGKILLed left behind. Returns how many were removed."""
    mapped = {Path(m).name for m in _mapped_shm()}
    removed = 0
    for segment in Path("/dev/shm").glob("fastrtps_*"):
        base = segment.name.removesuffix("_el").removesuffix("_sl")
        try:
            if segment.stat().st_mtime < since or base in mapped or segment.name in mapped:
                continue
            segment.unlink()
            removed += 1
        except OSError:
            continue
    for lock in Path("/dev/shm").glob("sem.fastrtps_*"):
        try:
            if lock.stat().st_mtime >= since and lock.name.removeprefix("sem.") not in mapped:
                lock.unlink()
                removed += 1
        except OSError:
            continue
    return removed

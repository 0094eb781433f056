"""Helpers of the tests that start ROS graphs: a domain of their own, processes ended by PID."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from scara_cpa_ros.graph import end_process

LOCKS = Path("/tmp/scara_cpa_ros_test_domains")
SCARA_CPA = [sys.executable, "-m", "scara_cpa_ros.cli.main"]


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


def wait_for(condition, timeout: float, period: float = 0.05) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(period)
    return False


@contextmanager
def scara_cpa_process(*args: object, domain: int) -> Iterator[subprocess.Popen[str]]:
    """scara-cpa running in the background on the test's domain; killed by its PID if still running."""
    process = subprocess.Popen(
        [*SCARA_CPA, *(str(a) for a in args)],
        env=ros_environment(domain), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        stdin=subprocess.DEVNULL,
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


def end_node_processes(domain: int) -> list[int]:
    """Ends, by PID, any node still running on the domain (a test that failed halfway)."""
    left = node_processes(domain)
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            continue
    return left


def read_until(process: subprocess.Popen[str], prefix: str) -> list[str]:
    """The lines the process prints, up to the first that starts with `prefix`."""
    lines = []
    for line in process.stdout:
        lines.append(line)
        if line.startswith(prefix):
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

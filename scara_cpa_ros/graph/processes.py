"""The nodes as processes of one isolated graph: started with their parameters, ended by PID (no rclpy)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import IO, Any

import yaml

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.graph.parameters import NODE_PARAMETERS, given_items

NODES = tuple(NODE_PARAMETERS)


MAX_DOMAIN_ID = 232
"""The highest ROS domain of one machine (DDS's port arithmetic)."""


def check_domain_id(domain_id: int) -> int:
    """The domain id, or a ScaraCpaError when it is not one of the ROS domains of one machine."""
    if not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise ScaraCpaError(f"--domain-id {domain_id} is outside 0-{MAX_DOMAIN_ID}, the ROS domains of one machine")
    return domain_id


def check_environment_domain() -> int | None:
    """The ROS_DOMAIN_ID of the environment (None: unset or blank); a ScaraCpaError for one that DDS cannot use
    (it would print its own errors, then fail or join no graph)."""
    given = os.environ.get("ROS_DOMAIN_ID", "")
    if not given.strip():
        return None
    if not (given.strip().isdigit() and int(given) <= MAX_DOMAIN_ID):
        raise ScaraCpaError(
            f"ROS_DOMAIN_ID={given!r} in the environment is not one of 0-{MAX_DOMAIN_ID}, the ROS domains of one "
            "machine: set it to one of them, or unset it"
        )
    return int(given)


BLAS_THREADS = {"OPENBLAS_NUM_THREADS": "1"}
"""A node's BLAS on one thread unless the environment says otherwise: a graph's nodes run beside each other, and
OpenBLAS's threads spin while they wait for a core another process holds. A continuous campaign's identification
beside one busy process took 58 s of CPU and of wall time with two threads, 15 s with one (13.6 s alone with two,
19 s of CPU): the live identification then missed the campaign's deadline."""


def graph_environment(domain_id: int) -> dict[str, str]:
    """The environment of an isolated graph: its own domain, discovery on this machine only, one BLAS thread a
    node (BLAS_THREADS)."""
    check_domain_id(domain_id)
    return {**BLAS_THREADS, **os.environ, "ROS_DOMAIN_ID": str(domain_id), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"}


def default_domain_id() -> int:
    """The environment's ROS_DOMAIN_ID (checked), else a domain of its own for each campaign started on this
    machine (from the process id)."""
    environment = check_environment_domain()
    return environment if environment is not None else 100 + os.getpid() % 100


Parameters = Any | Mapping[str, object]
"""A node's typed parameter set (graph.parameters), or its parameters by name as a launch file gives them."""


@dataclass
class NodeProcess:
    name: str
    process: subprocess.Popen[bytes]
    log: IO[bytes] | None
    node: str = ""
    parameters: Parameters = field(default_factory=dict)

    @property
    def pid(self) -> int:
        return self.process.pid


@dataclass
class Graph:
    """Node processes started with `start`, all ended by `stop` (SIGINT, then SIGTERM, then SIGKILL)."""

    domain_id: int
    log_directory: Path | None = None
    nodes: list[NodeProcess] = field(default_factory=list)

    def start(self, node: str, parameters: Parameters | None = None, name: str | None = None) -> NodeProcess:
        if node not in NODES:
            raise ValueError(f"unknown node {node}")
        typed = parameters is not None and not isinstance(parameters, Mapping)
        if typed and not isinstance(parameters, NODE_PARAMETERS[node]):
            raise ValueError(f"{type(parameters).__name__} are not the parameters of {node}")
        command = [sys.executable, "-m", "scara_cpa_ros.nodes.start", node, "--ros-args"]
        for key, value in given_items(parameters) if typed else dict(parameters or {}).items():
            command += ["-p", f"{key}:={_parameter_text(value)}"]
        log = None
        if self.log_directory is not None:
            self.log_directory.mkdir(parents=True, exist_ok=True)
            log = (self.log_directory / f"{name or node}.log").open("ab")
        # SIGINT and SIGTERM blocked from the fork until nodes.start has its handler: one that comes while Python
        # is still starting is held for it, not a 'Fatal Python error' and a traceback in the node's log.
        # Held here too until the node is listed: a Ctrl-C or SIGTERM of the command between the two (each its
        # KeyboardInterrupt) would leave the node running, unknown to stop.
        mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            process = subprocess.Popen(
                command,
                env=graph_environment(self.domain_id),
                stdout=log if log else subprocess.DEVNULL,
                stderr=subprocess.STDOUT if log else subprocess.DEVNULL,
                stdin=subprocess.DEVNULL,
            )
            started = NodeProcess(name or node, process, log, node, parameters if typed else dict(parameters or {}))
            self.nodes.append(started)
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        return started

    def restart(self, dead: NodeProcess, changes: Mapping[str, object] | None = None) -> NodeProcess:
        """Starts a node that stopped again, as it was started, with some parameters changed."""
        if dead.log:
            dead.log.close()
        self.nodes.remove(dead)
        changes = dict(changes or {})
        if isinstance(dead.parameters, Mapping):
            parameters: Parameters = {**dead.parameters, **changes}
        else:
            parameters = replace(dead.parameters, **changes)
        return self.start(dead.node, parameters, dead.name)

    def stop_node(self, node: NodeProcess, timeout_s: float = 10.0) -> int | None:
        """Ends one node by its PID (see end_processes)."""
        return self._end([node], timeout_s)[0]

    def _end(self, nodes: list[NodeProcess], timeout_s: float) -> list[int | None]:
        codes = end_processes([n.process for n in nodes], timeout_s)
        for node in nodes:
            if node.log:
                node.log.close()
        return codes

    def stop(self) -> list[str]:
        """Ends every node started, all at once, the recorder last so that it records the others' last words;
        says how each node that did not end cleanly ended (killed by a signal, or left running), one line each."""
        others = [n for n in self.nodes if n.name != "recorder"]
        recorder = [n for n in self.nodes if n.name == "recorder"]
        # The recorder's clean stop is what completes the bag: it gets more time on a busy machine.
        codes = self._end(others, 10.0) + self._end(recorder, 30.0)
        self.nodes.clear()
        ended = zip(others + recorder, codes, strict=True)
        return [unclean_end(node, code) for node, code in ended if code is None or code < 0]

    def dead(self) -> list[NodeProcess]:
        return [n for n in self.nodes if n.process.poll() is not None]


def unclean_end(node: NodeProcess, code: int | None) -> str:
    """How a node that did not end cleanly ended (a negative exit code: the signal that killed it), what it may
    leave behind (Fast DDS's shared-memory files in /dev/shm go with a clean exit only) and where its log is."""
    names = {int(s): s.name for s in signal.Signals}
    how = "is still running after SIGKILL" if code is None else f"was killed by {names.get(-code, f'signal {-code}')}"
    log = f" (its log: {node.log.name})" if node.log is not None else ""
    return (f"node {node.name} (PID {node.pid}) {how}, not ended cleanly: it may have left its shared-memory files "
            f"in /dev/shm{log}")  # fmt: skip


def end_process(process: subprocess.Popen[Any], timeout_s: float = 10.0) -> int | None:
    """Ends a process by its PID: SIGINT (a clean shutdown), then SIGTERM, then SIGKILL."""
    return end_processes([process], timeout_s)[0]


def end_processes(processes: list[subprocess.Popen[Any]], timeout_s: float = 10.0) -> list[int | None]:
    """Ends processes by their PIDs, together: SIGINT (a clean shutdown) to all, then, to those still
    running after timeout_s, SIGTERM, then SIGKILL; their exit codes."""
    for sig, wait in ((signal.SIGINT, timeout_s), (signal.SIGTERM, 3.0), (signal.SIGKILL, 3.0)):
        running = [p for p in processes if p.poll() is None]
        for process in running:
            process.send_signal(sig)
        deadline = time.monotonic() + wait
        for process in running:
            try:
                process.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                continue
    return [p.poll() for p in processes]


def _parameter_text(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(_parameter_text(v) for v in value) + "]"
    if isinstance(value, str):
        # rcl reads a value as YAML: a string that reads as another type (3, true), or as none, goes quoted.
        try:
            plain = bool(value) and isinstance(yaml.safe_load(value), str)
        except yaml.YAMLError:
            plain = False
        return value if plain else "'" + value.replace("'", "''") + "'"
    return repr(value)

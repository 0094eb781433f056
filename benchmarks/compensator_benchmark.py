"""Latency of the compensator node for a 100-point trajectory, beside a plain relay in the same run.

Prints the time of the correction itself (in this process), then the time from a planner's publish
on /compensator/joint_trajectory to the corrected trajectory's arrival on the controller's topic,
and the same through a relay node that republishes unchanged (the DDS and rclpy cost alone).

Run: .venv/bin/python benchmarks/compensator_benchmark.py [--trajectories 50] [--domain-id D]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from identify_benchmark import machine

from scara_cpa_ros.cli.main import main as scara_cpa
from scara_cpa_ros.config import config_file
from scara_cpa_ros.graph import Graph, end_process, graph_environment
from scara_cpa_ros.identification.calibration_file import read_calibration
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.robot import read_robot
from scara_cpa_ros.robot.trajectory import correct_trajectory
from scara_cpa_ros.topics import COMPENSATOR_TRAJECTORY, joint_trajectory_topic

POINTS = 100
RELAY = """
import rclpy, sys
from trajectory_msgs.msg import JointTrajectory
from scara_cpa_ros.nodes.qos import RELIABLE
rclpy.init()
node = rclpy.create_node("relay")
out = node.create_publisher(JointTrajectory, sys.argv[2], RELIABLE)
node.create_subscription(JointTrajectory, sys.argv[1], out.publish, RELIABLE)
try:
    rclpy.spin(node)
except BaseException:
    pass
"""


def _q() -> np.ndarray:
    """A 100-point move of both joints, elbow bent, within the paper robot's limits."""
    s = np.linspace(0.0, 1.0, POINTS)
    return np.column_stack([np.deg2rad(-10 + 80 * s), np.deg2rad(-100 + 60 * s)])


def _round_trips(domain: int, into: str, out: str, count: int) -> np.ndarray:
    """Seconds from publish on `into` to arrival on `out`, for `count` trajectories one after another."""
    import rclpy
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

    from scara_cpa_ros.nodes.qos import RELIABLE

    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node("planner", context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    arrived: list[float] = []
    node.create_subscription(JointTrajectory, out, lambda _: arrived.append(time.perf_counter()), RELIABLE)
    publisher = node.create_publisher(JointTrajectory, into, RELIABLE)
    trajectory = JointTrajectory(joint_names=["joint1", "joint2"])
    for k, q in enumerate(_q()):
        point = JointTrajectoryPoint(positions=q.tolist(), velocities=[0.1, -0.1])
        point.time_from_start = Duration(sec=k // 10, nanosec=(k % 10) * 100_000_000)
        trajectory.points.append(point)
    deadline = time.monotonic() + 30
    while (publisher.get_subscription_count() == 0 or node.count_publishers(out) == 0) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.05)
    times = []
    try:
        for _ in range(count + 1):  # the first one warms up discovery and caches
            sent, before = time.perf_counter(), len(arrived)
            publisher.publish(trajectory)
            while len(arrived) == before and time.perf_counter() - sent < 10:
                executor.spin_once(timeout_sec=0.001)
            if len(arrived) == before:
                raise SystemExit(f"no trajectory arrived on {out} within 10 s")
            times.append(arrived[-1] - sent)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=context)
    return np.array(times[1:])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trajectories", type=int, default=50)
    parser.add_argument("--domain-id", type=int, default=150 + os.getpid() % 50)
    args = parser.parse_args()
    print(f"machine: {machine()}; ROS domain {args.domain_id}, localhost only")
    os.environ.update(graph_environment(args.domain_id))
    with tempfile.TemporaryDirectory() as scratch:
        calibration = Path(scratch) / "cal.yaml"
        with contextlib.redirect_stdout(io.StringIO()):
            scara_cpa(["identify", str(appendix_a_points()), "--output", str(calibration)])
        model, robot = read_calibration(calibration), read_robot(config_file("paper_robot.yaml"))
        points = [(0.1 * k, q, np.array([0.1, -0.1]), None) for k, q in enumerate(_q())]
        runs = []
        for _ in range(20):
            start = time.perf_counter()
            correct_trajectory(points, model, robot)
            runs.append(time.perf_counter() - start)
        print(f"correction of a {POINTS}-point trajectory (positions and velocities), in process: "
              f"best {min(runs) * 1e3:.2f} ms, median {np.median(runs) * 1e3:.2f} ms")  # fmt: skip
        graph = Graph(args.domain_id, Path(scratch) / "logs")
        relay = subprocess.Popen([sys.executable, "-c", RELAY, "/relay/in", "/relay/out"],
                                 env=graph_environment(args.domain_id), stdin=subprocess.DEVNULL)  # fmt: skip
        try:
            graph.start("compensator", {"calibration": str(calibration)})
            ours = _round_trips(args.domain_id, COMPENSATOR_TRAJECTORY, joint_trajectory_topic("scara_controller"),
                                args.trajectories)  # fmt: skip
            peer = _round_trips(args.domain_id, "/relay/in", "/relay/out", args.trajectories)
        finally:
            graph.stop()
            end_process(relay)
    for name, times in (("compensator", ours), ("plain relay", peer)):
        print(f"{name:>12}: publish to arrival of a {POINTS}-point trajectory over {len(times)} runs: "
              f"median {np.median(times) * 1e3:.2f} ms, max {times.max() * 1e3:.2f} ms")  # fmt: skip
    print(f"ratio compensator / relay (median): {np.median(ours) / np.median(peer):.1f}")


if __name__ == "__main__":
    main()

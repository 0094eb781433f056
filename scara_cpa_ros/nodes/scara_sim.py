"""scara_sim: a simulated SCARA with true geometric defects, driven by joint commands."""

from __future__ import annotations

import math

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from scipy.spatial.transform import RigidTransform, Rotation
from sensor_msgs.msg import JointState

from scara_cpa_ros.errors import ModelError, ScaraCpaError
from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.model.vector_model import REVOLUTE, VectorModel, joint_types_from_code, parameter_names
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.common import ERROR, RELIABLE, diagnostic
from scara_cpa_ros.sim.campaign import paper_truth
from scara_cpa_ros.sim.motion import JointMove, MotionLimits
from scara_cpa_ros.topics import JOINT_COMMAND, JOINT_STATES, SCARA_STATUS, SIM_TRUE_TARGET

RANGES = {
    "settle_ratio": (0.0, 1.0),
    "settle_frequency_hz": (0.0, 1000.0),
    "repeatability_rad": (0.0, 0.01),
    "repeatability_m": (0.0, 0.01),
    "seed": (0, 2**31 - 1),
}
"""time_scale, publish_rate_hz and settle_time_constant_s are checked positive in the node."""


class ScaraSim(ScaraCpaNode):
    """Publishes the joint states it moves through and, for the tracker simulation, the true target."""

    NODE_NAME = "scara_sim"

    def __init__(self) -> None:
        super().__init__()
        joints = self.declare_parameter("joint_types", "RR").value
        try:
            types = joint_types_from_code(joints)
        except ModelError as error:
            raise ScaraCpaError(f"parameter joint_types: {error}") from None
        n = len(types)
        nominal = paper_truth()
        defaults = {name: float(nominal.parameters.get(name, 0.0)) for name in parameter_names(types)}
        defaults |= {
            "base_translation": nominal.T_tracker_base.translation.tolist(),
            "base_rotation_xyzw": nominal.T_tracker_base.rotation.as_quat().tolist(),
            "joint_names": [f"joint{k}" for k in range(1, n + 1)],
            "initial_positions": [0.0] * n,
            "max_velocity": [3.0 if t == REVOLUTE else 0.5 for t in types],
            "max_acceleration": [20.0 if t == REVOLUTE else 5.0 for t in types],
            "settle_ratio": 0.003,
            "settle_time_constant_s": 0.04,
            "settle_frequency_hz": 12.0,
            "repeatability_rad": 1.0e-5,
            "repeatability_m": 2.0e-6,
            "publish_rate_hz": 100.0,
            "time_scale": 1.0,
            "seed": 0,
        }
        p = self.declare_defaults(defaults, RANGES)
        for positive in ("publish_rate_hz", "time_scale", "settle_time_constant_s"):
            if not p[positive] > 0:
                raise ScaraCpaError(f"parameter {positive} is {p[positive]}: it must be positive")
        translation = np.array(p["base_translation"], dtype=float)
        quaternion = np.array(p["base_rotation_xyzw"], dtype=float)
        if translation.shape != (3,) or quaternion.shape != (4,) or np.linalg.norm(quaternion) == 0:
            raise ScaraCpaError("parameters base_translation (3 values, m) and base_rotation_xyzw (4) are malformed")
        try:
            self.truth = VectorModel(
                types,
                {name: float(p[name]) for name in parameter_names(types)},
                RigidTransform.from_components(translation, Rotation.from_quat(quaternion)),
            )
        except ModelError as error:
            raise ScaraCpaError(f"true geometry: {error}") from None
        self.names = list(p["joint_names"])
        for key in ("joint_names", "initial_positions", "max_velocity", "max_acceleration"):
            if len(p[key]) != n:
                raise ScaraCpaError(f"parameter {key} needs {n} values, one per joint")
        for key in ("max_velocity", "max_acceleration"):
            if not all(math.isfinite(v) and v > 0 for v in p[key]):
                raise ScaraCpaError(f"parameter {key} is {list(p[key])}: every joint's must be positive")
        self.limits = MotionLimits(
            np.array(p["max_velocity"], float),
            np.array(p["max_acceleration"], float),
            p["settle_ratio"],
            p["settle_time_constant_s"],
            p["settle_frequency_hz"],
        )
        per_joint = [p["repeatability_rad"] if t == REVOLUTE else p["repeatability_m"] for t in types]
        self.repeatability = np.array(per_joint)
        self.time_scale = float(p["time_scale"])
        self.rng = np.random.default_rng(int(p["seed"]))
        start = np.array(p["initial_positions"], float)
        self.move = JointMove.plan(self._sim_time(), start, start, start, start, self.limits)
        self.joint_pub = self.create_publisher(JointState, JOINT_STATES, RELIABLE)
        self.target_pub = self.create_publisher(PointStamped, SIM_TRUE_TARGET, RELIABLE)
        self.status_pub = self.create_publisher(DiagnosticArray, SCARA_STATUS, RELIABLE)
        self.create_subscription(JointState, JOINT_COMMAND, self._on_command, RELIABLE)
        self.create_timer(1.0 / float(p["publish_rate_hz"]), self._publish)
        self.get_logger().info(f"simulating a {joints} SCARA, time scale {self.time_scale:g}")

    def _sim_time(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9 * self.time_scale

    def _on_command(self, command: JointState) -> None:
        goal = np.array(command.position, dtype=float)
        if list(command.name) != self.names or len(goal) != len(self.names) or not np.all(np.isfinite(goal)):
            reason = f"joint command for {list(command.name)} with {len(goal)} finite values ignored: send {self.names}"
            self.get_logger().error(reason)
            self.status_pub.publish(diagnostic(self, "scara_sim", ERROR, reason, {}))
            return
        if np.array_equal(goal, self.move.goal):
            return  # a repeat of the command under way
        now = self._sim_time()
        q_true, _ = self.move.true_state(now)
        q_seen, _ = self.move.state(now)
        rest = goal + self.rng.normal(0.0, 1.0, len(goal)) * self.repeatability
        self.move = JointMove.plan(now, q_seen, goal, q_true, rest, self.limits)

    def _publish(self) -> None:
        now = self._sim_time()
        stamp = self.get_clock().now().to_msg()
        q, v = self.move.state(now)
        state = JointState(name=self.names, position=q.tolist(), velocity=v.tolist())
        state.header.stamp = stamp
        self.joint_pub.publish(state)
        q_true, _ = self.move.true_state(now)
        p = self.truth.target_in_tracker(q_true[None, :])[0]
        target = PointStamped()
        target.header.stamp = stamp
        target.header.frame_id = TRACKER_FRAME
        target.point.x, target.point.y, target.point.z = (float(c) for c in p)
        self.target_pub.publish(target)


def main(args: list[str] | None = None) -> int:
    return run(ScaraSim, args)


if __name__ == "__main__":
    raise SystemExit(main())

"""scara_sim: a simulated SCARA with true geometric defects that follows joint trajectories as
ros2_control's JointTrajectoryController does, and publishes its joint states."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray
from scipy.spatial.transform import RigidTransform, Rotation
from sensor_msgs.msg import JointState, PointCloud2
from trajectory_msgs.msg import JointTrajectory

from scara_cpa_ros.errors import ModelError, ScaraCpaError, TrajectoryError
from scara_cpa_ros.frames import TRACKER_FRAME
from scara_cpa_ros.graph.parameters import ScaraSimParameters
from scara_cpa_ros.model.vector_model import REVOLUTE, VectorModel, parameter_names
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.diagnostics import diagnostic
from scara_cpa_ros.nodes.messages import stream_cloud, to_stamp
from scara_cpa_ros.nodes.qos import RELIABLE, STREAMED
from scara_cpa_ros.robot import read_robot, shipped_robot_file
from scara_cpa_ros.robot.scara_size import base_problem, geometry_problem
from scara_cpa_ros.robot.trajectory import trajectory_points
from scara_cpa_ros.sim.campaign import paper_T_tracker_base
from scara_cpa_ros.sim.instruments import InstrumentClock
from scara_cpa_ros.sim.joint_errors import OutputSide, simulated_errors, simulated_names
from scara_cpa_ros.sim.motion import TAKE_UP_M, TAKE_UP_RAD, JointMove, MotionLimits
from scara_cpa_ros.stamps import NS_PER_S, stamp_ns
from scara_cpa_ros.status import Level, StatusReport
from scara_cpa_ros.topics import JOINT_STATES, SCARA_STATUS, SIM_TRUE_TARGET, joint_trajectory_topic

TICK_S = 0.02
"""Wall time between two publications: the joint states read since the one before (publish_rate_hz a simulated
second) and the true target's batch. A wake-up of the executor costs more than the messages it sends (a tick
every 10 ms kept the node at 17 % of a core at rest, every 20 ms at 9 %, with the target at rest computed once)."""


class ScaraSim(ScaraCpaNode):
    """Follows each JointTrajectory within the robot description's limits; publishes the joint states
    it moves through and, for the tracker simulation, the true target."""

    NODE_NAME = "scara_sim"

    def __init__(self) -> None:
        super().__init__()
        robot_path = self.declare_parameter("robot", "").value
        self.robot = read_robot(Path(robot_path) if robot_path else shipped_robot_file(("revolute", "revolute")))
        types = self.robot.joint_types
        nominal = self.robot.nominal_model(paper_T_tracker_base())
        p = self.declare(
            ScaraSimParameters(
                robot=robot_path,
                geometry={name: float(nominal.parameters.get(name, 0.0)) for name in parameter_names(types)},
                base_translation=nominal.T_tracker_base.translation.tolist(),
                base_rotation_xyzw=nominal.T_tracker_base.rotation.as_quat().tolist(),
                initial_positions=[0.0] * len(types),
                joint_errors=dict.fromkeys(simulated_names(types), 0.0),
            )
        )
        translation = np.array(p.base_translation, dtype=float)
        quaternion = np.array(p.base_rotation_xyzw, dtype=float)
        if (translation.shape != (3,) or quaternion.shape != (4,) or not np.all(np.isfinite(quaternion))
                or np.linalg.norm(quaternion) == 0):  # fmt: skip
            raise ScaraCpaError(
                "parameters base_translation (3 finite values, m) and base_rotation_xyzw (4, not all 0) are malformed"
            )
        problem = geometry_problem(p.geometry, types) or base_problem(translation.tolist())
        if problem:
            raise ScaraCpaError(f"the true geometry is no SCARA's: {problem}")
        try:
            self.truth = VectorModel(
                types,
                {name: float(value) for name, value in p.geometry.items()},
                RigidTransform.from_components(translation, Rotation.from_quat(quaternion)),
            )
        except ModelError as error:
            raise ScaraCpaError(f"true geometry: {error}") from None
        start = np.array(p.initial_positions, float)
        if start.shape != (len(types),) or self.robot.outside_limits(start).any():
            raise ScaraCpaError(f"parameter initial_positions needs {len(types)} values within the joint limits")
        errors = simulated_errors(p.joint_errors, types, self.robot.gear_ratios)
        self.output_side = OutputSide(errors, start) if errors.any else None
        """Where the target's joints are, beyond the encoders' values: None, a purely geometric arm."""
        self.limits = MotionLimits(
            self.robot.velocity, self.robot.acceleration, p.settle_ratio, p.settle_time_constant_s,
            p.settle_frequency_hz, np.array([TAKE_UP_RAD if t == REVOLUTE else TAKE_UP_M for t in types]),
        )  # fmt: skip
        self.repeatability = np.array([p.repeatability_rad if t == REVOLUTE else p.repeatability_m for t in types])
        self.time_scale = p.time_scale
        self.rng = np.random.default_rng(p.seed)
        self.clock = InstrumentClock(jitter_s=p.stamp_jitter_s)
        self.move = JointMove.plan(self._sim_time(), start, start, start, start, self.limits)
        self.joint_pub = self.create_publisher(JointState, JOINT_STATES, STREAMED)
        self.target_pub = self.create_publisher(PointCloud2, SIM_TRUE_TARGET, STREAMED)
        self.truth_spacing_ns = NS_PER_S / (p.true_target_rate_hz * self.time_scale)
        """Wall time between two samples of the true target."""
        self.truth_next_ns = self.get_clock().now().nanoseconds
        self.state_spacing_ns = NS_PER_S / (p.publish_rate_hz * self.time_scale)
        """Wall time between two joint states."""
        self.state_next_ns = self.truth_next_ns
        self._rest_target: tuple[np.ndarray, np.ndarray] | None = None
        """The joints at rest and the target there: computed once, not at every tick."""
        self.status_pub = self.create_publisher(DiagnosticArray, SCARA_STATUS, RELIABLE)
        topic = joint_trajectory_topic(p.controller)
        self.create_subscription(JointTrajectory, topic, self._on_trajectory, RELIABLE)
        self.create_timer(TICK_S, self._publish)
        self.get_logger().info(f"simulating {self.robot.name}, trajectories on {topic}, time scale {self.time_scale:g}")

    def _sim_time(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9 * self.time_scale

    def _publish_truth(self, now_ns: int) -> None:
        """The true target at every sample instant since the last batch up to `now_ns` (at most a second's);
        the robot at rest, the last instant alone (what lies between is the same)."""
        first = max(self.truth_next_ns, now_ns - NS_PER_S)
        stamps = first + np.round(np.arange(0.0, now_ns - first + 1, self.truth_spacing_ns)).astype(np.int64)
        if not len(stamps):
            return
        if first * 1e-9 * self.time_scale > self.move.at_rest_s:
            stamps = stamps[-1:]
        self.truth_next_ns = int(stamps[-1] + round(self.truth_spacing_ns))
        q = self.move.true_positions(stamps * 1e-9 * self.time_scale)
        if self._rest_target is not None and len(q) == 1 and np.array_equal(q, self._rest_target[0]):
            p = self._rest_target[1]
        else:
            p = self.truth.target_in_tracker(q if self.output_side is None else self.output_side.output(q))
            self._rest_target = (q, p) if len(q) == 1 else None
        self.target_pub.publish(stream_cloud(int(stamps[0]), (stamps - stamps[0]) / NS_PER_S, p, TRACKER_FRAME))

    def _status(self, level: Level, message: str) -> None:
        self.status_pub.publish(diagnostic(self, "scara_sim", StatusReport(level, message)))

    def _on_trajectory(self, trajectory: JointTrajectory) -> None:
        try:
            points = trajectory_points(trajectory, self.robot)
        except TrajectoryError as error:
            self.get_logger().error(f"trajectory refused: {error}")
            self._status(Level.ERROR, f"trajectory refused: {error}")
            return
        if len(points) == 1 and np.array_equal(points[0][1], self.move.goal):
            return  # a repeat of the goal under way (the sequencer re-sends its command)
        self._publish_truth(self.get_clock().now().nanoseconds)  # the old move's, up to the new one
        now = self._sim_time()
        # Trajectory times run on the robot's clock; a header stamp in the future delays the start.
        start_ns = stamp_ns(trajectory.header.stamp)
        delay = max(0.0, (start_ns - self.get_clock().now().nanoseconds) * 1e-9 * self.time_scale) if start_ns else 0.0
        q_true, _ = self.move.true_state(now)
        q_seen, v_seen = self.move.state(now)
        rest = points[-1][1] + self.rng.normal(0.0, 1.0, len(q_seen)) * self.repeatability
        timed = [(t + delay, q, v) for t, q, v, _ in points]
        if delay:
            timed.insert(0, (delay, q_seen, np.zeros_like(q_seen)))
        self.move = JointMove.follow(now, q_seen, v_seen, timed, q_true, rest, self.limits)
        if self.move.stretched:
            self._status(Level.WARN, "trajectory slowed down to stay within the joint limits")
        else:
            self._status(Level.OK, f"following a trajectory of {len(points)} points, {self.move.duration:.3f} s")

    def _publish(self) -> None:
        """The joint states read since the last tick, publish_rate_hz a simulated second (a robot's rate, not
        a wall clock's: at time scale 12 a sweep's constant-speed part has its 100 Hz worth of states), each
        stamped when read; the true target's batch. Every TICK_S."""
        now_ns = self.get_clock().now().nanoseconds
        first = max(self.state_next_ns, now_ns - NS_PER_S)
        read_ns = first + np.round(np.arange(0.0, now_ns - first + 1, self.state_spacing_ns)).astype(np.int64)
        if len(read_ns):
            self.state_next_ns = int(read_ns[-1] + round(self.state_spacing_ns))
            q, v = self.move.states(read_ns * 1e-9 * self.time_scale)
            for at_ns, position, velocity in zip(self.clock.stamps(read_ns, 0, self.rng), q, v, strict=True):
                state = JointState(name=list(self.robot.joint_names), position=position.tolist(),
                                   velocity=velocity.tolist())  # fmt: skip
                state.header.stamp = to_stamp(int(at_ns))
                self.joint_pub.publish(state)
        self._publish_truth(now_ns)


def main(args: list[str] | None = None) -> int:
    return run(ScaraSim, args)


if __name__ == "__main__":
    raise SystemExit(main())

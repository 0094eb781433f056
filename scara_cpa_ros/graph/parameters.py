"""The typed parameter set of every node (msg_docs/topics.md): what the node declares, with its defaults and
ranges, and what whoever starts it (the campaign command) gives it. Free of ROS."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

from scara_cpa_ros.parameters import field_default, ranged
from scara_cpa_ros.sequencing.plan import JOINT_STATE_RATE_HZ
from scara_cpa_ros.sequencing.standstill import StoppedRobotRule
from scara_cpa_ros.sim.instruments import RobotRepeatability, TrackerNoise
from scara_cpa_ros.topics import (
    CALIBRATION_AXES,
    CALIBRATION_BASE,
    CALIBRATION_RESULT,
    CALIBRATION_ROBOT_DESCRIPTION,
    CALIBRATION_STATUS,
    COMPENSATOR_STATUS,
    COMPENSATOR_TRAJECTORY,
    DEFAULT_CONTROLLER,
    JOINT_STATES,
    MAX_JOINTS,
    PLAN,
    SEQUENCER_STATUS,
    SEQUENCER_SWEEP,
    TRACKER_POINT,
    TRACKER_POINT_COVARIANCE,
    TRACKER_STATUS,
    TRACKER_STREAM,
    VERIFICATION_RESULT,
    VERIFICATION_STATUS,
    joint_trajectory_topic,
    sweep_pose_topic,
    verification_pose_topic,
)
from scara_cpa_ros.verification.procedure import DEFAULT_BAND_M, DEFAULT_CYCLES, PASSES

SEED_RANGE = (0, 2**31 - 1)


@dataclass(frozen=True)
class ScaraSimParameters:
    robot: str = ""
    """'': the shipped description of the paper's arm."""
    controller: str = DEFAULT_CONTROLLER
    geometry: dict[str, float] = field(default_factory=dict)
    """The true geometry, one parameter per vector-model name (a1, dtheta1, ...); the node's default is
    the robot description's nominal geometry."""
    base_translation: list[float] = field(default_factory=list)
    """m; the node's default is the paper's Table 2."""
    base_rotation_xyzw: list[float] = field(default_factory=list)
    initial_positions: list[float] = field(default_factory=list)
    """The node's default: every joint at 0."""
    settle_ratio: float = ranged(0.003, 0.0, 1.0)
    settle_time_constant_s: float = ranged(0.04, 1e-6, 1e6)
    settle_frequency_hz: float = ranged(12.0, 0.0, 1000.0)
    repeatability_rad: float = ranged(RobotRepeatability.revolute_std_rad, 0.0, 0.01)
    repeatability_m: float = ranged(RobotRepeatability.prismatic_std_m, 0.0, 0.01)
    publish_rate_hz: float = ranged(JOINT_STATE_RATE_HZ, 0.1, 10_000.0)
    true_target_rate_hz: float = ranged(1000.0, 1.0, 100_000.0)
    """Samples of the true target per simulated second, on /sim/true_target (simulation only)."""
    time_scale: float = ranged(1.0, 1e-3, 1000.0)
    seed: int = ranged(0, *SEED_RANGE)
    stamp_jitter_s: float = ranged(0.0, 0.0, 0.01)
    """The std of a joint state's stamp about the instant its positions are of (a controller loop's)."""
    joint_errors: dict[str, float] = field(default_factory=dict)
    """The true joint errors beyond geometry, one parameter per name of sim.joint_errors.simulated_names
    (te1c1, lm1, take_up1, ...); the node's default: all 0, none."""


@dataclass(frozen=True)
class TrackerNoiseParameters:
    """A simulated tracker's noise (sim.instruments.TrackerNoise), the true target's freshness, its seed."""

    range_std_m: float = ranged(TrackerNoise.range_std_m, 0.0, 0.01)
    range_std_per_m: float = ranged(TrackerNoise.range_std_per_m, 0.0, 0.001)
    angle_std_rad: float = ranged(TrackerNoise.angle_std_rad, 0.0, 0.01)
    reseat_std_m: float = ranged(TrackerNoise.reseat_std_m, 0.0, 0.01)
    reseat_radius_m: float = ranged(1e-3, 0.0, 1.0)
    beam_break_probability: float = ranged(0.02, 0.0, 0.99)
    max_target_age_s: float = ranged(0.2, 0.001, 60.0)
    seed: int = ranged(1, *SEED_RANGE)

    def noise(self) -> TrackerNoise:
        return TrackerNoise(self.range_std_m, self.range_std_per_m, self.angle_std_rad, self.reseat_std_m)


@dataclass(frozen=True)
class EmsconSimParameters(TrackerNoiseParameters):
    port: int = ranged(700, 1, 65535)
    """On loopback only."""
    clock_offset_s: float = ranged(0.0, -10.0, 10.0)
    """The tracker's clock minus the robot's: its records' lTime1, lTime2 are on its own clock."""


@dataclass(frozen=True)
class LeicaTrackerParameters:
    host: str = "127.0.0.1"
    port: int = ranged(700, 1, 65535)
    length_unit: str = "mm"
    """What the tracker is set to send lengths in (m, mm, um, ft, yd, in); the driver converts."""
    angle_unit: str = "deg"
    """rad, deg or gon."""
    coordinates: str = "RHR"
    """RHR (Cartesian) or SCW (spherical: Hz clockwise, zenith angle, distance); the driver converts."""
    measurement_time_s: float = ranged(0.5, 0.001, 60.0)
    """A stationary measurement's time (lMeasTime, whole ms)."""
    continuous_rate_hz: float = ranged(1000.0, 0.02, 1000.0)
    """The continuous time mode's rate (lTimeSeparation, whole ms: 1000 Hz at most)."""
    packet_rate: int = ranged(10, 3, 10)
    """ES_SP_TcpDataPacketRate: continuous packets a second."""
    reflector: int = ranged(-1, -1, 10000)
    """The tracker's internal reflector id to set (-1: keep the tracker's)."""
    initialize: bool = False
    """Send Initialize at connect (a tracker just powered on)."""
    connect_timeout_s: float = ranged(5.0, 0.1, 60.0)


@dataclass(frozen=True)
class TrackerSimParameters(TrackerNoiseParameters):
    stream_rate_hz: float = ranged(0.0, 0.0, 100_000.0)
    stream_wait_for_subscribers: int = ranged(0, 0, 1000)
    stream_count: int = ranged(0, 0, 10**12)
    continuous_rate_hz: float = ranged(1000.0, 1.0, 100_000.0)
    clock_offset_s: float = ranged(0.0, -10.0, 10.0)
    """The tracker's clock minus the robot's (scara_sim's): every stamp it gives is on its own clock."""
    clock_drift_ppm: float = ranged(0.0, -1000.0, 1000.0)
    stamp_jitter_s: float = ranged(0.0, 0.0, 0.01)
    measurement_time_s: float = ranged(0.0, 0.0, 60.0)
    """How long a measurement on request takes (0: an instant one; a tracker's fast point, 0.5 s)."""


@dataclass(frozen=True)
class SequencerParameters(StoppedRobotRule):
    plan_file: str = ""
    """'': the paper's plan."""
    robot: str = ""
    controller: str = DEFAULT_CONTROLLER
    autostart: bool = True
    progress_file: str = ""
    campaign_id: str = ""
    """'': a new one (or the progress file's); the node sets it to the id it uses."""


DEFAULT_TOPICS = [
    PLAN, joint_trajectory_topic(DEFAULT_CONTROLLER), JOINT_STATES, TRACKER_POINT, TRACKER_POINT_COVARIANCE,
    TRACKER_STATUS, SEQUENCER_STATUS,
    SEQUENCER_SWEEP,
    *(sweep_pose_topic(k) for k in range(1, MAX_JOINTS + 1)),
    CALIBRATION_RESULT, CALIBRATION_BASE, CALIBRATION_AXES, CALIBRATION_STATUS, CALIBRATION_ROBOT_DESCRIPTION,
    TRACKER_STREAM, COMPENSATOR_TRAJECTORY, COMPENSATOR_STATUS, VERIFICATION_STATUS, VERIFICATION_RESULT,
    *(verification_pose_topic(name) for name in PASSES),
]  # fmt: skip
"""What the recorder records by default: everything a campaign, its identification and its pose test need."""


@dataclass(frozen=True)
class RecorderParameters:
    bag_directory: str = "bags"
    bag_name: str = ""
    """'': campaign_<date>_<time>."""
    topics: list[str] = field(default_factory=lambda: list(DEFAULT_TOPICS))
    discovery_period_s: float = ranged(0.2, 0.01, 60.0)
    resume: bool = False


@dataclass(frozen=True)
class IdentificationParameters:
    bag: str = ""
    """'': live."""
    method: str = "vector"
    output: str = ""
    overwrite: bool = False
    identify_when_complete: bool = True
    recover_from: str = ""
    robot: str = ""
    joint_errors: str = "auto"
    """none, auto or the highest order K (identify --joint-errors)."""


@dataclass(frozen=True)
class PlayerParameters:
    bag: str = ""
    rate: float = ranged(1.0, 0.001, 1000.0)
    topics: list[str] = field(default_factory=lambda: [""])
    """[''] : every topic of the bag (a ROS string array cannot be empty)."""
    wait_for_subscribers_s: float = ranged(0.0, 0.0, 3600.0)
    linger_s: float = ranged(1.0, 0.0, 3600.0)


@dataclass(frozen=True)
class CompensatorParameters:
    calibration: str = ""
    """'': the latched /calibration/result."""
    robot: str = ""
    controller: str = DEFAULT_CONTROLLER
    rest_keeps_approach: bool = False
    """A joint at rest at a point keeps the side it came from (a controller that settles without going back);
    False: its lost motion's side there is unknown (robot.trajectory.approach_directions)."""


@dataclass(frozen=True)
class VerifierParameters(StoppedRobotRule):
    robot: str = ""
    calibration: str = ""
    """'': the first /calibration/result."""
    controller: str = DEFAULT_CONTROLLER
    cycles: int = ranged(DEFAULT_CYCLES, 2, 1000)
    band_m: float = ranged(DEFAULT_BAND_M, 1e-7, 0.1)
    output: str = ""
    time_scale: float = ranged(1.0, 1e-3, 1000.0)


NODE_PARAMETERS: dict[str, type[Any]] = {
    "scara_sim": ScaraSimParameters,
    "tracker_sim": TrackerSimParameters,
    "emscon_sim": EmsconSimParameters,
    "leica_tracker": LeicaTrackerParameters,
    "sequencer": SequencerParameters,
    "recorder": RecorderParameters,
    "identification": IdentificationParameters,
    "player": PlayerParameters,
    "compensator": CompensatorParameters,
    "verifier": VerifierParameters,
}
"""Each node (`ros2 run scara_cpa_ros <node>`) and its parameter set."""


def given_items(parameters: Any) -> Iterator[tuple[str, Any]]:
    """The parameters of a set as a command line gives them to its node: those that differ from the
    node's defaults, and each entry of a mapping field as a parameter of its own."""
    for f in dataclasses.fields(parameters):
        value = getattr(parameters, f.name)
        if isinstance(value, dict):
            yield from value.items()
        elif value != field_default(f):
            yield f.name, value

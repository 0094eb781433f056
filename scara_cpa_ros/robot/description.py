"""The robot description: each joint's name, type and limits, and the robot's nominal geometry (SI)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from scara_cpa_ros.model.vector_model import REVOLUTE, VectorModel
from scara_cpa_ros.units import describe_joint_value

if TYPE_CHECKING:
    from scipy.spatial.transform import RigidTransform

LIMIT_TOLERANCE = 1e-9
"""Rad or m: a value written at a limit in degrees stays at it once converted."""


@dataclass(frozen=True)
class RobotJoint:
    """One joint as ros2_control's joint limits give it: rad, rad/s, rad/s^2 (m... for a prismatic one)."""

    name: str
    type: str
    lower: float
    upper: float
    velocity: float
    acceleration: float
    gear_ratio: float | None = None
    """The transmission's reduction, motor turns per output turn, when the description gives it (a revolute
    joint's): a harmonic drive's ripple comes twice a turn of its wave generator."""

    @property
    def limits(self) -> str:
        """Its position limits as a person reads them, e.g. `-150 deg to 150 deg`."""
        return f"{describe_joint_value(self.lower, self.type)} to {describe_joint_value(self.upper, self.type)}"


@dataclass(frozen=True)
class RobotDescription:
    """A robot's joints, in the order of its joint values, and its nominal vector-model parameters."""

    name: str
    joints: tuple[RobotJoint, ...]
    nominal: dict[str, float]
    """Every parameter of the vector model, SI (those the file leaves out are 0)."""
    serial: str | None = None
    """The robot's serial number, which the registry knows it by (None: the description gives none)."""

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def joint_types(self) -> tuple[str, ...]:
        return tuple(j.type for j in self.joints)

    @property
    def lower(self) -> np.ndarray:
        return np.array([j.lower for j in self.joints])

    @property
    def upper(self) -> np.ndarray:
        return np.array([j.upper for j in self.joints])

    @property
    def gear_ratios(self) -> tuple[float | None, ...]:
        return tuple(j.gear_ratio for j in self.joints)

    @property
    def velocity(self) -> np.ndarray:
        return np.array([j.velocity for j in self.joints])

    @property
    def acceleration(self) -> np.ndarray:
        return np.array([j.acceleration for j in self.joints])

    def nominal_model(self, T_tracker_base: RigidTransform | None = None) -> VectorModel:
        """The vector model with the nominal parameters (base frame: identity unless given)."""
        return VectorModel.zero(self.joint_types, T_tracker_base).with_parameters(**self.nominal)

    def outside_limits(self, q: np.ndarray, tolerance: float = LIMIT_TOLERANCE) -> np.ndarray:
        """(N, n) whether each joint value is beyond its joint's limits."""
        q = np.atleast_2d(q)
        return (q < self.lower - tolerance) | (q > self.upper + tolerance)

    def into_limits(self, q: np.ndarray, tolerance: float = LIMIT_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
        """Joint values (N, n) with each revolute angle outside its joint's limits turned by the fewest
        whole turns that bring it inside, and which values are outside the limits even so."""
        q = np.array(np.atleast_2d(q), dtype=float)
        lower, upper = self.lower - tolerance, self.upper + tolerance
        for j, joint in enumerate(self.joints):
            if joint.type == REVOLUTE:
                fewest = np.ceil((lower[j] - q[:, j]) / (2 * np.pi))
                most = np.floor((upper[j] - q[:, j]) / (2 * np.pi))
                turns = np.where(fewest <= most, np.clip(0.0, fewest, most), 0.0)
                q[:, j] += 2 * np.pi * turns
        return q, self.outside_limits(q, tolerance)

    def move_duration(self, start: np.ndarray, goal: np.ndarray) -> float:
        """The time of a move from start to goal within the joints' velocity and acceleration limits."""
        return move_duration(np.abs(np.asarray(goal, float) - start), self.velocity, self.acceleration)


def move_duration(distance: np.ndarray, max_velocity: np.ndarray, max_acceleration: np.ndarray) -> float:
    """The duration of the synchronised cubic blend that moves each joint by distance (SI), s.

    A cubic blend peaks at 1.5 d/T in speed and 6 d/T^2 in acceleration: the slowest joint sets T.
    """
    times = np.maximum(1.5 * distance / max_velocity, np.sqrt(6 * distance / max_acceleration))
    return float(times.max(initial=0.0))


def in_joint_order(
    joint_names: Sequence[str],
    names: Sequence[str],
    position: Sequence[float] | np.ndarray,
    velocity: Sequence[float] | np.ndarray,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Positions and velocities (empty when the state has none) of a joint state (sensor_msgs/JointState's
    name, position, velocity) in the order of joint_names, matched by name (other joints ignored); None
    for a state without every one of them."""
    names = list(names)
    if not all(name in names for name in joint_names) or len(position) != len(names):
        return None
    order = [names.index(name) for name in joint_names]
    speeds = np.array(velocity, dtype=float)[order] if len(velocity) == len(names) else np.zeros(0)
    return np.array(position, dtype=float)[order], speeds

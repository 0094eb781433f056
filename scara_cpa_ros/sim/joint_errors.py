"""Joint errors beyond geometry of the simulated robot: each joint's transmission error, a sum of harmonics of
its angle, and its lost motion, an offset that depends on the direction of travel, taken up after each
reversal (a Dahl-type hysteresis in the travel, not a step). The encoders see the motor side; the target
moves with the output side: output = encoder + transmission error + lost motion."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.model.vector_model import REVOLUTE

ORDERS = (1, 2, 3)
"""Harmonics per output turn drawn for each revolute joint."""
AMPLITUDE_RAD = (10e-6, 40e-6)
"""Each harmonic's amplitude, drawn uniformly: their sum reaches 0.1-0.15 mrad peak to peak, a harmonic drive's
positioning accuracy over one output turn (Harmonic Drive CSF/CSG catalogue, "Positioning Accuracy", Table
40: 2.9e-4 rad, 1 arcmin, standard at ratios of 50 and more; 1.5e-4 rad, 0.5 arcmin, for size 25 and up)."""
LOST_MOTION_RAD = (30e-6, 40e-6)
"""The lost motion's half-width b, drawn uniformly: a width of 60-80 urad, under the catalogue's 1 arcmin
(2.9e-4 rad) of hysteresis loss."""
TAKE_UP_RAD = (1e-3, 3e-3)
"""The travel w over which a reversal takes the lost motion up (63 % in w, 95 % in 3 w), drawn uniformly:
0.06-0.17 deg, the windup of a flexspline reversed against friction."""


@dataclass(frozen=True)
class JointError:
    """One joint's errors beyond geometry (SI: rad for a revolute joint)."""

    orders: tuple[float, ...] = ()
    """Harmonics of the transmission error, cycles per output turn."""
    amplitudes: tuple[float, ...] = ()
    phases: tuple[float, ...] = ()
    lost_motion: float = 0.0
    """b: the output lags the motor by b after travel one way, by -b after travel the other."""
    take_up: float = 1e-3
    """w: the travel over which a reversal takes the lost motion up."""

    def transmission(self, q: np.ndarray) -> np.ndarray:
        """The transmission error at the encoder angles q."""
        q = np.asarray(q, dtype=float)
        return sum((a * np.sin(k * q + p) for k, a, p in zip(self.orders, self.amplitudes, self.phases, strict=True)),
                   np.zeros_like(q))  # fmt: skip

    def after(self, lag: float, travel: np.ndarray) -> np.ndarray:
        """The lost motion's state after the signed travels `travel` (one direction each) from the state `lag`."""
        travel = np.asarray(travel, dtype=float)
        target = np.sign(travel) * self.lost_motion
        return np.asarray(np.where(travel == 0, lag, target + (lag - target) * np.exp(-np.abs(travel) / self.take_up)))


@dataclass(frozen=True)
class JointErrors:
    """Every joint's errors beyond geometry, and each joint's lost-motion state as a path goes."""

    joints: tuple[JointError, ...]

    @classmethod
    def none(cls, n: int) -> JointErrors:
        return cls(tuple(JointError() for _ in range(n)))

    @classmethod
    def drawn(cls, joint_types: Sequence[str], rng: np.random.Generator) -> JointErrors:
        """Seeded draws at a harmonic drive's magnitudes for each revolute joint; none for a prismatic one."""
        joints = []
        for kind in joint_types:
            if kind != REVOLUTE:
                joints.append(JointError())
                continue
            amplitudes = tuple(float(a) for a in rng.uniform(*AMPLITUDE_RAD, len(ORDERS)))
            phases = tuple(float(p) for p in rng.uniform(0.0, 2 * np.pi, len(ORDERS)))
            lost_motion, take_up = float(rng.uniform(*LOST_MOTION_RAD)), float(rng.uniform(*TAKE_UP_RAD))
            joints.append(JointError(tuple(float(k) for k in ORDERS), amplitudes, phases, lost_motion, take_up))
        return cls(tuple(joints))

    def output(self, q: np.ndarray, lag: np.ndarray) -> np.ndarray:
        """(N, n) the output angles at the encoder angles q (N, n), with the lost-motion states lag (N, n)."""
        q = np.asarray(q, dtype=float)
        transmission = np.column_stack([j.transmission(q[:, k]) for k, j in enumerate(self.joints)])
        return q + transmission + lag

    def along(self, path: np.ndarray, lag: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The lost-motion states (N, n) at each pose of a path (N, n) that starts in the states lag (n,), each
        joint moving one way between two poses; and the states at its end."""
        path = np.asarray(path, dtype=float)
        states = np.empty_like(path)
        state = np.asarray(lag, dtype=float).copy()
        states[0] = state
        steps = np.diff(path, axis=0)
        for i, step in enumerate(steps, start=1):
            state = np.array([j.after(s, d) for j, s, d in zip(self.joints, state, step, strict=True)], dtype=float)
            states[i] = state
        return states, state

"""Joint errors beyond geometry of the simulated robot: each joint's transmission error, a sum of harmonics of
its angle (a harmonic drive's ripple among them, where the robot description gives the joint's gear ratio), and
its lost motion, an offset that depends on the direction of travel, taken up after each
reversal (a Dahl-type hysteresis in the travel, not a step). The encoders see the motor side; the target
moves with the output side: output = encoder + transmission error + lost motion."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.model.vector_model import (
    REVOLUTE,
    lost_motion_names,
    take_up_names,
    transmission_names,
    transmission_term,
)

ORDERS = (1, 2, 3)
"""Harmonics per output turn drawn for each revolute joint."""
AMPLITUDE_RAD = (10e-6, 40e-6)
"""Each harmonic's amplitude, drawn uniformly: their sum reaches 0.1-0.15 mrad peak to peak, a harmonic drive's
positioning accuracy over one output turn (Harmonic Drive CSF/CSG catalogue, "Positioning Accuracy", Table
40: 2.9e-4 rad, 1 arcmin, standard at ratios of 50 and more; 1.5e-4 rad, 0.5 arcmin, for size 25 and up)."""
LOST_MOTION_RAD = (30e-6, 40e-6)
"""The lost motion's half-width b, drawn uniformly: a width of 60-80 urad, under the catalogue's 1 arcmin
(2.9e-4 rad) of hysteresis loss."""
RIPPLE_RAD = (2e-6, 6e-6)
"""The ripple's amplitude, drawn uniformly, at twice a turn of the wave generator (2 N per output turn at a
reduction N: the circular spline's engagement with the wave generator's two lobes, the frequency at which Tuttle
(MIT AI Lab TR-1365, 1992) and Ghorbel et al. (J. Mech. Des. 123(1), 2001) measure harmonic drives' kinematic
error). The amplitude is our choice, not a source's: a fraction of the catalogue's 2.9e-4 rad over a turn,
which the harmonics of ORDERS already take most of; at 325 mm, 1-2 um."""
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

    def along(self, path: np.ndarray, lag: float) -> np.ndarray:
        """(N,) the lost motion's state at each value of a path of this joint (N,) that starts in the state
        `lag`: between two reversals the travel since the last one takes it up (one exponential, so a stretch
        of a thousand samples costs no loop)."""
        steps = np.diff(np.asarray(path, dtype=float))
        states = np.full(len(steps) + 1, float(lag))
        moving = np.flatnonzero(steps)
        if not len(moving) or self.take_up <= 0.0:
            return states
        signs = np.sign(steps[moving])
        state = float(lag)
        for stretch in np.split(np.arange(len(moving)), np.flatnonzero(np.diff(signs)) + 1):
            at = moving[stretch]
            target = signs[stretch[0]] * self.lost_motion
            after = target + (state - target) * np.exp(-np.cumsum(np.abs(steps[at])) / self.take_up)
            states[at + 1] = after
            state = float(after[-1])
        # A step of no travel keeps the state of the step before it.
        changed = np.zeros(len(states), dtype=int)
        changed[moving + 1] = moving + 1
        return states[np.maximum.accumulate(changed)]

    def with_harmonic(self, order: float, amplitude: float, phase: float) -> JointError:
        return replace(self, orders=(*self.orders, order), amplitudes=(*self.amplitudes, amplitude),
                       phases=(*self.phases, phase))  # fmt: skip

    @classmethod
    def of_coefficients(cls, terms: Mapping[float, Sequence[float]], lost_motion: float, take_up: float) -> JointError:
        """A joint's errors from the model's terms: per order m, the coefficients (c, s) of cos(m q) and sin(m q)
        (VectorModel's te<k>c<m>, te<k>s<m>, and the simulator's ripple<k>c, ripple<k>s), its lost motion b (lm<k>)
        and take-up travel w."""
        orders = tuple(sorted(m for m, (c, s) in terms.items() if c or s))
        amplitudes = tuple(math.hypot(*terms[m]) for m in orders)
        phases = tuple(math.atan2(*terms[m]) for m in orders)  # a sin(m q + p) = a sin p cos + a cos p sin
        return cls(tuple(float(m) for m in orders), amplitudes, phases, lost_motion, take_up)


@dataclass(frozen=True)
class JointErrors:
    """Every joint's errors beyond geometry, and each joint's lost-motion state as a path goes."""

    joints: tuple[JointError, ...]

    @classmethod
    def none(cls, n: int) -> JointErrors:
        return cls(tuple(JointError() for _ in range(n)))

    @classmethod
    def drawn(
        cls, joint_types: Sequence[str], rng: np.random.Generator, gear_ratios: Sequence[float | None] = ()
    ) -> JointErrors:
        """Seeded draws at a harmonic drive's magnitudes for each revolute joint (its ripple too where
        `gear_ratios` gives the joint's reduction); none for a prismatic one."""
        joints: list[JointError] = []
        for kind in joint_types:
            if kind != REVOLUTE:
                joints.append(JointError())
                continue
            amplitudes = tuple(float(a) for a in rng.uniform(*AMPLITUDE_RAD, len(ORDERS)))
            phases = tuple(float(p) for p in rng.uniform(0.0, 2 * np.pi, len(ORDERS)))
            lost_motion, take_up = float(rng.uniform(*LOST_MOTION_RAD)), float(rng.uniform(*TAKE_UP_RAD))
            joints.append(JointError(tuple(float(k) for k in ORDERS), amplitudes, phases, lost_motion, take_up))
        # Drawn after the others, so that an arm's other errors are the same with its gear ratios or without.
        for k, ratio in enumerate(gear_ratios):
            if ratio is not None and joint_types[k] == REVOLUTE:
                amplitude, phase = float(rng.uniform(*RIPPLE_RAD)), float(rng.uniform(0.0, 2 * np.pi))
                joints[k] = joints[k].with_harmonic(ripple_order(ratio), amplitude, phase)
        return cls(tuple(joints))

    def output(self, q: np.ndarray, lag: np.ndarray) -> np.ndarray:
        """(N, n) the output angles at the encoder angles q (N, n), with the lost-motion states lag (N, n)."""
        q = np.asarray(q, dtype=float)
        transmission = np.column_stack([j.transmission(q[:, k]) for k, j in enumerate(self.joints)])
        return np.asarray(q + transmission + lag)

    def along(self, path: np.ndarray, lag: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The lost-motion states (N, n) at each pose of a path (N, n) that starts in the states lag (n,), each
        joint moving one way between two poses; and the states at its end."""
        path = np.asarray(path, dtype=float)
        states = np.column_stack([j.along(path[:, k], lag[k]) for k, j in enumerate(self.joints)])
        return states, states[-1].copy()

    @property
    def any(self) -> bool:
        return any(j.orders or j.lost_motion for j in self.joints)


def ripple_order(gear_ratio: float) -> float:
    """The ripple's cycles per output turn: twice a turn of the wave generator."""
    return 2.0 * gear_ratio


def seeded(joint_types: Sequence[str], seed: int, gear_ratios: Sequence[float | None] = ()) -> JointErrors:
    """The joint errors beyond geometry of the simulated arm of `seed` (scara-cpa's --sim-joint-errors), drawn
    from a stream of their own: its geometry is the same as without them."""
    return JointErrors.drawn(joint_types, np.random.default_rng([seed, 28]), gear_ratios)


MAX_ERROR_RAD = 0.01
"""A transmission coefficient or a lost motion at most: 0.6 deg, thirty times a harmonic drive's catalogue."""


def simulated_names(joint_types: Sequence[str]) -> tuple[str, ...]:
    """The simulator's joint-error parameters: per revolute joint k, the model's transmission coefficients of
    orders 1 to 3 (te<k>c<m>, te<k>s<m>), its lost motion lm<k>, the travel that takes it up, take_up<k>, and
    its ripple's coefficients of cos and sin(2 N q), ripple<k>c and ripple<k>s (rad each)."""
    revolute = [k for k, kind in enumerate(joint_types, start=1) if kind == REVOLUTE]
    ripple = tuple(f"ripple{k}{part}" for k in revolute for part in "cs")
    return (*transmission_names(joint_types, max(ORDERS)), *lost_motion_names(joint_types),
            *take_up_names(joint_types), *ripple)  # fmt: skip


def simulated_values(errors: JointErrors, joint_types: Sequence[str]) -> dict[str, float]:
    """The simulator's parameters (simulated_names) of `errors`, whose harmonics are of orders 1 to 3 and a
    ripple's."""
    values = dict.fromkeys(simulated_names(joint_types), 0.0)
    for k, (kind, joint) in enumerate(zip(joint_types, errors.joints, strict=True), start=1):
        if kind != REVOLUTE:
            continue
        for m, a, phase in zip(joint.orders, joint.amplitudes, joint.phases, strict=True):
            names = (f"te{k}c{int(m)}", f"te{k}s{int(m)}") if m in ORDERS else (f"ripple{k}c", f"ripple{k}s")
            values[names[0]], values[names[1]] = a * math.sin(phase), a * math.cos(phase)
        values[f"lm{k}"], values[f"take_up{k}"] = joint.lost_motion, joint.take_up
    return values


def simulated_errors(
    values: Mapping[str, float], joint_types: Sequence[str], gear_ratios: Sequence[float | None] = ()
) -> JointErrors:
    """The joint errors the simulator's parameters (simulated_names) give, the ripples at the joints'
    `gear_ratios`; a ScaraCpaError names a value that no transmission gives."""
    for name, value in values.items():
        limit = 1.0 if name.startswith("take_up") else MAX_ERROR_RAD
        if not (math.isfinite(value) and abs(value) <= limit) or (name.startswith("take_up") and value < 0):
            raise ScaraCpaError(f"parameter {name} is {value!r}: a joint error is a finite angle within "
                                f"{'0 and ' if name.startswith('take_up') else '+-'}{limit:g} rad")  # fmt: skip
    joints = []
    for k, kind in enumerate(joint_types, start=1):
        if kind != REVOLUTE:
            joints.append(JointError())
            continue
        terms: dict[float, list[float]] = {}
        for name, value in values.items():
            term = transmission_term(name)
            if term is not None and term[0] == k:
                terms.setdefault(term[2], [0.0, 0.0])["cs".index(term[1])] = value
        lost, take_up = values.get(f"lm{k}", 0.0), values.get(f"take_up{k}", 0.0)
        if lost and take_up <= 0.0:
            raise ScaraCpaError(f"parameter take_up{k} is {take_up!r}: lm{k} needs a travel that takes it up, > 0 rad")
        ripple = [values.get(f"ripple{k}c", 0.0), values.get(f"ripple{k}s", 0.0)]
        if any(ripple):
            ratio = gear_ratios[k - 1] if k <= len(gear_ratios) else None
            if ratio is None:
                raise ScaraCpaError(f"parameters ripple{k}c, ripple{k}s: joint {k} has no gear_ratio in the robot "
                                    "description, which the ripple's order is twice of")  # fmt: skip
            terms[ripple_order(ratio)] = ripple
        # Without lost motion the take-up travel is never used: the default keeps the error valid.
        joints.append(JointError.of_coefficients(terms, lost, take_up if take_up > 0 else JointError.take_up))
    return JointErrors(tuple(joints))


class OutputSide:
    """The output side of a robot's joints as their encoders' path goes on, stretch after stretch: each
    joint's lost motion carried from one stretch to the next."""

    def __init__(self, errors: JointErrors, q: np.ndarray) -> None:
        self.errors = errors
        self._last = np.asarray(q, dtype=float).copy()
        self._lag = np.zeros(len(self._last))

    def output(self, path: np.ndarray) -> np.ndarray:
        """(N, n) the output angles along the encoder values `path` (N, n), which follow the last ones given."""
        path = np.atleast_2d(np.asarray(path, dtype=float))
        lag, self._lag = self.errors.along(np.vstack([self._last, path]), self._lag)
        self._last = path[-1].copy()
        return self.errors.output(path, lag[1:])

"""The vector model: a serial robot as a chain of joint invariants (Chanal et al. 2021, sections 3-4)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from scara_cpa_ros.errors import ModelError

if TYPE_CHECKING:
    from scipy.spatial.transform import RigidTransform

REVOLUTE = "revolute"
PRISMATIC = "prismatic"
_JOINT_CODES = {"R": REVOLUTE, "P": PRISMATIC}
TAKE_UP_START_RAD = 2e-3
"""Where a fit starts a take-up travel: a harmonic drive's flexspline reversed against friction winds up over
1-3 mrad (sim.joint_errors.TAKE_UP_RAD)."""


def joint_types_from_code(code: str) -> tuple[str, ...]:
    """Joint types from a code such as "RR" (the paper's arm) or "RRPR" (a 4-axis SCARA)."""
    try:
        types = tuple(_JOINT_CODES[c] for c in code.upper())
    except KeyError:
        raise ModelError(f"joint code {code!r} has a letter other than R and P: write e.g. RR or RRPR") from None
    if not types or types[0] != REVOLUTE:
        raise ModelError(f"joint code {code!r} must start with R: joint 1 carries the base frame")
    return types


def joint_code(joint_types: Sequence[str]) -> str:
    """The inverse of joint_types_from_code."""
    return "".join("R" if kind == REVOLUTE else "P" for kind in joint_types)


def parameter_names(joint_types: Sequence[str]) -> tuple[str, ...]:
    """The model's parameters, joint by joint, then the target's offset along the last axis.

    A revolute joint k carries its axis direction (I_k, J_k: coordinates of z_k in the frame
    R'_{k-1}, absent for joint 1 whose axis is z of the base frame) and the polar position of
    the next element in its own plane (a_k, dtheta_k): 4 parameters, its joint invariant. A
    prismatic joint carries only its direction (I_k, J_k). The target point adds d_n, its
    offset along the last axis (the paper's d2).
    """
    names: list[str] = []
    for k, kind in enumerate(joint_types, start=1):
        if k > 1:
            names += [f"I{k}", f"J{k}"]
        if kind == REVOLUTE:
            names += [f"a{k}", f"dtheta{k}"]
    names.append(f"d{len(joint_types)}")
    return tuple(names)


def transmission_names(joint_types: Sequence[str], order: int) -> tuple[str, ...]:
    """The transmission-error coefficients of orders 1 to `order` of each revolute joint k: te{k}c{m} and
    te{k}s{m}, rad, so that the joint's output angle is q_k + sum over m of te{k}c{m} cos(m q_k) + te{k}s{m}
    sin(m q_k) (the encoder reads q_k, the motor's side; the target moves with the output's)."""
    return tuple(f"te{k}{part}{m}" for k, kind in enumerate(joint_types, start=1) if kind == REVOLUTE
                 for m in range(1, order + 1) for part in "cs")  # fmt: skip


def transmission_term(name: str) -> tuple[int, str, int] | None:
    """(joint, 'c' or 's', order) of a transmission-error coefficient's name; None for another name."""
    if not name.startswith("te"):
        return None
    for part in "cs":
        joint, found, order = name[2:].partition(part)
        if found and joint.isdigit() and order.isdigit() and int(order) > 0:
            return int(joint), part, int(order)
    return None


def lost_motion_names(joint_types: Sequence[str]) -> tuple[str, ...]:
    """The lost motion of each revolute joint k, lm{k}, rad: half the width of its hysteresis, so that the
    output angle is b past the encoder's after travel in the positive direction and b short of it after travel
    in the negative one (taken up within a fraction of a degree of a reversal); from an unknown direction,
    the mean of both."""
    return tuple(f"lm{k}" for k, kind in enumerate(joint_types, start=1) if kind == REVOLUTE)


def take_up_names(joint_types: Sequence[str]) -> tuple[str, ...]:
    """The take-up travel of each revolute joint k's lost motion, take_up{k}, rad: after a reversal, the lost
    motion goes from one side to the other as 1 - 2 exp(-s / take_up{k}) of lm{k} at a travel s since it (a
    Dahl-type hysteresis, the side before it taken up); where the travel is not known, at the side reached."""
    return tuple(f"take_up{k}" for k, kind in enumerate(joint_types, start=1) if kind == REVOLUTE)


_JOINT_ERROR_PREFIXES = ("take_up", "lm")


def joint_error_joint(name: str) -> int | None:
    """The joint of a joint error's parameter (a transmission-error coefficient, a lost motion, its take-up
    travel); None for a geometric parameter."""
    term = transmission_term(name)
    if term is not None:
        return term[0]
    for prefix in _JOINT_ERROR_PREFIXES:
        digits = name[len(prefix) :]
        if name.startswith(prefix) and digits.isdigit() and int(digits) > 0:
            return int(digits)
    return None


def is_joint_error_name(name: str) -> bool:
    return joint_error_joint(name) is not None


def parameter_unit(name: str) -> str:
    """SI unit of a model parameter: m for lengths, rad for angles (a joint error's terms too), 1 for
    direction cosines."""
    if name.startswith("dtheta") or is_joint_error_name(name):
        return "rad"
    if name[0] in "ad":
        return "m"
    return "1"


def axis_frame(I: float, J: float) -> np.ndarray:
    """Orientation of R_i in R'_{i-1} (paper eq. 8): columns x_i, y_i, z_i, with z_i = (I, J, K)."""
    K2 = 1.0 - I * I - J * J
    if K2 <= 0.0:
        raise ModelError(f"axis direction I={I:g}, J={J:g} is not a unit vector with K > 0")
    K = np.sqrt(K2)
    s = np.sqrt(J * J + K2)
    return np.array([[s, 0.0, I], [-I * J / s, K / s, J], [-I * K / s, -J / s, K]])


def rotation_z(theta: np.ndarray) -> np.ndarray:
    """Rotations about z by each angle of theta, shape (N, 3, 3)."""
    # scipy.spatial imported where it is used: imported with the module, it cost every node's start 0.3 s, the
    # nodes that never turn a frame (sequencer, recorder, player, tracker) too.
    from scipy.spatial.transform import Rotation

    return np.asarray(Rotation.from_euler("z", np.reshape(theta, (-1, 1))).as_matrix())


def stacked_product(R: np.ndarray, A: np.ndarray) -> np.ndarray:
    """R[n] @ A for each of the frames R (N, 3, 3): one product of (3N, 3) rows, a sixth of a stack's time."""
    return np.asarray((np.reshape(R, (-1, 3)) @ A).reshape(np.shape(R)))


def harmonics(angle: np.ndarray, order: int) -> np.ndarray:
    """(N, order) exp(i m angle) for m = 1 to `order`: cos and sin of each harmonic, from one exponential."""
    out = np.empty((len(angle), order), dtype=complex)
    out[:, 0].real, out[:, 0].imag = np.cos(angle), np.sin(angle)
    for m in range(1, order):
        out[:, m] = out[:, m - 1] * out[:, 0]
    return out


def turned_about_z(R: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """R @ rotation_z(theta) for frames R (N, 3, 3): x and y turn in their plane, z stays. Written out
    because it runs on every pose of every fit, at a fraction of a general rotation product's cost: each row's
    (x, y) pair, side by side in memory, read as x + iy, turns to (x + iy) exp(-i theta), one complex product
    (a third faster than four real ones)."""
    turned = np.empty((len(theta), 3, 3))
    turned[:, :, 2] = R[:, :, 2]
    turn = np.empty(len(theta), dtype=complex)
    turn.real, turn.imag = np.cos(theta), -np.sin(theta)
    xy = R[:, :, :2] if R.strides[2] == R.itemsize else np.ascontiguousarray(R[:, :, :2])
    np.multiply(xy.view(complex)[:, :, 0], turn[:, None], out=turned[:, :, :2].view(complex)[:, :, 0])
    return turned


@dataclass(frozen=True)
class ChainFrames:
    """Frames of every joint for N poses, in the robot base frame R1."""

    R_base_joint: list[np.ndarray]
    """Per joint, (N, 3, 3): orientation of the joint frame R_k before the joint moves."""
    p_base_joint: list[np.ndarray]
    """Per joint, (N, 3): origin O_k of R_k, where axis k crosses the previous joint's plane."""
    p_base_target: np.ndarray
    """(N, 3): the target point."""
    output: np.ndarray
    """(N, n): the joints' output values the frames are at (VectorModel.output_angles)."""
    x_base_link: list[np.ndarray]
    """Per joint k, (N, 3): the direction x_k once joint k has turned (a revolute joint's link, along a_k)."""
    waves: dict[int, np.ndarray]
    """Per joint with a transmission error, (N, orders): the harmonics of its encoder value (harmonics)."""


@dataclass(frozen=True)
class VectorModel:
    """A serial robot described by its joint invariants, and its base frame R1 in the tracker frame.

    The paper's 2R arm is joint_types ("revolute", "revolute"); a 4-axis SCARA is
    ("revolute", "revolute", "prismatic", "revolute"). Everything is SI: metres, radians.
    """

    joint_types: tuple[str, ...]
    parameters: Mapping[str, float]
    T_tracker_base: RigidTransform

    def __post_init__(self) -> None:
        expected = set(parameter_names(self.joint_types))
        errors = {n for n in self.parameters if is_joint_error_name(n)}
        given = set(self.parameters) - errors
        revolute = {k for k, kind in enumerate(self.joint_types, start=1) if kind == REVOLUTE}
        strange = sorted(n for n in errors if joint_error_joint(n) not in revolute)
        if strange:
            raise ModelError(f"joint errors {', '.join(strange)} are of no revolute joint")
        if expected != given:
            missing = ", ".join(sorted(expected - given)) or "none"
            extra = ", ".join(sorted(given - expected)) or "none"
            raise ModelError(
                f"parameters do not fit a {joint_code(self.joint_types)} robot: missing {missing}, unexpected {extra}"
            )
        for k, kind in enumerate(self.joint_types, start=1):
            if k > 1:
                axis_frame(self.parameters[f"I{k}"], self.parameters[f"J{k}"])
            if kind not in (REVOLUTE, PRISMATIC):
                raise ModelError(f"joint {k} has unknown type {kind!r}: use revolute or prismatic")

    @classmethod
    def zero(cls, joint_types: Sequence[str], T_tracker_base: RigidTransform | None = None) -> VectorModel:
        """A model with every parameter zero (a starting point for a construction)."""
        from scipy.spatial.transform import RigidTransform  # as rotation_z's

        return cls(
            tuple(joint_types),
            dict.fromkeys(parameter_names(joint_types), 0.0),
            T_tracker_base if T_tracker_base is not None else RigidTransform.identity(),
        )

    @property
    def n_joints(self) -> int:
        return len(self.joint_types)

    def with_parameters(self, **updates: float) -> VectorModel:
        """A copy with some parameters replaced."""
        unknown = set(updates) - set(self.parameters)
        if unknown:
            raise ModelError(f"unknown parameters {', '.join(sorted(unknown))}")
        return VectorModel(self.joint_types, {**self.parameters, **updates}, self.T_tracker_base)

    def with_joint_errors(self, order: int, lost_motion: bool, take_up: Sequence[int] = ()) -> VectorModel:
        """A copy whose revolute joints carry transmission-error coefficients of orders 1 to `order` and, if
        `lost_motion`, a lost motion, the joints `take_up` its take-up travel too (the values it has kept, the
        others 0; a take-up travel TAKE_UP_START_RAD), and no other joint error."""
        geometry = {n: v for n, v in self.parameters.items() if not is_joint_error_name(n)}
        names = (*transmission_names(self.joint_types, order), *(lost_motion_names(self.joint_types) if lost_motion
                                                                  else ()))  # fmt: skip
        terms = {n: float(self.parameters.get(n, 0.0)) for n in names}
        if lost_motion:
            terms |= {f"take_up{k}": float(self.parameters.get(f"take_up{k}", TAKE_UP_START_RAD)) for k in take_up}
        return VectorModel(self.joint_types, {**geometry, **terms}, self.T_tracker_base)

    @property
    def lost_motion(self) -> np.ndarray:
        """(n,) each joint's lost motion (0 where the model has none), rad."""
        return np.array([float(self.parameters.get(f"lm{k}", 0.0)) for k in range(1, self.n_joints + 1)])

    @property
    def take_up(self) -> np.ndarray:
        """(n,) each joint's take-up travel (0 where the model has none: a step at the reversal), rad."""
        return np.array([abs(float(self.parameters.get(f"take_up{k}", 0.0))) for k in range(1, self.n_joints + 1)])

    def taken_up(self, travel: np.ndarray | None) -> np.ndarray:
        """The share of each joint's lost motion on the side of its travel after the travels `travel` (N, n)
        since its last reversal (rad; NaN not known: 1), 1 - 2 exp(-s / take_up) (1 where it has none)."""
        w = self.take_up
        if travel is None or not w.any():
            return np.ones_like(w)
        s = np.asarray(travel, dtype=float)
        share = np.ones(np.broadcast_shapes(s.shape, w.shape))
        known = np.isfinite(s) & (w > 0)  # a stream's readings: none, and no exponential of them
        share[known] = 1.0 - 2.0 * np.exp(-s[known] / np.broadcast_to(w, share.shape)[known])
        return share

    def lost_motion_state(self, direction: np.ndarray, travel: np.ndarray | None = None) -> np.ndarray:
        """Each joint's lost motion where it comes in `direction` (each joint's sign: +1, -1, or 0 unknown: the
        mean of both, 0) after the travels `travel` since its last reversal (taken_up)."""
        return np.asarray(np.sign(direction) * self.lost_motion * self.taken_up(travel))

    def approached(self, q: np.ndarray, direction: np.ndarray, travel: np.ndarray | None = None) -> np.ndarray:
        """The joint values the model's chain takes for encoder values q reached travelling in `direction`
        (lost_motion_state)."""
        return np.asarray(self._joints(q) + self.lost_motion_state(direction, travel))

    def commanded(self, q: np.ndarray, direction: np.ndarray, travel: np.ndarray | None = None) -> np.ndarray:
        """The encoder values that put the chain at q when each joint comes in `direction` (the inverse of
        approached: its lost motion that way taken off; none where the direction is unknown)."""
        return np.asarray(self._joints(q) - self.lost_motion_state(direction, travel))

    def with_base(self, T_tracker_base: RigidTransform) -> VectorModel:
        """A copy with another base frame."""
        return VectorModel(self.joint_types, dict(self.parameters), T_tracker_base)

    def _joints(self, q: np.ndarray) -> np.ndarray:
        q = np.atleast_2d(np.asarray(q, dtype=float))
        if q.shape[1] != self.n_joints:
            raise ModelError(f"joint values have {q.shape[1]} columns, the model has {self.n_joints} joints")
        return q

    @property
    def transmission(self) -> tuple[tuple[int, str, int, float], ...]:
        """Each transmission-error coefficient: (joint, 'c' or 's', order, value, rad)."""
        terms = ((transmission_term(n), v) for n, v in self.parameters.items())
        return tuple((*t, float(v)) for t, v in terms if t is not None)

    def output_angles(self, q: np.ndarray) -> np.ndarray:
        """(N, n) the joints' output values at the encoder values q: each revolute joint's transmission error
        added (the same q where the model has none)."""
        return self._output(q)[0]

    def _output(self, q: np.ndarray) -> tuple[np.ndarray, dict[int, np.ndarray]]:
        """The output values, and the harmonics of each joint with a transmission error."""
        q = self._joints(q)
        terms = self.transmission
        if not terms:
            return q, {}
        out = q.copy()
        waves = {}
        for joint in sorted({t[0] for t in terms}):
            of_joint = [t for t in terms if t[0] == joint]
            waves[joint] = harmonics(q[:, joint - 1], max(t[2] for t in of_joint))
            for _, part, order, value in of_joint:
                wave = waves[joint][:, order - 1]
                out[:, joint - 1] += value * (wave.real if part == "c" else wave.imag)
        return out, waves

    def frames(self, q: np.ndarray) -> ChainFrames:
        """Joint frames and target for joint values q, shape (N, n_joints), in the base frame (the joints' output
        values: the transmission error added to the encoders')."""
        q, waves = self._output(q)
        P = self.parameters
        R = np.broadcast_to(np.eye(3), (q.shape[0], 3, 3))
        p = np.broadcast_to(np.zeros(3), (q.shape[0], 3))  # O1, the origin: no memory per pose
        R_joint, p_joint, x_link = [], [], []
        for k, kind in enumerate(self.joint_types, start=1):
            if k > 1:
                R = stacked_product(R, axis_frame(P[f"I{k}"], P[f"J{k}"]))
            R_joint.append(R)
            p_joint.append(p)
            if kind == REVOLUTE:
                R = turned_about_z(R, q[:, k - 1] + P[f"dtheta{k}"])
                x_link.append(R[:, :, 0])
                p = p + P[f"a{k}"] * R[:, :, 0]
            else:
                x_link.append(R[:, :, 0])
                p = p + q[:, k - 1 : k] * R[:, :, 2]
        p_target = p + P[f"d{self.n_joints}"] * R[:, :, 2]
        return ChainFrames(R_joint, p_joint, p_target, q, x_link, waves)

    def target_in_base(self, q: np.ndarray) -> np.ndarray:
        """The target point O_{n+1} in the base frame R1 for each pose (paper eq. 12)."""
        return self.frames(q).p_base_target

    def target_in_tracker(self, q: np.ndarray) -> np.ndarray:
        """The tracker reading the model predicts for each pose: T_tracker_base applied to eq. 12."""
        return np.asarray(self.T_tracker_base.apply(self.target_in_base(q)))

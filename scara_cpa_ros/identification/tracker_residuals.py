"""Predicted minus measured tracker points of a vector model, and their analytic Jacobian, at the values of the
parameters an adjustment frees."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy.spatial.transform import RigidTransform, Rotation

from scara_cpa_ros.data.points import PointSet, travel_directions
from scara_cpa_ros.errors import ModelError
from scara_cpa_ros.model.jacobian import joint_columns, rotated_point_columns, target_columns
from scara_cpa_ros.model.vector_model import ChainFrames, VectorModel, joint_error_joint

BASE_COMPONENTS = ("base_rx", "base_ry", "base_rz", "base_tx", "base_ty", "base_tz")
"""Small rotation (rad) about, and translation (m) along, the base frame's own axes x1, y1, z1."""

TIME_OFFSET = "time_offset"
"""The tracker's clock minus the robot's, s: a reading stamped t was taken at the joints' q(t - offset).
Fitted for points measured while the robot moved (PointSet.dq)."""


def perturbed_model(model: VectorModel, names: list[str], x: np.ndarray) -> VectorModel:
    """The model at x: the free parameters' values, its base frame turned and shifted by the base components'."""
    values = dict(model.parameters)
    values.update({name: float(value) for name, value in zip(names, x, strict=True) if name in model.parameters})
    delta = _base_delta(names, x)
    turn = RigidTransform.from_components(delta[3:], Rotation.from_rotvec(delta[:3]))
    return VectorModel(model.joint_types, values, model.T_tracker_base * turn)


def start_values(model: VectorModel, names: list[str], time_offset_s: float) -> np.ndarray:
    """x at the model: the free parameters' values, 0 for the base components, the time offset given."""
    start = {**dict.fromkeys(BASE_COMPONENTS, 0.0), TIME_OFFSET: time_offset_s, **model.parameters}
    return np.array([start[n] for n in names])


def _base_delta(names: list[str], x: np.ndarray) -> np.ndarray:
    delta = np.zeros(6)
    for name, value in zip(names, x, strict=True):
        if name in BASE_COMPONENTS:
            delta[BASE_COMPONENTS.index(name)] = value
    return delta


class TrackerResiduals:
    """Predicted minus measured tracker points (3N,), and their Jacobian (3N, free), at x: the values of
    the free `names` (a base component as a turn or shift of the model's base frame, 0 at the model; the
    time offset as the joint values' shift back along their speeds `dq`, q - dq offset).

    The Jacobian comes from the chain's analytic one (model.jacobian.target_columns): a model parameter
    moves the base-frame target, turned into the tracker frame; a base component turns or shifts it in
    the base frame before T_tracker_base. It is written into the same array at each call (copy it to
    keep it), column-major. The chain's frames at the last x are kept, and the joints' columns once computed:
    the solver asks for the residuals and the Jacobian at the same x, and the held joints' rest errors for the
    joints' columns (SharedErrors).
    """

    def __init__(self, model: VectorModel, names: list[str], q: np.ndarray, p_tracker: np.ndarray | None = None,
                 dq: np.ndarray | None = None, time_offset_s: float = 0.0,
                 direction: np.ndarray | None = None, travel: np.ndarray | None = None):  # fmt: skip
        self.model, self.names, self.q = model, names, np.atleast_2d(q)
        self.p_tracker, self.dq, self.time_offset_s = p_tracker, dq, time_offset_s
        self.direction = direction if direction is not None or dq is None else travel_directions(dq)
        """(N, n) each joint's direction of travel to its value (model.approached), or None: all unknown."""
        self.travel = travel
        """(N, n) each joint's travel since its last reversal (model.taken_up), or None: all taken up."""
        if TIME_OFFSET in names and dq is None:
            raise ModelError("the time offset is fitted only for points with joint speeds (a continuous campaign)")
        self._R_tracker_base = model.T_tracker_base.rotation.as_matrix()
        self._last: _AtX | None = None
        self._buffer: np.ndarray | None = None

    @classmethod
    def of_points(cls, model: VectorModel, names: list[str], points: PointSet, time_offset_s: float = 0.0
                  ) -> TrackerResiduals:  # fmt: skip
        """The residuals of `points`, each joint on the side of its lost motion its travel or approach gives."""
        return cls(model, names, points.q, points.p_tracker, points.dq, time_offset_s, points.directions, points.travel)

    def start(self) -> np.ndarray:
        """x at the model: its parameters' values, 0 for the base components."""
        return start_values(self.model, self.names, self.time_offset_s)

    def _joints(self, x: np.ndarray, model: VectorModel) -> np.ndarray:
        """The joint values at each reading's instant (shifted back by the time offset when it is free), as the
        chain takes them: each moving joint's lost motion in its direction of travel."""
        q = self.q
        if TIME_OFFSET in self.names:
            assert self.dq is not None
            q = q - self.dq * x[self.names.index(TIME_OFFSET)]
        if self.direction is not None and model.lost_motion.any():
            q = model.approached(q, self.direction, self.travel)
        return np.asarray(q)

    def _at(self, x: np.ndarray) -> _AtX:
        key = np.asarray(x, dtype=float).tobytes()
        if self._last is None or self._last.key != key:
            self._last = None  # the old frames go before the new ones come (at 10^6 poses, 150 MB)
            perturbed = perturbed_model(self.model, self.names, x)
            q = self._joints(x, perturbed)
            self._last = _AtX(key, perturbed, q, perturbed.frames(q))
        return self._last

    def residuals(self, x: np.ndarray) -> np.ndarray:
        at = self._at(x)
        return np.asarray(at.model.T_tracker_base.apply(at.chain.p_base_target) - self.p_tracker).ravel()

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        at = self._at(x)
        perturbed, chain = at.model, at.chain
        delta = _base_delta(self.names, x)
        R_tracker_base = self._R_tracker_base
        R_turned = R_tracker_base @ Rotation.from_rotvec(delta[:3]).as_matrix()
        # One buffer, written again at each call, a column's values after each other: J is its transpose's view.
        if self._buffer is None:
            self._buffer = np.empty((len(self.names), len(self.q), 3))
        out = self._buffer
        turns = rotated_point_columns(delta[:3], chain.p_base_target)
        for component, turn in zip(BASE_COMPONENTS[:3], turns, strict=True):
            if component in self.names:
                np.matmul(turn, R_tracker_base.T, out=out[self.names.index(component)])
        for column, name in enumerate(self.names):
            if name in BASE_COMPONENTS[3:]:
                out[column] = R_tracker_base[:, BASE_COMPONENTS.index(name) - 3]
        chain_columns = {name: column for column, name in enumerate(self.names) if name in self.model.parameters}
        q, joints = at.q, at.joint_columns
        for name, derivative in target_columns(perturbed, q, chain, joints):
            if name in chain_columns:
                np.matmul(derivative, R_turned.T, out=out[chain_columns[name]])
        lost = [(column, name) for column, name in enumerate(self.names) if joint_error_joint(name) and
                name.startswith(("lm", "take_up"))]  # fmt: skip
        if TIME_OFFSET in self.names or lost:
            for column, name in lost:  # the joint turned by it in its direction of travel (none at rest)
                k = (joint_error_joint(name) or 0) - 1
                direction = np.zeros(len(q)) if self.direction is None else np.sign(self.direction[:, k])
                turn = direction * self._lost_motion_derivative(perturbed, name, k)
                np.matmul(turn[:, None] * joints[:, :, k], R_turned.T, out=out[column])
            if TIME_OFFSET in self.names:
                assert self.dq is not None
                along = np.einsum("nij,nj->ni", joints, self.dq)
                np.matmul(-along, R_turned.T, out=out[self.names.index(TIME_OFFSET)])
        return out.reshape(len(self.names), 3 * len(self.q)).T

    def _lost_motion_derivative(self, model: VectorModel, name: str, k: int) -> np.ndarray:
        """(N,) joint k's lost motion on its side (model.taken_up): its derivative with respect to lm<k> or
        take_up<k>."""
        w = model.take_up[k]
        s = np.full(len(self.q), np.inf) if self.travel is None or w <= 0 else self.travel[:, k]
        known = np.isfinite(s)
        decay = np.exp(-np.where(known, s, 0.0) / (w or 1.0)) * known
        if name.startswith("lm"):
            return np.asarray(1.0 - 2.0 * decay)
        sign = 1.0 if model.parameters[name] >= 0 else -1.0  # the model takes the travel's magnitude
        return np.asarray(-2.0 * model.lost_motion[k] * decay * np.where(known, s, 0.0) / (w or 1.0) ** 2 * sign)

    def joint_columns(self, x: np.ndarray) -> np.ndarray:
        """(N, 3, n) the predicted targets' derivatives (tracker frame) with respect to each joint's value, at x."""
        at = self._at(x)
        R_tracker_base = at.model.T_tracker_base.rotation.as_matrix()
        # One product of (Nn, 3) rows by the frame (a quarter of einsum's time), seen back as (N, 3, n).
        return np.asarray(np.tensordot(at.joint_columns, R_tracker_base, axes=([1], [1])).transpose(0, 2, 1))


@dataclass(frozen=True)
class _AtX:
    """What a TrackerResiduals computed at one x (`key`, its bytes): the model there, the joint values the chain
    takes, its frames, and the joints' columns (base frame) once asked for."""

    key: bytes
    model: VectorModel
    q: np.ndarray
    chain: ChainFrames

    @cached_property
    def joint_columns(self) -> np.ndarray:
        return joint_columns(self.model, self.q, self.chain)


def whitening_of(covariance: np.ndarray) -> np.ndarray:
    """(N, 3, 3) the inverse of each covariance's Cholesky factor: a reading's residual times it has the
    identity for its covariance."""
    return np.asarray(np.linalg.inv(np.linalg.cholesky(covariance)))

"""Campaign plans: the stopped poses of each single-joint sweep, in order, repeats included."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE


@dataclass(frozen=True)
class Plan:
    """Poses to stop at and measure: sweep labels (the joint that moves) and joint values, SI.

    A pose listed twice in a row is measured twice, the target being re-seated between the two
    (as in the paper's Appendix A).
    """

    joint_types: tuple[str, ...]
    sweep: np.ndarray
    """(N,) int."""
    q: np.ndarray
    """(N, n_joints): rad for revolute joints, m for prismatic ones."""

    def __len__(self) -> int:
        return len(self.sweep)

    @property
    def repeated(self) -> np.ndarray:
        """(N,) whether a pose repeats the one before it (its target was re-seated)."""
        same = np.all(self.q[1:] == self.q[:-1], axis=1) & (self.sweep[1:] == self.sweep[:-1])
        return np.concatenate([[False], same])


def sweep_plan(
    joint_types: tuple[str, ...],
    home: np.ndarray,
    sweeps: dict[int, np.ndarray],
    repeats: dict[int, np.ndarray] | None = None,
) -> Plan:
    """A plan that moves each joint k alone through sweeps[k] (SI), the others at home.

    repeats[k] lists the values of joint k measured a second time.
    """
    labels, poses = [], []
    repeats = repeats or {}
    for joint, values in sorted(sweeps.items()):
        for value in values:
            pose = np.array(home, dtype=float)
            pose[joint - 1] = value
            count = 2 if np.any(np.isclose(repeats.get(joint, []), value, rtol=0, atol=1e-12)) else 1
            labels += [joint] * count
            poses += [pose] * count
    return Plan(tuple(joint_types), np.array(labels), np.array(poses))


def _degrees(start: float, stop: float, step: float, skip: tuple[float, ...] = ()) -> np.ndarray:
    values = np.arange(start, stop + step / 2, step)
    return np.deg2rad([v for v in values if not any(np.isclose(v, s) for s in skip)])


def paper_plan() -> Plan:
    """The paper's Appendix A poses: joint 1 from -15 to 90 deg by 5 at q2 = -30 deg, joint 2 from
    -100 to 30 deg by 5 at q1 = 50 deg (its -30 deg pose is joint 1's), and the eight poses that
    Appendix A lists twice (its text says seven)."""
    home_sweep1 = np.deg2rad([0.0, -30.0])
    plan1 = sweep_plan((REVOLUTE, REVOLUTE), home_sweep1, {1: _degrees(-15, 90, 5)}, {1: np.deg2rad([-10, 0, 20, 65])})
    plan2 = sweep_plan(
        (REVOLUTE, REVOLUTE),
        np.deg2rad([50.0, 0.0]),
        {2: _degrees(-100, 30, 5, skip=(-30,))},
        {2: np.deg2rad([-75, -50, -20, 5])},
    )
    return Plan(plan1.joint_types, np.concatenate([plan1.sweep, plan2.sweep]), np.vstack([plan1.q, plan2.q]))


def four_axis_plan() -> Plan:
    """A 4-axis SCARA (R-R-P-R) campaign: the paper's two sweeps, then the quill and the tool roll."""
    types = (REVOLUTE, REVOLUTE, PRISMATIC, REVOLUTE)
    home = np.array([np.deg2rad(50.0), np.deg2rad(-30.0), 0.05, 0.0])
    sweeps = {
        1: _degrees(-15, 90, 5),
        2: _degrees(-100, 30, 5),
        3: np.arange(0.0, 0.1501, 0.01),
        4: _degrees(-170, 170, 10),
    }
    return sweep_plan(types, home, sweeps)

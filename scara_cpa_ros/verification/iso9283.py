"""ISO 9283 pose characteristics of one commanded position: accuracy AP, repeatability RP, and from a
continuous record of the approach, position overshoot and stabilisation time."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PoseCharacteristics:
    ap_m: float
    """Pose accuracy: distance from the commanded position to the barycentre of the attained ones."""
    rp_m: float
    """Pose repeatability: mean distance of the attained positions to their barycentre plus 3 std."""
    barycentre: np.ndarray
    """(3,) the barycentre of the attained positions."""
    cycles: int


def pose_repeatability(attained: np.ndarray) -> np.ndarray:
    """RP (ISO 9283, 7.2.2) of each set of attained positions (..., n, d): the mean distance to their barycentre
    plus 3 times its std (n - 1)."""
    distances = np.linalg.norm(attained - attained.mean(axis=-2, keepdims=True), axis=-1)
    return np.asarray(distances.mean(axis=-1) + 3 * distances.std(axis=-1, ddof=1))


def pose_characteristics(commanded: np.ndarray, attained: np.ndarray) -> PoseCharacteristics:
    """AP and RP (ISO 9283, 7.2.1 and 7.2.2) of `attained` (n, d) positions for one `commanded` (d,);
    d is 3, or 2 for a robot whose joints cannot change the height (AP and RP in its plane)."""
    attained = np.atleast_2d(np.asarray(attained, dtype=float))
    if len(attained) < 2:
        raise ValueError("pose repeatability needs at least two cycles")
    barycentre = attained.mean(axis=0)
    ap = float(np.linalg.norm(barycentre - np.asarray(commanded, dtype=float)))
    return PoseCharacteristics(ap, float(pose_repeatability(attained)), barycentre, len(attained))


@dataclass(frozen=True)
class Stabilisation:
    overshoot_m: float
    """Largest distance of the approach from where it settled, once it first entered the band."""
    time_s: float
    """From the first entry into the band to the last entry, after which it stays in it."""


def stabilisation(t: np.ndarray, p: np.ndarray, rest: np.ndarray, band_m: float) -> Stabilisation:
    """Position overshoot and stabilisation time (ISO 9283, 7.5 and 7.6) of an approach recorded as
    times t (n,) and positions p (n, d), about the position `rest` it settled at, for a band of radius
    band_m about it (the standard leaves the band to the manufacturer; the robot's RP serves)."""
    distance = np.linalg.norm(np.atleast_2d(p) - rest, axis=1)
    inside = distance <= band_m
    if not inside.any() or not inside[-1]:
        raise ValueError("the approach does not end inside the band: record longer, or widen the band")
    first = int(np.argmax(inside))
    last_outside = np.flatnonzero(~inside[first:])
    settled = first + (int(last_outside[-1]) + 1 if len(last_outside) else 0)
    overshoot = float(distance[first:].max())
    return Stabilisation(overshoot, float(t[settled] - t[first]))

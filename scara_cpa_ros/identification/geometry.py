"""Least-squares geometric features of measured points: plane, circle and line (CPA's building blocks)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Plane:
    point: np.ndarray
    """(3,) centroid of the points, a point of the plane."""
    normal: np.ndarray
    """(3,) unit normal."""
    distances: np.ndarray
    """(N,) signed distance of each point to the plane."""

    @property
    def flatness(self) -> float:
        """Width of the band about the plane that holds every point (max - min distance)."""
        return float(np.ptp(self.distances))

    def flipped(self) -> Plane:
        return Plane(self.point, -self.normal, -self.distances)


@dataclass(frozen=True)
class Circle:
    centre: np.ndarray
    """(3,) centre, in the plane."""
    normal: np.ndarray
    """(3,) unit normal of the circle's plane."""
    radius: float
    u: np.ndarray
    """(3,) in-plane unit vector; (u, normal x u, normal) is right-handed."""
    radial_deviations: np.ndarray
    """(N,) distance of each projected point to the centre minus the radius."""
    azimuths: np.ndarray
    """(N,) angle of each projected point about the normal, from u, in (-pi, pi]."""

    @property
    def roundness(self) -> float:
        """Width of the ring about the circle that holds every projected point."""
        return float(np.ptp(self.radial_deviations))

    def flipped(self) -> Circle:
        """The same circle about the opposite normal, as circle_fit gives it with the plane flipped: its in-plane
        basis's u reversed (v stays), so that each azimuth a becomes pi - a."""
        azimuths = np.pi - self.azimuths
        azimuths[azimuths > np.pi] -= 2 * np.pi
        return Circle(self.centre, -self.normal, self.radius, -self.u, self.radial_deviations, azimuths)


@dataclass(frozen=True)
class Line:
    point: np.ndarray
    """(3,) centroid, a point of the line."""
    direction: np.ndarray
    """(3,) unit direction."""
    positions: np.ndarray
    """(N,) coordinate of each point along the direction, from the centroid."""
    deviations: np.ndarray
    """(N,) distance of each point to the line."""

    @property
    def straightness(self) -> float:
        """Largest distance of a point to the line."""
        return float(np.max(self.deviations))


def _principal_axes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    centroid = points.mean(axis=0)
    _, singular_values, vt = np.linalg.svd(points - centroid, full_matrices=False)
    return centroid, singular_values, vt


def plane_fit(points: np.ndarray) -> Plane:
    """Least-squares plane (total least squares: smallest principal axis as its normal)."""
    centroid, _, vt = _principal_axes(points)
    normal = vt[2]
    return Plane(centroid, normal, (points - centroid) @ normal)


def line_fit(points: np.ndarray) -> Line:
    """Least-squares line (largest principal axis)."""
    centroid, _, vt = _principal_axes(points)
    direction = vt[0]
    offsets = points - centroid
    positions = offsets @ direction
    deviations = np.linalg.norm(offsets - np.outer(positions, direction), axis=1)
    return Line(centroid, direction, positions, deviations)


def _in_plane_basis(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.eye(3)[np.argmin(np.abs(normal))]
    u = np.cross(helper, normal)
    u /= np.linalg.norm(u)
    return u, np.cross(normal, u)


def circle_fit(points: np.ndarray, plane: Plane) -> Circle:
    """Geometric least-squares circle of the points projected on the plane.

    Minimises the sum of squared radial distances, started from the algebraic (Kasa) circle.
    """
    u, v = _in_plane_basis(plane.normal)
    offsets = points - plane.point
    xy = np.column_stack([offsets @ u, offsets @ v])
    # Kasa: x^2 + y^2 = 2 cx x + 2 cy y + c, linear in (cx, cy, c).
    design = np.column_stack([2 * xy, np.ones(len(xy))])
    (cx, cy, c), *_ = np.linalg.lstsq(design, (xy**2).sum(axis=1), rcond=None)
    start = np.array([cx, cy, np.sqrt(max(c + cx * cx + cy * cy, 0.0))])

    def radial(params: np.ndarray) -> np.ndarray:
        return np.asarray(np.hypot(xy[:, 0] - params[0], xy[:, 1] - params[1]) - params[2])

    def jacobian(params: np.ndarray) -> np.ndarray:
        dx, dy = xy[:, 0] - params[0], xy[:, 1] - params[1]
        dist = np.hypot(dx, dy)
        return np.column_stack([-dx / dist, -dy / dist, -np.ones(len(xy))])

    from scipy.optimize import least_squares  # as adjustment.adjust's

    fit = least_squares(radial, start, jac=jacobian, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
    cx, cy, radius = fit.x
    centre = plane.point + cx * u + cy * v
    azimuths = np.arctan2(xy[:, 1] - cy, xy[:, 0] - cx)
    return Circle(centre, plane.normal, float(radius), u, fit.fun, azimuths)

"""The calibration document (msg_docs/calibration_file.md): one typed structure and its encoder (its decoder:
calibration_decoder)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.identify import Identification
from scara_cpa_ros.identification.monte_carlo import MonteCarlo, TrackerMpe
from scara_cpa_ros.identification.plausibility import plausibility_warnings
from scara_cpa_ros.identification.quarantine import Quarantined
from scara_cpa_ros.identification.residuals import ErrorFigures, JointForm
from scara_cpa_ros.identification.tracker_residuals import BASE_COMPONENTS
from scara_cpa_ros.identification.uncertainty import ParameterCovariance, component_unit
from scara_cpa_ros.model.vector_model import (
    VectorModel,
    parameter_unit,
)

FORMAT = "scara_cpa_ros/calibration"
FORMAT_VERSION = 3
"""The latest: the identification method is `method` (`model` until version 2). Since version 2 a calibration
may carry each revolute joint's errors beyond geometry among its parameters (transmission error `te<k>c<m>`,
`te<k>s<m>`; lost motion `lm<k>`)."""
READABLE_VERSIONS = (1, 2, 3)
MONTE_CARLO_CONFIDENCE = 0.95
"""The share of a coordinate's errors the tracker's MPE bounds (its std is the MPE / 1.96)."""


@dataclass(frozen=True)
class QuarantinedPoint:
    """A point set aside before the fit, named by its CSV line or by its reading's stamp."""

    line: int | None
    stamp_ns: int | None
    sweep: int
    residual_m: float | None
    """Its distance to the vector model fitted with it; None when a sweep check named it."""
    reason: str

    @classmethod
    def of(cls, quarantined: Quarantined, stamps: Sequence[int] | None = None) -> QuarantinedPoint:
        """A point the robust fit quarantined, named by its CSV line, or by its stamp where the points are
        tied readings (stamps[row - 1])."""
        stamp = None if stamps is None else stamps[quarantined.row - 1]
        line = quarantined.row if stamps is None else None
        return cls(line, stamp, quarantined.sweep, quarantined.residual_m, quarantined.reason)

    @property
    def where(self) -> str:
        return f"line {self.line}" if self.line is not None else f"the point stamped {self.stamp_ns} ns"


@dataclass(frozen=True)
class MonteCarloRecord:
    """What `identify --monte-carlo` found, with the noise model and seed it used."""

    result: MonteCarlo
    noise: TrackerMpe
    seed: int


@dataclass(frozen=True)
class TimeOffset:
    """A continuous campaign's clock offset: the tracker's clock minus the robot's, s."""

    value_s: float
    std_s: float | None
    """None where the method gives none (cpa, dh1, dh2 take it from the sweeps' phases)."""


TIME_UNITS = {"s": 1.0, "ms": 1e-3}


@dataclass(frozen=True)
class FitFigures:
    points: int
    sigma_m: float | None
    """A-posteriori std of one coordinate."""
    condition_number: float | None


@dataclass(frozen=True)
class CalibrationDocument:
    """An identified model with its uncertainty and figures, SI: what a calibration file holds."""

    method: str
    """vector, cpa, dh1 or dh2."""
    model: VectorModel
    std: Mapping[str, float | None]
    """Per model parameter and base component (BASE_COMPONENTS): its std; 0 where fixed, None where none."""
    covariance: ParameterCovariance | None
    overall: ErrorFigures | None
    """Residuals of every point; None in a document that does not give them."""
    per_sweep: Mapping[int, ErrorFigures]
    forms: Mapping[int, JointForm]
    fit: FitFigures | None
    notes: tuple[str, ...]
    source: str
    quarantined: tuple[QuarantinedPoint, ...]
    warnings: tuple[str, ...]
    monte_carlo: MonteCarloRecord | None = None
    time_offset: TimeOffset | None = None
    """For a continuous campaign's calibration; None (the field absent) for a stopped robot's."""
    campaign_id: str | None = None
    """The campaign the points are of (its plan's campaign_id), live or from its bag; None (the field absent)
    for a points file's: what `registry add --bag` checks the bag against."""

    @classmethod
    def of(
        cls,
        identification: Identification,
        source: str,
        quarantined: Sequence[QuarantinedPoint] = (),
        notes: Sequence[str] = (),
        campaign_id: str | None = None,
    ) -> CalibrationDocument:
        """The document of an identification; `notes` say what was done to the input before (e.g. repeated
        lines merged) and come first among its warnings, then the identification's plausibility warnings."""
        residuals = identification.residuals
        offset = identification.time_offset_s
        return cls(
            identification.method,
            identification.model,
            dict(identification.std),
            identification.covariance,
            residuals.overall,
            dict(residuals.per_sweep),
            dict(identification.forms),
            FitFigures(residuals.overall.count, identification.sigma_m, identification.condition_number),
            tuple(identification.notes),
            source,
            tuple(quarantined),
            (*notes, *plausibility_warnings(identification)),
            time_offset=None if offset is None else TimeOffset(offset, identification.time_offset_std_s),
            campaign_id=campaign_id,
        )

    def with_monte_carlo(self, record: MonteCarloRecord) -> CalibrationDocument:
        return dataclasses.replace(self, monte_carlo=record)

    @property
    def points(self) -> int | None:
        """The points the fit used, when the document says."""
        return None if self.fit is None else self.fit.points

    # --- the encoder ----------------------------------------------------------------------
    def encode(self) -> dict[str, Any]:
        """The document as YAML or JSON holds it: every length in m, every angle in rad."""
        model, std = self.model, self.std
        document: dict[str, Any] = {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "method": self.method,
            "joint_types": list(model.joint_types),
            "frames": {"tracker": TRACKER_FRAME, "base": BASE_FRAME},
            "parameters": {
                name: {"value": value, "unit": parameter_unit(name), "std": std.get(name)}
                for name, value in model.parameters.items()
            },
            "base_in_tracker": model.T_tracker_base.as_matrix().tolist(),
            "base_in_tracker_std": {
                "rotation_rad": [std.get(name) for name in BASE_COMPONENTS[:3]],
                "translation_m": [std.get(name) for name in BASE_COMPONENTS[3:]],
            },
            "covariance": None if self.covariance is None else _encode_covariance(self.covariance),
            "residuals": {
                "overall": None if self.overall is None else _encode_figures(self.overall),
                "per_sweep": {str(k): _encode_figures(v) for k, v in self.per_sweep.items()},
            },
            "joints": {
                str(joint): {
                    "flatness": form.flatness_m,
                    "roundness": form.roundness_m,
                    "straightness": form.straightness_m,
                }
                for joint, form in self.forms.items()
            },
            "fit": None
            if self.fit is None
            else {"points": self.fit.points, "sigma": self.fit.sigma_m, "condition_number": self.fit.condition_number},
            "notes": list(self.notes),
            "source": self.source,
            "quarantined": [_encode_quarantined(q) for q in self.quarantined],
            "warnings": list(self.warnings),
        }
        if self.monte_carlo is not None:
            document["monte_carlo"] = _encode_monte_carlo(self.monte_carlo)
        if self.time_offset is not None:
            document["time_offset"] = {"value": self.time_offset.value_s, "std": self.time_offset.std_s, "unit": "s"}
        if self.campaign_id is not None:
            document["campaign_id"] = self.campaign_id
        return document


def _encode_figures(figures: ErrorFigures) -> dict[str, float | int]:
    return {"mean": figures.mean_m, "max": figures.max_m, "rms": figures.rms_m, "count": figures.count}


def _encode_covariance(covariance: ParameterCovariance) -> dict[str, Any]:
    return {
        "names": list(covariance.names),
        "units": [component_unit(name) for name in covariance.names],
        "matrix": covariance.matrix.tolist(),
    }


def _encode_quarantined(point: QuarantinedPoint) -> dict[str, Any]:
    where = {"line": point.line} if point.line is not None else {"stamp_ns": point.stamp_ns}
    return {**where, "sweep": point.sweep, "residual_m": point.residual_m, "reason": point.reason}


def _encode_monte_carlo(record: MonteCarloRecord) -> dict[str, Any]:
    result, noise = record.result, record.noise
    return {
        "runs": result.runs,
        "seed": record.seed,
        "noise": {"mpe_m": noise.constant_m, "mpe_per_m": noise.per_m, "confidence": MONTE_CARLO_CONFIDENCE},
        "std": {
            name: {"monte_carlo": result.monte_carlo_std[name], "linearised": result.linearised_std[name]}
            for name in result.names
        },
    }

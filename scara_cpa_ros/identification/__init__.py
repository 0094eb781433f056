"""Identification of the vector model: sweep fits, CPA, least-squares adjustment, DH baselines, the
calibration document."""

from scara_cpa_ros.identification.adjustment import Adjustment, adjust, express_in_gauge_of
from scara_cpa_ros.identification.calibration_decoder import decode_calibration
from scara_cpa_ros.identification.calibration_document import CalibrationDocument, QuarantinedPoint
from scara_cpa_ros.identification.calibration_file import read_calibration, read_calibration_document, write_calibration
from scara_cpa_ros.identification.cpa import CpaResult, cpa
from scara_cpa_ros.identification.geometry import Circle, Line, Plane, circle_fit, line_fit, plane_fit
from scara_cpa_ros.identification.identify import METHODS, Identification, identify
from scara_cpa_ros.identification.outliers import Outlier, largest_outlier
from scara_cpa_ros.identification.quarantine import Quarantined, RobustFit, identify_robustly
from scara_cpa_ros.identification.residuals import Residuals, prediction_errors, residuals
from scara_cpa_ros.identification.sweeps import SweepLimits, fit_sweeps

__all__ = [
    "METHODS",
    "Adjustment",
    "CalibrationDocument",
    "Circle",
    "CpaResult",
    "Identification",
    "Line",
    "Outlier",
    "Plane",
    "Quarantined",
    "QuarantinedPoint",
    "Residuals",
    "RobustFit",
    "SweepLimits",
    "adjust",
    "circle_fit",
    "cpa",
    "decode_calibration",
    "express_in_gauge_of",
    "fit_sweeps",
    "identify",
    "identify_robustly",
    "largest_outlier",
    "line_fit",
    "plane_fit",
    "prediction_errors",
    "read_calibration",
    "read_calibration_document",
    "residuals",
    "write_calibration",
]

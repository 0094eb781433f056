"""The paper's published data (Chanal et al. 2021, Appendix A), shipped with the package."""

from importlib.resources import files
from pathlib import Path


def appendix_a_points() -> Path:
    """The 56 identification points of Appendix A (sweep, q1_deg, q2_deg, x_mm, y_mm, z_mm)."""
    return Path(str(files(__name__) / "appendix_a_identification_points.csv"))

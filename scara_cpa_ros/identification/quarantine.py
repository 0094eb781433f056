"""Identification that sets aside the points a sweep check names, one round at a time, and fits again."""

from __future__ import annotations

from dataclasses import dataclass

from scara_cpa_ros.data.tied_points import TiedPoints
from scara_cpa_ros.errors import ScaraCpaError, SweepError
from scara_cpa_ros.identification.identify import Identification, identify

MAX_ROUNDS = 20


@dataclass(frozen=True)
class QuarantinedFit:
    identification: Identification | None
    """None when the data cannot give a calibration (then `failure` says why)."""
    set_aside: tuple[str, ...]
    """One line per round that set points aside: how many, and the check that named them."""
    failure: str | None


def identify_setting_aside(tied: TiedPoints, method: str, max_rounds: int = MAX_ROUNDS) -> QuarantinedFit:
    """Fits the paired points; the points a sweep check names are quarantined in `tied` (with the
    check's reason) and the fit is run again without them, up to max_rounds times."""
    set_aside: list[str] = []
    for _ in range(max_rounds):
        try:
            return QuarantinedFit(identify(tied.point_set(), method), tuple(set_aside), None)
        except SweepError as error:
            if not error.rows:
                return QuarantinedFit(None, tuple(set_aside), str(error))
            tied.quarantine(error.rows, str(error))
            set_aside.append(f"quarantined {len(error.rows)} points: {error}")
        except ScaraCpaError as error:
            return QuarantinedFit(None, tuple(set_aside), str(error))
    return QuarantinedFit(None, tuple(set_aside), f"more than {max_rounds} rounds of bad points")

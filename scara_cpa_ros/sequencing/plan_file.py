"""The campaign plan file (YAML): joints, and per sweep the poses to stop at; and the campaign-id header
the sequencer puts before it on /sequencer/plan."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from scara_cpa_ros.config import config_file
from scara_cpa_ros.errors import PlanFileError
from scara_cpa_ros.files import read_yaml
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE
from scara_cpa_ros.sequencing.plan import ContinuousSweep, Plan
from scara_cpa_ros.units import ANGLE_UNITS, LENGTH_UNITS, display_scales, joint_unit

FORMAT = "scara_cpa_ros/plan"
FORMAT_VERSION = 1
MAX_STOPS = 100_000
"""More stops than a campaign can measure (a day at a stop a second): refused before anything is expanded."""
MAX_SWEEP_S = 600.0
"""A continuous sweep longer than this at its speed, out and back (its readings at 1 kHz more than a campaign
is identified from): refused before its poses are made."""
_CAMPAIGN_ID = "# campaign_id: "
_FIELDS = ("format", "format_version", "units", "joints", "sweeps", "stops")
_UNIT_FIELDS = ("angle", "length")
_JOINT_FIELDS = ("name", "type")
_SWEEP_FIELDS = ("joint", "home", "values", "from", "to", "step", "skip", "repeat", "mode")
_CONTINUOUS_FIELDS = ("joint", "home", "from", "to", "speed", "mode")
MODES = ("stopped", "continuous")
_STOP_FIELDS = ("sweep", "q")


def _refuse_unknown(entry: dict[str, Any], fields: tuple[str, ...], where: str, path: Path) -> None:
    """A misspelt field is refused, never ignored (a `repaet:` would measure fewer stops than meant)."""
    unknown = [str(key) for key in entry if key not in fields]
    if unknown:
        raise PlanFileError(f"{path}: {where} has an unknown field {unknown[0]!r}: it has {', '.join(fields)}")


def _is_joint(value: Any, joints: int) -> bool:
    """Whether a field names a joint: an integer from 1 to `joints` (not true, which YAML makes 1)."""
    return isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= joints


def _numbers(value: Any, what: str, path: Path, one: bool = False) -> list[float]:
    """The number, or list of numbers, of a field; `one` refuses a list."""
    values = value if isinstance(value, list) and not one else [value]
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        raise PlanFileError(f"{path}: {what} must be {'a number' if one else 'numbers'}, got {value!r}")
    if not all(math.isfinite(v) for v in values):
        raise PlanFileError(f"{path}: {what} must be finite, got {value!r}")
    return [float(v) for v in values]


def _entries(document: dict[str, Any], key: str, path: Path) -> list[Any]:
    entries = document.get(key) or []
    if not isinstance(entries, list):
        raise PlanFileError(f"{path}: {key} must be a list, got {type(entries).__name__}")
    return entries


def _sweep_values(sweep: dict[str, Any], where: str, path: Path) -> list[float]:
    if "values" in sweep:
        return _numbers(sweep["values"], f"{where} values", path)
    missing = [key for key in ("from", "to", "step") if key not in sweep]
    if missing:
        raise PlanFileError(f"{path}: {where} needs values, or from, to and step (missing {missing[0]!r})")
    start, stop, step = (_numbers(sweep[key], f"{where} {key}", path, one=True)[0] for key in ("from", "to", "step"))
    if step <= 0 or stop < start:
        raise PlanFileError(f"{path}: {where} needs from <= to and a positive step")
    count = math.floor((stop - start) / step + 1e-9) + 1
    if count > MAX_STOPS:
        raise PlanFileError(f"{path}: {where} has {count} stops, more than {MAX_STOPS}: widen the step")
    values = [start + i * step for i in range(count)]
    skip = _numbers(sweep.get("skip", []), f"{where} skip", path)
    _refuse_strays(skip, values, f"{where} skip", path)
    return [v for v in values if not any(math.isclose(v, s, abs_tol=1e-9) for s in skip)]


def _refuse_strays(chosen: list[float], values: list[float], what: str, path: Path) -> None:
    """Each value of `chosen` (a skip, a repeat) is one of the sweep's values: one that is not would be
    ignored and the plan measure other stops than its author meant."""
    for value in chosen:
        if not any(math.isclose(value, v, abs_tol=1e-9) for v in values):
            among = f"{min(values):g} to {max(values):g}" if values else "none"
            raise PlanFileError(
                f"{path}: {what} {value:g} is not one of the sweep's values ({among}): give one of them"
            )


def _continuous_sweep(sweep: dict[str, Any], joint: int, home: list[float], scale: np.ndarray, where: str,
                      path: Path) -> ContinuousSweep:  # fmt: skip
    """A `mode: continuous` sweep: from, to, and the speed in the plan's units per second (SI once read)."""
    _refuse_unknown(sweep, _CONTINUOUS_FIELDS, f"{where} (continuous)", path)
    missing = [key for key in ("from", "to", "speed") if key not in sweep]
    if missing:
        raise PlanFileError(f"{path}: {where} is continuous: it needs from, to and speed (missing {missing[0]!r})")
    start, stop, speed = (_numbers(sweep[key], f"{where} {key}", path, one=True)[0] for key in ("from", "to", "speed"))
    if not (stop > start and speed > 0):
        raise PlanFileError(f"{path}: {where} needs from < to and a positive speed")
    duration_s = 2 * (stop - start) / speed
    if duration_s > MAX_SWEEP_S:
        raise PlanFileError(f"{path}: {where} takes {duration_s:.3g} s out and back at speed {speed:g}: give a speed "
                            f"that sweeps it within {MAX_SWEEP_S:g} s")  # fmt: skip
    unit = scale[joint - 1]
    return ContinuousSweep(joint, np.array(home) * scale, start * unit, stop * unit, speed * unit)


def plan_from_document(document: Any, path: Path) -> tuple[Plan, tuple[str, ...]]:
    """The plan and the joint names of a plan document."""
    if not isinstance(document, dict) or document.get("format") != FORMAT:
        raise PlanFileError(f"{path}: not a plan file (format: {FORMAT} is missing)")
    version = document.get("format_version")
    if isinstance(version, bool) or version != FORMAT_VERSION:
        raise PlanFileError(f"{path}: format_version is {version!r}, this version reads {FORMAT_VERSION}")
    _refuse_unknown(document, _FIELDS, "the plan", path)
    units = document.get("units")
    units = units if isinstance(units, dict) else {}
    angle, length = units.get("angle"), units.get("length")
    if angle not in ANGLE_UNITS or length not in LENGTH_UNITS:
        raise PlanFileError(f"{path}: units must say angle: deg or rad, and length: mm or m")
    _refuse_unknown(units, _UNIT_FIELDS, "units", path)
    joints = document.get("joints")
    if not isinstance(joints, list) or not joints:
        raise PlanFileError(f"{path}: joints must list each joint's name and type")
    for index, joint in enumerate(joints, start=1):
        if isinstance(joint, dict):
            _refuse_unknown(joint, _JOINT_FIELDS, f"joint {index}", path)
    try:
        names = tuple(j["name"] for j in joints)
        types = tuple(j["type"] for j in joints)
        if not all(isinstance(n, str) and n for n in names):
            raise TypeError
    except (TypeError, KeyError):
        raise PlanFileError(f"{path}: each joint needs a name and a type (revolute or prismatic)") from None
    if any(t not in (REVOLUTE, PRISMATIC) for t in types) or types[0] != REVOLUTE:
        raise PlanFileError(f"{path}: joint types must be revolute or prismatic, joint 1 revolute")
    scale = np.array([ANGLE_UNITS[angle] if t == REVOLUTE else LENGTH_UNITS[length] for t in types])
    labels: list[int] = []
    poses: list[np.ndarray] = []
    continuous: list[ContinuousSweep] = []
    for index, stop in enumerate(_entries(document, "stops", path), start=1):
        # The explicit form: one entry per measurement, as exported from recorded points.
        if not isinstance(stop, dict) or not _is_joint(stop.get("sweep"), len(types)):
            raise PlanFileError(f"{path}: stop {index} needs sweep: a joint number from 1 to {len(types)}")
        _refuse_unknown(stop, _STOP_FIELDS, f"stop {index}", path)
        q = _numbers(stop.get("q"), f"stop {index} q", path)
        if len(q) != len(types):
            raise PlanFileError(f"{path}: stop {index} q needs {len(types)} values, one per joint")
        labels.append(int(stop["sweep"]))
        poses.append(np.array(q) * scale)
    for index, sweep in enumerate(_entries(document, "sweeps", path), start=1):
        where = f"sweep {index}"
        if not isinstance(sweep, dict) or not _is_joint(sweep.get("joint"), len(types)):
            raise PlanFileError(f"{path}: {where} needs joint: a joint number from 1 to {len(types)}")
        mode = sweep.get("mode", "stopped")
        if mode not in MODES:
            raise PlanFileError(f"{path}: {where} mode is {mode!r}: give stopped (the default) or continuous")
        joint = int(sweep["joint"])
        home = _numbers(sweep.get("home"), f"{where} home", path)
        if len(home) != len(types):
            raise PlanFileError(f"{path}: {where} home needs {len(types)} values, one per joint")
        if mode == "continuous":
            continuous.append(_continuous_sweep(sweep, joint, home, scale, where, path))
            continue
        _refuse_unknown(sweep, _SWEEP_FIELDS, where, path)
        repeats = _numbers(sweep.get("repeat", []), f"{where} repeat", path)
        values = _sweep_values(sweep, where, path)
        _refuse_strays(repeats, values, f"{where} repeat", path)
        for value in values:
            pose = np.array(home)
            pose[joint - 1] = value
            count = 2 if any(math.isclose(value, r, abs_tol=1e-9) for r in repeats) else 1
            labels += [joint] * count
            poses += [pose * scale] * count
        if len(poses) > MAX_STOPS:
            raise PlanFileError(f"{path}: the plan has more than {MAX_STOPS} stops: measure fewer")
    if not poses and not continuous:
        raise PlanFileError(f"{path}: the plan has no sweeps and no stops: add at least one sweep per joint")
    stops = np.array(poses) if poses else np.zeros((0, len(types)))
    return Plan(types, np.array(labels, dtype=int), stops, tuple(continuous)), names


def read_plan(path: Path) -> tuple[Plan, tuple[str, ...]]:
    """Reads a plan file; a PlanFileError names what is wrong."""
    document = read_yaml(path, PlanFileError, "no such plan file: give the path of a plan YAML")
    return plan_from_document(document, path)


def paper_plan() -> Plan:
    """The paper's Appendix A campaign (config/paper_plan.yaml)."""
    return read_plan(config_file("paper_plan.yaml"))[0]


def four_axis_plan() -> Plan:
    """A 4-axis SCARA campaign (config/four_axis_plan.yaml)."""
    return read_plan(config_file("four_axis_plan.yaml"))[0]


def plan_document(plan: Plan, joint_names: tuple[str, ...]) -> dict[str, Any]:
    """A plan document listing every stop (degrees and mm), e.g. for points imported from a CSV."""
    scales = display_scales(plan.joint_types)
    return {
        "format": FORMAT,
        "format_version": 1,
        "units": {"angle": joint_unit(REVOLUTE), "length": joint_unit(PRISMATIC)},
        "joints": [{"name": n, "type": t} for n, t in zip(joint_names, plan.joint_types, strict=True)],
        "stops": [
            {"sweep": int(s), "q": [round(float(v), 9) for v in q * scales]}
            for s, q in zip(plan.sweep, plan.q, strict=True)
        ],
    }


def with_campaign_id(plan_text: str, campaign_id: str) -> str:
    """The plan as the sequencer publishes it: a first line `# campaign_id: <id>`, then the file verbatim.

    The header is a YAML comment: the published text still reads as the plan file.
    """
    return f"{_CAMPAIGN_ID}{campaign_id}\n{plan_text}"


def campaign_id_of(published_text: str) -> str | None:
    """The campaign id of a published plan; None when it has no header (e.g. a plan made from a CSV)."""
    first = published_text.split("\n", 1)[0]
    return first.removeprefix(_CAMPAIGN_ID) if first.startswith(_CAMPAIGN_ID) else None

"""The points CSV: `sweep,q1_deg,q2_deg,x_mm,y_mm,z_mm`, units chosen column by column."""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np

from scara_cpa_ros.data.points import PointSet
from scara_cpa_ros.errors import PointsFileError
from scara_cpa_ros.files import read_text
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE, joint_code
from scara_cpa_ros.units import ANGLE_UNITS, LENGTH_UNITS, display_scales, joint_unit

# Revolute joints are read in deg or rad, prismatic joints and coordinates in mm or m.
_MAX_LENGTH_M = 1000.0
"""Beyond any tracker's range or SCARA's stroke: a unit slip or a corrupt value."""
_MAX_ANGLE_RAD = 100.0
"""Sixteen turns: no SCARA joint turns that far."""
MAX_ROWS = 1_000_000
"""Rows a points or joints CSV may hold (a campaign measures hundreds; a day's continuous stream at 10 Hz,
about a million): more is refused before it is parsed."""
_MAX_BYTES = 200 * 1024 * 1024
"""A million rows of a dozen columns fit in far less: a larger file is refused before it is read."""
_JOINT_COLUMN = re.compile(r"^q(\d+)_(deg|rad|mm|m)$")
_SPEED_COLUMN = re.compile(r"^dq(\d+)_(deg|rad|mm|m)_s$")
_APPROACH_COLUMN = re.compile(r"^approach(\d+)()$")
_TRAVEL_COLUMN = re.compile(r"^travel(\d+)_(deg|rad|mm|m)$")
_MAX_SPEED = 100.0
"""rad/s or m/s: beyond any SCARA joint's speed (a direct-drive axis turns at about 10 rad/s)."""
COVARIANCE_COLUMNS = ("cov_xx_mm2", "cov_xy_mm2", "cov_xz_mm2", "cov_yy_mm2", "cov_yz_mm2", "cov_zz_mm2")
"""A reading's stated covariance, mm^2, when its tracker gave one: all six or none."""
_COVARIANCE_INDEX = ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))


@dataclass
class _Rows:
    """A CSV's header and lines. Every column is read at once by numpy's C reader when the file is plain
    (no quotes, no blank lines, every cell a number); otherwise, or where a value is bad, line by line."""

    text: str
    header: list[str]
    lines: np.ndarray
    """Each row's line number in the file."""
    numbers: np.ndarray | None
    """(rows, columns) every cell as a float, when the plain reading succeeded."""
    _cells: list[list[str]] | None = None

    @property
    def cells(self) -> list[list[str]]:
        if self._cells is None:
            self._cells = [row for row in csv.reader(self.text.splitlines()) if row][1:]
        return self._cells

    def __len__(self) -> int:
        return len(self.lines)


def _plain_numbers(text: str, width: int) -> np.ndarray | None:
    lines = text.splitlines()
    if '"' in text or not all(lines) or len(lines) < 2:
        return None
    try:
        numbers = np.loadtxt(lines[1:], delimiter=",", comments=None, dtype=float, ndmin=2)
    except ValueError:
        return None
    return numbers if numbers.shape[1] == width else None


def _open_rows(path: Path) -> _Rows:
    try:
        if path.stat().st_size > _MAX_BYTES:
            raise PointsFileError(
                f"{path}: {path.stat().st_size / 2**20:.0f} MiB, more than a CSV of {MAX_ROWS} rows needs "
                f"({_MAX_BYTES / 2**20:.0f} MiB): split it, or give the right file"
            )
        text = read_text(path, "utf-8-sig")
    except FileNotFoundError:
        raise PointsFileError(f"{path}: no such file: give the path of a CSV file") from None
    except (OSError, UnicodeDecodeError) as error:
        raise PointsFileError(f"{path}: cannot be read ({error}): give a readable UTF-8 CSV file") from None
    if max(text.count("\n"), text.count("\r")) > MAX_ROWS + 1:
        raise PointsFileError(f"{path}: more than {MAX_ROWS} rows: split the file into campaigns of fewer")
    first = next(csv.reader([text.split("\n", 1)[0]]), []) if text.strip() else []
    numbers = _plain_numbers(text, len(first)) if first else None
    if numbers is not None:
        rows = _Rows(text, [cell.strip() for cell in first], np.arange(2, len(numbers) + 2), numbers)
    else:
        numbered = [(n, row) for n, row in enumerate(csv.reader(text.splitlines()), start=1) if row]
        if not numbered:
            raise PointsFileError(f"{path}: the file is empty: it needs a header line and one line per point")
        header = [cell.strip() for cell in numbered[0][1]]
        rows = _Rows(text, header, np.array([n for n, _ in numbered[1:]], dtype=int), None,
                     [row for _, row in numbered[1:]])  # fmt: skip
        for line, row in numbered[1:]:
            if len(row) != len(header):
                raise PointsFileError(f"{path}, line {line}: {len(row)} values under a header of {len(header)} "
                                      "columns: give one value per column")  # fmt: skip
    repeated = sorted({name for name in rows.header if name and rows.header.count(name) > 1})
    if repeated:
        raise PointsFileError(f"{path}: column {repeated[0]} appears {rows.header.count(repeated[0])} times: keep one")
    return rows


def _numbered_columns(path: Path, header: list[str], pattern: re.Pattern[str], what: str) -> dict[int, tuple[int, str]]:
    """Per joint number, the index and unit of its column of `pattern` (`what`: its name, q<k>_<unit>)."""
    found: dict[int, tuple[int, str]] = {}
    for index, name in enumerate(header):
        match = pattern.match(name)
        if match:
            joint = int(match.group(1))
            if joint < 1:
                raise PointsFileError(f"{path}: column {name}: joints are numbered from 1 (q1 is joint 1, at the base)")
            if joint in found:
                raise PointsFileError(f"{path}: joint {joint} has two columns {what}: keep one")
            found[joint] = (index, match.group(2))
    return found


def _joint_columns(path: Path, header: list[str]) -> tuple[list[int], list[float], tuple[str, ...]]:
    found = _numbered_columns(path, header, _JOINT_COLUMN, "q<k>_<unit>")
    if not found:
        raise PointsFileError(f"{path}: no joint columns: the header needs q1_deg, q2_deg, ... (or _rad, _mm, _m)")
    missing = [k for k in range(1, max(found) + 1) if k not in found]
    if missing:
        raise PointsFileError(
            f"{path}: missing column for joint {missing[0]}: add q{missing[0]}_deg (or _rad, _mm, _m)"
        )
    indices, scales, types = [], [], []
    for joint in sorted(found):
        index, unit = found[joint]
        indices.append(index)
        if unit in ANGLE_UNITS:
            scales.append(ANGLE_UNITS[unit])
            types.append(REVOLUTE)
        else:
            scales.append(LENGTH_UNITS[unit])
            types.append(PRISMATIC)
    return indices, scales, tuple(types)


def _speed_columns(path: Path, header: list[str], types: tuple[str, ...]) -> tuple[list[int], list[float]] | None:
    """The joint-speed columns (`dq<k>_deg_s`, `_rad_s`, `_mm_s`, `_m_s`) of a continuous campaign: one per
    joint, of its type, or None when there are none (a stopped robot's points)."""
    found = _numbered_columns(path, header, _SPEED_COLUMN, "of speed, dq<k>_<unit>_s")
    if not found:
        return None
    indices, scales = [], []
    for joint, kind in enumerate(types, start=1):
        if joint not in found:
            unit = "deg" if kind == REVOLUTE else "mm"
            raise PointsFileError(
                f"{path}: joint speeds are given for some joints but not joint {joint}: add dq{joint}_{unit}_s, or "
                "remove every dq column (a stopped robot's points)"
            )
        index, unit = found.pop(joint)
        indices.append(index)
        scales.append(_unit_scale(path, header[index], unit, joint, kind, "speed"))
    if found:
        raise PointsFileError(f"{path}: speed column of joint {min(found)}, which has no joint column: remove it")
    return indices, scales


def _approaches(path: Path, rows: _Rows, types: tuple[str, ...]) -> np.ndarray | None:
    """(N, n) each stop's direction of approach from the `approach<k>` columns (-1, 0 or 1, one per joint), or
    None when there are none."""
    found = _numbered_columns(path, rows.header, _APPROACH_COLUMN, "of approach, approach<k>")
    if not found:
        return None
    missing = [joint for joint in range(1, len(types) + 1) if joint not in found]
    if missing:
        raise PointsFileError(f"{path}: directions of approach are given for some joints but not joint {missing[0]}: "
                              f"add approach{missing[0]}, or remove every approach column")  # fmt: skip
    if len(found) != len(types):
        extra = max(found)
        raise PointsFileError(
            f"{path}: column approach{extra} is of joint {extra}, which has no joint column: remove it"
        )
    approach = _table(path, rows, [found[joint][0] for joint in range(1, len(types) + 1)], [1.0] * len(types))
    bad = ~np.isin(approach, (-1.0, 0.0, 1.0))
    if bad.any():
        line, joint = rows.lines[int(np.argwhere(bad)[0][0])], int(np.argwhere(bad)[0][1]) + 1
        raise PointsFileError(f"{path}, line {line}, column approach{joint}: give -1, 0 or 1, the side joint {joint} "
                              "came to its value from (+1 from below; 0 not known)")  # fmt: skip
    return approach


def _travels(path: Path, rows: _Rows, types: tuple[str, ...]) -> np.ndarray | None:
    """(N, n) each stop's travel since each joint's last reversal (SI; NaN not known: `nan` or an empty cell) from
    the `travel<k>_<unit>` columns, one per joint, of its type, or None when there are none."""
    found = _numbered_columns(path, rows.header, _TRAVEL_COLUMN, "of travel, travel<k>_<unit>")
    if not found:
        return None
    if sorted(found) != list(range(1, len(types) + 1)):
        given = ", ".join(f"travel{k}" for k in sorted(found))
        raise PointsFileError(f"{path}: travels since a reversal given for joints {given}, the file has joints 1 to "
                              f"{len(types)}: give one travel<k>_<unit> column per joint, or none")  # fmt: skip
    columns = []
    for joint, kind in enumerate(types, start=1):
        index, unit = found[joint]
        scale = _unit_scale(path, rows.header[index], unit, joint, kind, "travel")
        cells = (rows.numbers[:, index] if rows.numbers is not None else
                 [_travel_cell(path, line, row[index], rows.header[index]) for line, row in
                  zip(rows.lines, rows.cells, strict=True)])  # fmt: skip
        columns.append(np.asarray(cells, dtype=float) * scale)
    travel = np.column_stack(columns)
    limit = np.array([_MAX_ANGLE_RAD if kind == REVOLUTE else _MAX_LENGTH_M for kind in types])
    bad = (travel < 0) | np.isinf(travel) | (travel > limit)
    if bad.any():
        line, joint = rows.lines[int(np.argwhere(bad)[0][0])], int(np.argwhere(bad)[0][1]) + 1
        column = rows.header[found[joint][0]]
        raise PointsFileError(f"{path}, line {line}, column {column}: a travel since a reversal is 0 or more, and "
                              "within a SCARA's range (nan or empty: not known)")  # fmt: skip
    return travel


def _travel_cell(path: Path, line: int, cell: str, column: str) -> float:
    cell = cell.strip()
    try:
        return float(cell) if cell else math.nan
    except ValueError:
        message = f"{path}, line {line}, column {column}: {cell!r} is not a number (nan: not known)"
        raise PointsFileError(message) from None


_SUGGESTED = {"speed": "dq{joint}_{unit}_s", "travel": "travel{joint}_{unit}"}
"""The column a joint's speed or travel goes in, in a person's unit of its type."""


def _unit_scale(path: Path, column: str, unit: str, joint: int, kind: str, what: str) -> float:
    """To SI from the unit of a joint's `what` column (speed, travel), refused where it is not of the joint's type."""
    if (unit in ANGLE_UNITS) != (kind == REVOLUTE):
        suggested = _SUGGESTED[what].format(joint=joint, unit="deg" if kind == REVOLUTE else "mm")
        raise PointsFileError(
            f"{path}: column {column} is a {'revolute' if unit in ANGLE_UNITS else 'prismatic'} {what}, joint {joint} "
            f"is {kind}: use {suggested}"
        )
    return ANGLE_UNITS[unit] if kind == REVOLUTE else LENGTH_UNITS[unit]


def _directions(path: Path, rows: _Rows, types: tuple[str, ...]) -> np.ndarray:
    """(N, n) each joint's direction, the sign of its dq<k> column: the way it moved, or approached its pose
    from (a joint's lost motion depends on it); 0, unknown, for a joint without the column, an empty cell or 0."""
    direction = np.zeros((len(rows), len(types)))
    for joint, (index, unit) in _numbered_columns(path, rows.header, _SPEED_COLUMN, "of speed, dq<k>_<unit>_s").items():
        column = rows.header[index]
        if joint > len(types):
            raise PointsFileError(f"{path}: column {column} is of joint {joint}, which has no joint column: remove it")
        _unit_scale(path, column, unit, joint, types[joint - 1], "speed")
        cells = (row[index].strip() if index < len(row) else "" for row in rows.cells)
        lined = zip(rows.lines, cells, strict=True)
        values = [_number(path, line, [cell], 0, column) if cell else 0.0 for line, cell in lined]
        direction[:, joint - 1] = np.sign(values)
    return direction


def _coordinate_columns(path: Path, header: list[str]) -> tuple[list[int], list[float]]:
    indices, scales = [], []
    for axis in "xyz":
        names = [f"{axis}_{unit}" for unit in LENGTH_UNITS]
        present = [name for name in names if name in header]
        if not present:
            raise PointsFileError(f"{path}: missing column {axis}_mm (or {axis}_m): the header needs x, y and z")
        if len(present) > 1:
            raise PointsFileError(f"{path}: {axis} has two columns ({', '.join(present)}): keep one")
        indices.append(header.index(present[0]))
        scales.append(LENGTH_UNITS[present[0].split("_", 1)[1]])
    return indices, scales


def _number(path: Path, line: int, row: list[str], index: int, column: str) -> float:
    cell = row[index].strip()
    try:
        value = float(cell)
    except ValueError:
        raise PointsFileError(f"{path}, line {line}, column {column}: {cell!r} is not a number") from None
    if not math.isfinite(value):
        raise PointsFileError(f"{path}, line {line}, column {column}: {cell} is not a finite number: remove the point")
    return value


def _table(path: Path, rows: _Rows, indices: list[int], scales: list[float]) -> np.ndarray:
    """The columns' values in SI; a value beyond what a tracker or a SCARA gives names its line."""
    header = rows.header
    values = np.ascontiguousarray(rows.numbers[:, indices]) if rows.numbers is not None else None
    if values is None or not np.isfinite(values).all():
        lined = zip(rows.lines, rows.cells, strict=True)
        values = np.array([[_number(path, line, row, i, header[i]) for i in indices] for line, row in lined])
    table: np.ndarray = values.reshape(len(rows), len(indices)) * np.asarray(scales)
    for column, (index, scale) in enumerate(zip(indices, scales, strict=True)):
        if _SPEED_COLUMN.match(header[index]):
            limit = _MAX_SPEED
        else:
            limit = _MAX_ANGLE_RAD if header[index].endswith(("_deg", "_rad")) else _MAX_LENGTH_M
        beyond = np.flatnonzero(np.abs(table[:, column]) > limit)
        if beyond.size:
            raise PointsFileError(
                f"{path}, line {rows.lines[beyond[0]]}, column {header[index]}: {table[beyond[0], column] / scale:g} "
                f"is beyond what a laser tracker or a SCARA gives ({limit / scale:g}): check the column's unit"
            )
    return table


def read_joints_csv(path: Path) -> tuple[np.ndarray, tuple[str, ...], np.ndarray, np.ndarray]:
    """Joint values (SI), joint types, each row's line number and each joint's direction (see _directions),
    from the q and dq columns of a CSV; other columns are ignored."""
    rows = _open_rows(path)
    indices, scales, types = _joint_columns(path, rows.header)
    if not len(rows):
        raise PointsFileError(f"{path}: the file has a header but no lines of joint values")
    return _table(path, rows, indices, scales), types, rows.lines, _directions(path, rows, types)


def check_joint_types(expected: tuple[str, ...], types: tuple[str, ...], path: Path) -> None:
    """Refuses joint columns whose units say other joints than a calibration's."""
    if types != expected:
        raise PointsFileError(
            f"{path}: joints are {joint_code(types)} (from the column units), the calibration is of a "
            f"{joint_code(expected)} robot: give one value per joint, deg or rad for R, mm or m for P"
        )


def read_points_csv(path: Path, with_sweeps: bool = True) -> PointSet:
    """Points with their sweep labels and joint values; line numbers are kept for messages.

    Without with_sweeps (validation points) the sweep column is not needed and every label is 0.
    """
    rows = _open_rows(path)
    header = rows.header
    if with_sweeps and "sweep" not in header:
        raise PointsFileError(f"{path}: missing column sweep: it numbers the joint each point's sweep moves")
    joint_indices, joint_scales, types = _joint_columns(path, header)
    xyz_indices, xyz_scales = _coordinate_columns(path, header)
    if not len(rows):
        raise PointsFileError(f"{path}: the file has a header but no points")
    sweep_values = np.zeros(len(rows))
    if with_sweeps:
        sweep_values = _table(path, rows, [header.index("sweep")], [1.0])[:, 0]
    fractional = sweep_values != np.round(sweep_values)
    if fractional.any():
        line = rows.lines[int(np.argmax(fractional))]
        raise PointsFileError(f"{path}, line {line}, column sweep: the sweep is a joint number, a whole number")
    speeds = _speed_columns(path, header, types)
    return PointSet.from_arrays(
        sweep_values.astype(int),
        _table(path, rows, joint_indices, joint_scales),
        _table(path, rows, xyz_indices, xyz_scales),
        types,
        rows=rows.lines,
        dq=None if speeds is None else _table(path, rows, *speeds),
        covariance=_covariances(path, rows),
        approach=_approaches(path, rows, types),
        travel=_travels(path, rows, types),
    )


def _covariances(path: Path, rows: _Rows) -> np.ndarray | None:
    """(N, 3, 3) the readings' stated covariances (m^2) from the six cov columns, if the file has them; each a
    symmetric positive definite matrix, or the line is named."""
    present = [name for name in COVARIANCE_COLUMNS if name in rows.header]
    if not present:
        return None
    if len(present) != len(COVARIANCE_COLUMNS):
        missing = ", ".join(name for name in COVARIANCE_COLUMNS if name not in present)
        raise PointsFileError(f"{path}: covariance columns without {missing}: give all six, or none")
    values = _table(path, rows, [rows.header.index(name) for name in COVARIANCE_COLUMNS], [1e-6] * 6)
    covariance = np.zeros((len(values), 3, 3))
    for k, (i, j) in enumerate(_COVARIANCE_INDEX):
        covariance[:, i, j] = covariance[:, j, i] = values[:, k]
    bad = np.flatnonzero(np.linalg.eigvalsh(covariance)[:, 0] <= 0)
    if bad.size:
        raise PointsFileError(f"{path}, line {rows.lines[bad[0]]}: its covariance is not positive definite: correct "
                              "it, or remove the cov columns")  # fmt: skip
    return covariance


def read_positions_csv(
    path: Path, joint_types: tuple[str, ...]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Requested target positions (m), the joint values given beside them (SI, zero where absent), each one's
    line number, and the direction each joint is to approach its value from (see _directions)."""
    rows = _open_rows(path)
    xyz_indices, xyz_scales = _coordinate_columns(path, rows.header)
    if not len(rows):
        raise PointsFileError(f"{path}: the file has a header but no positions")
    q = np.zeros((len(rows), len(joint_types)))
    if any(_JOINT_COLUMN.match(name) for name in rows.header):
        joint_indices, joint_scales, types = _joint_columns(path, rows.header)
        if types != joint_types[: len(types)]:
            raise PointsFileError(f"{path}: the joint columns' units do not fit the calibration's joint types")
        q[:, : len(types)] = _table(path, rows, joint_indices, joint_scales)
    return _table(path, rows, xyz_indices, xyz_scales), q, rows.lines, _directions(path, rows, joint_types)


def _human_joint_columns(joint_types: tuple[str, ...]) -> tuple[list[str], np.ndarray]:
    names = [f"q{k}_{joint_unit(t)}" for k, t in enumerate(joint_types, start=1)]
    return names, display_scales(joint_types)


def write_joints_csv(
    stream: TextIO, q: np.ndarray, joint_types: tuple[str, ...], columns: Mapping[str, np.ndarray]
) -> None:
    """Joint values in degrees (mm for prismatic joints), then each of `columns` (named with their unit,
    e.g. error_mm, and given in it)."""
    names, scales = _human_joint_columns(joint_types)
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow([*names, *columns])
    extra = np.column_stack(list(columns.values())) if columns else np.zeros((len(q), 0))
    for values, more in zip(q * scales, extra, strict=True):
        writer.writerow([*(f"{v:.6f}" for v in values), *(f"{v:.6f}" for v in more)])


def write_points_csv(stream: TextIO, points: PointSet) -> None:
    """Points in the CSV layout above, in mm and degrees (mm for prismatic joints), 6 decimals; the joint
    speeds after the joints (deg/s, mm/s) for a continuous campaign's; the readings' stated covariances
    (mm^2, 10 significant digits) when they have them; each stop's direction of approach, then its travel since
    each joint's last reversal (deg, mm; nan not known), last when known."""
    joint_columns, scales = _human_joint_columns(points.joint_types)
    speed_columns = [] if points.dq is None else [f"d{name}_s" for name in joint_columns]
    joints = points.q * scales if points.dq is None else np.hstack([points.q * scales, points.dq * scales])
    writer = csv.writer(stream, lineterminator="\n")
    stated = points.covariance is not None
    approach_columns = [] if points.approach is None else [f"approach{k}" for k in range(1, points.n_joints + 1)]
    travel_columns = [] if points.travel is None else [name.replace("q", "travel", 1) for name in joint_columns]
    writer.writerow(["sweep", *joint_columns, *speed_columns, "x_mm", "y_mm", "z_mm",
                     *(COVARIANCE_COLUMNS if stated else ()), *approach_columns, *travel_columns])  # fmt: skip
    covariances = np.zeros((len(points), 0))
    if points.covariance is not None:
        covariances = np.column_stack([points.covariance[:, i, j] for i, j in _COVARIANCE_INDEX]) * 1e6
    sides = np.zeros((len(points), 0)) if points.approach is None else points.approach
    travels = np.zeros((len(points), 0)) if points.travel is None else points.travel * scales
    for sweep, q, p, c, a, s in zip(points.sweep, joints, points.p_tracker * 1e3, covariances, sides, travels,
                                    strict=True):  # fmt: skip
        writer.writerow([int(sweep), *(f"{v:.6f}" for v in q), *(f"{v:.6f}" for v in p), *(f"{v:.9e}" for v in c),
                         *(str(int(v)) for v in a), *(f"{v:.6f}" for v in s)])  # fmt: skip


def points_csv_text(points: PointSet) -> str:
    """The points CSV as text (write_points_csv into a string), for files.write_outputs."""
    stream = io.StringIO()
    write_points_csv(stream, points)
    return stream.getvalue()


def write_positions_csv(stream: TextIO, p: np.ndarray, u: np.ndarray | None = None) -> None:
    """Target positions, `x_mm,y_mm,z_mm`, and their standard uncertainties `u_x_mm,u_y_mm,u_z_mm` when
    given, 6 decimals (nanometres)."""
    writer = csv.writer(stream, lineterminator="\n")
    columns = [p] if u is None else [p, u]
    writer.writerow(["x_mm", "y_mm", "z_mm", *(["u_x_mm", "u_y_mm", "u_z_mm"] if u is not None else [])])
    for row in np.hstack(columns) * 1e3:
        writer.writerow([f"{v:.6f}" for v in row])

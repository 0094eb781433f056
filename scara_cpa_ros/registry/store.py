"""The registry's database: opened at this version's schema (an older one only upgraded on request), each record
one transaction."""

from __future__ import annotations

import math
import re
import sqlite3
import time
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any, TypeVar

import yaml
from alembic import command
from alembic.config import Config
from alembic.runtime.migration import MigrationContext
from alembic.script import ScriptDirectory
from sqlalchemy import Connection, Engine, create_engine, event, func, inspect, select, text
from sqlalchemy.dialects import postgresql, sqlite
from sqlalchemy.engine import URL, Row
from sqlalchemy.exc import DBAPIError, OperationalError, SQLAlchemyError

from scara_cpa_ros.errors import RegistryError
from scara_cpa_ros.registry.location import display
from scara_cpa_ros.registry.records import (
    CalibrationEntry,
    DriftCheckEntry,
    Recorded,
    RobotSummary,
    StoredCalibration,
    StoredDriftCheck,
    document_sha256,
)
from scara_cpa_ros.registry.schema import SCHEMA_HEAD, calibrations, drift_checks, robots

MIGRATIONS = Path(__file__).with_name("migrations")
BUSY_TIMEOUT_S = 60.0
"""How long a writer waits for another's transaction on an SQLite registry before it gives up."""
CONNECT_TIMEOUT_S = 10
MAX_INSTANT_NS = 32503680000 * 10**9
"""3000-01-01 in ns since the epoch: a stored instant beyond is no date scara-cpa wrote."""
EMPTY_WAIT_S = 2.0
"""An empty SQLite file is waited for this long before it is refused: another command may be making it."""
_T = TypeVar("_T")


def _software() -> str | None:
    try:
        return version("scara_cpa_ros")
    except PackageNotFoundError:
        return None


def _alembic(connection: Connection) -> Config:
    config = Config()
    config.set_main_option("script_location", str(MIGRATIONS))
    config.attributes["connection"] = connection
    return config


def _engine(url: URL) -> Engine:
    if url.get_backend_name() != "sqlite":
        return create_engine(url, connect_args={"connect_timeout": CONNECT_TIMEOUT_S}, pool_pre_ping=True)
    engine = create_engine(url, connect_args={"timeout": BUSY_TIMEOUT_S})

    @event.listens_for(engine, "connect")
    def _connect(dbapi_connection: Any, _record: Any) -> None:
        # SQLAlchemy, not sqlite3, begins transactions (below); WAL lets readers read while one writes.
        dbapi_connection.isolation_level = None
        cursor = dbapi_connection.cursor()
        cursor.execute("PRAGMA journal_mode=WAL")
        cursor.execute(f"PRAGMA busy_timeout={int(BUSY_TIMEOUT_S * 1000)}")
        cursor.execute("PRAGMA foreign_keys=ON")
        cursor.close()

    @event.listens_for(engine, "begin")
    def _begin(connection: Connection) -> None:
        # Every transaction takes the write lock at its start: two writers queue, neither fails half-way.
        connection.exec_driver_sql("BEGIN IMMEDIATE")

    return engine


class Registry:
    """The calibrations and drift checks of every robot, in one SQLite file or PostgreSQL database."""

    def __init__(self, url: URL) -> None:
        self.url = url
        self.where = display(url)
        self.engine = _engine(url)

    @classmethod
    def open(cls, url: URL, create: bool = True) -> Registry:
        """The registry at `url`, made at this version's schema if it is new (and `create`: a command that only
        reads refuses a registry that is not there); one of an older schema is refused (`scara-cpa registry
        upgrade`), one of a newer refused too."""
        if not create:
            _refuse_missing_file(url)
        _refuse_foreign_file(url)
        registry = cls(url)
        with registry._transaction() as connection:
            revision = registry._revision(connection)
            if revision is None and not inspect(connection).get_table_names():
                if not create:
                    raise RegistryError(_none_yet(url))
                command.upgrade(_alembic(connection), "head")
                revision = SCHEMA_HEAD
        if revision != SCHEMA_HEAD:
            registry.close()
            raise RegistryError(registry._schema_problem(revision))
        return registry

    @classmethod
    def upgrade(cls, url: URL) -> tuple[str, str]:
        """Brings the registry to this version's schema, every record kept; (the revision before, after). One
        that is not there is refused: a mistyped location would otherwise become a new, empty registry."""
        _refuse_missing_file(url)
        _refuse_foreign_file(url)
        registry = cls(url)
        try:
            with registry._transaction() as connection:
                before = registry._revision(connection)
                if before is None and not inspect(connection).get_table_names():
                    raise RegistryError(_none_yet(url))
                if before is None:
                    raise RegistryError(f"registry {registry.where}: its tables are not a registry's: give another")
                if before > SCHEMA_HEAD:
                    raise RegistryError(registry._schema_problem(before))
                command.upgrade(_alembic(connection), "head")
        finally:
            registry.close()
        return before, SCHEMA_HEAD

    def close(self) -> None:
        self.engine.dispose()

    def __enter__(self) -> Registry:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()

    def _schema_problem(self, revision: str | None) -> str:
        if revision is None:
            return f"registry {self.where}: its tables are not a registry's (no schema revision): give another"
        if revision > SCHEMA_HEAD:
            return (
                f"registry {self.where}: schema {revision} is newer than this version's {SCHEMA_HEAD}: use the "
                "scara_cpa_ros that wrote it"
            )
        return (
            f"registry {self.where}: schema {revision} is older than this version's {SCHEMA_HEAD}: run scara-cpa "
            "registry upgrade (every record is kept)"
        )

    def _revision(self, connection: Connection) -> str | None:
        """The schema revision alembic_version holds (None: no table, or no row); a RegistryError for one no
        scara-cpa wrote: several rows, or one neither of its migrations nor a later version's number."""
        heads = MigrationContext.configure(connection).get_current_heads()
        changed = "(the registry was changed outside scara-cpa): restore the registry from a backup"
        if len(heads) > 1:
            raise RegistryError(f"registry {self.where}: its alembic_version table holds {len(heads)} schema "
                                f"revisions ({', '.join(sorted(heads))}), not one {changed}")  # fmt: skip
        revision = heads[0] if heads else None
        known = {script.revision for script in ScriptDirectory(str(MIGRATIONS)).walk_revisions()}
        later = revision is not None and re.fullmatch("[0-9]{4}", revision) is not None and revision > SCHEMA_HEAD
        if revision is not None and revision not in known and not later:
            raise RegistryError(f"registry {self.where}: its schema revision {revision!r} is none scara-cpa ever "
                                f"wrote {changed}")  # fmt: skip
        return revision

    def _begun(self) -> Connection:
        """A connection with its transaction begun. SQLite may say "database is locked" at once, whatever its
        busy timeout, to a process opening a new file while another makes it (its WAL mode being set): tried
        again until the busy timeout."""
        deadline = time.monotonic() + BUSY_TIMEOUT_S
        while True:
            connection = None
            try:
                connection = self.engine.connect()
                connection.begin()
                return connection
            except OperationalError as error:
                if connection is not None:
                    connection.close()
                if "locked" not in str(error.orig) or time.monotonic() > deadline:
                    raise
                time.sleep(0.05)

    @contextmanager
    def _transaction(self) -> Iterator[Connection]:
        """One transaction: committed whole, or rolled back whole; a database error is a RegistryError."""
        try:
            connection = self._begun()
            try:
                if connection.dialect.name == "postgresql":
                    # A new registry's tables are made once, however many writers open it at the same moment.
                    connection.execute(text("SELECT pg_advisory_xact_lock(7305119)"))
                yield connection
                connection.commit()
            except BaseException:
                connection.rollback()
                raise
            finally:
                connection.close()
        except DBAPIError as error:
            raise RegistryError(f"registry {self.where}: {_reason(error)}") from None
        except SQLAlchemyError as error:
            raise RegistryError(f"registry {self.where}: {type(error).__name__}: {error}".splitlines()[0]) from None

    def _read(self, work: Callable[[Connection], _T]) -> _T:
        with self._transaction() as connection:
            return work(connection)

    def record_calibration(self, entry: CalibrationEntry, now_ns: int | None = None) -> Recorded:
        """Records a calibration and its robot in one transaction; the same campaign (or, without a campaign id,
        the same document) again records nothing and answers the id recorded before."""
        now_ns = time.time_ns() if now_ns is None else now_ns
        with self._transaction() as connection:
            insert = postgresql.insert if connection.dialect.name == "postgresql" else sqlite.insert
            robot = {"serial": entry.serial, "name": entry.robot_name, "first_recorded_ns": now_ns}
            connection.execute(insert(robots).values(robot).on_conflict_do_nothing(index_elements=["serial"]))
            before = self._same(connection, entry)
            if before is not None:
                if entry.campaign_id is not None and before.document_sha256 != entry.document_sha256:
                    raise RegistryError(
                        f"campaign {entry.campaign_id} of robot {entry.serial} is recorded already with another "
                        f"calibration (#{before.id}, {before.method}): one calibration per campaign"
                    )
                return Recorded(before.id, new=False)
            values = {name: getattr(entry, name) for name in _ENTRY_COLUMNS}
            values |= {"recorded_ns": now_ns, "document_sha256": entry.document_sha256, "software": _software()}
            new_id = connection.execute(calibrations.insert().values(values).returning(calibrations.c.id)).scalar_one()
        return Recorded(int(new_id), new=True)

    @staticmethod
    def _same(connection: Connection, entry: CalibrationEntry) -> StoredCalibration | None:
        same = calibrations.c.document_sha256 == entry.document_sha256
        if entry.campaign_id is not None:
            same = same | (calibrations.c.campaign_id == entry.campaign_id)
        row = connection.execute(_CALIBRATIONS.where((calibrations.c.serial == entry.serial) & same)).first()
        return None if row is None else _calibration(row)

    def robots(self) -> list[RobotSummary]:
        def work(connection: Connection) -> list[RobotSummary]:
            counted = {table.name: select(table.c.serial, func.count()).group_by(table.c.serial)
                       for table in (calibrations, drift_checks)}  # fmt: skip
            counts = {name: {serial: n for serial, n in connection.execute(query)} for name, query in counted.items()}
            rows = connection.execute(select(robots).order_by(robots.c.serial)).all()
            return [
                RobotSummary(
                    row.serial, row.name, row.first_recorded_ns,
                    counts["calibrations"].get(row.serial, 0), counts["drift_checks"].get(row.serial, 0),
                )
                for row in rows
            ]  # fmt: skip

        return self._read(work)

    def calibrations(self, serial: str, damaged: list[str] | None = None) -> list[StoredCalibration]:
        """The robot's calibrations in time order (of their campaigns, then of their recording). A record
        changed outside scara-cpa is a RegistryError, or, given `damaged`, what is wrong with it is put there
        and the others are read (a listing names every record it could not read)."""
        query = _CALIBRATIONS.where(calibrations.c.serial == serial).order_by(
            calibrations.c.date_ns, calibrations.c.recorded_ns, calibrations.c.id
        )
        return self._read(lambda connection: _readable(connection.execute(query), _calibration, damaged))

    def drift_checks(self, serial: str, damaged: list[str] | None = None) -> list[StoredDriftCheck]:
        """The robot's drift checks in time order; `damaged` as for calibrations."""
        query = select(drift_checks).where(drift_checks.c.serial == serial).order_by(drift_checks.c.checked_ns)
        return self._read(lambda connection: _readable(connection.execute(query), _drift_check, damaged))

    def record_drift_check(self, check: DriftCheckEntry) -> int:
        values = {name: getattr(check, name) for name in DriftCheckEntry.__dataclass_fields__}
        with self._transaction() as connection:
            new_id = connection.execute(drift_checks.insert().values(values).returning(drift_checks.c.id)).scalar_one()
        return int(new_id)


_ENTRY_COLUMNS = [name for name in CalibrationEntry.__dataclass_fields__ if name != "robot_name"]
_CALIBRATIONS = select(calibrations, robots.c.name.label("robot_name")).join(robots)


def _readable(rows: Iterable[Row[Any]], read: Callable[[Row[Any]], _T], damaged: list[str] | None) -> list[_T]:
    """Each row read; one that cannot be raises, or, with `damaged`, is named there."""
    out = []
    for row in rows:
        try:
            out.append(read(row))
        except RegistryError as error:
            if damaged is None:
                raise
            damaged.append(str(error))
    return out


def _calibration(row: Row[Any]) -> StoredCalibration:
    """A stored calibration, its document checked against the SHA-256 recorded with it: a record changed
    outside scara-cpa (a bit flipped, a document replaced) is refused, never given out."""
    try:
        matches = isinstance(row.document, str) and document_sha256(row.document) == row.document_sha256
    except (yaml.YAMLError, TypeError, ValueError):
        matches = False
    if not matches:
        raise RegistryError(
            f"calibration #{row.id} of robot {row.serial}: its document does not match the SHA-256 recorded with it "
            "(the registry was changed outside scara-cpa): restore the registry from a backup"
        )
    _check_values(row, f"calibration #{row.id} of robot {row.serial}", ("date_ns", "recorded_ns"), ())
    return StoredCalibration(**{name: getattr(row, name) for name in StoredCalibration.__dataclass_fields__})


def _drift_check(row: Row[Any]) -> StoredDriftCheck:
    _check_values(row, f"drift check #{row.id} of robot {row.serial}", ("checked_ns",),
                  ("statistic", "threshold", "false_alarm", "largest_deviation_m"))  # fmt: skip
    return StoredDriftCheck(**{name: getattr(row, name) for name in StoredDriftCheck.__dataclass_fields__})


def _check_values(row: Row[Any], record: str, instants: tuple[str, ...], numbers: tuple[str, ...]) -> None:
    """A stored record's instants (ns since the epoch, integers of this millennium) and numbers (finite) as
    scara-cpa wrote them; a RegistryError naming the record and the column otherwise."""
    for name in instants:
        value = getattr(row, name)
        if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < MAX_INSTANT_NS:
            raise RegistryError(f"{record}: its {name} is {value!r}, not an instant (the registry was changed outside "
                                "scara-cpa): restore the registry from a backup")  # fmt: skip
    for name in numbers:
        value = getattr(row, name)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise RegistryError(f"{record}: its {name} is {value!r}, not a finite number (the registry was changed "
                                "outside scara-cpa): restore the registry from a backup")  # fmt: skip


def _reason(error: DBAPIError) -> str:
    """The database's own words, first line: 'database or disk is full', 'connection refused'..."""
    original = getattr(error, "orig", None) or error
    lines = [line.strip() for line in str(original).splitlines() if line.strip()]
    reason = lines[0] if lines else type(original).__name__
    if "could not connect" in reason.lower() or "refused" in str(original).lower():
        return f"cannot connect ({reason}): is the server running and the URL right?"
    return reason


def _none_yet(url: URL) -> str:
    return f"registry {display(url)}: no registry there yet (a campaign or scara-cpa registry add makes one)"


def _refuse_foreign_file(url: URL) -> None:
    """An SQLite file that is there is read, read-only, before anything is written to it or any pragma set
    (WAL mode changes its header): refused unless it is a registry, so that no other application's database,
    nor an empty file, is changed by opening it. A database of no table at all is taken (nothing in it to
    change: another command may be making the registry this very moment), and so is an empty file that one
    fills within EMPTY_WAIT_S."""
    if url.get_backend_name() != "sqlite":
        return
    path = Path(str(url.database))
    deadline = time.monotonic() + EMPTY_WAIT_S
    while path.exists() and not path.stat().st_size and time.monotonic() < deadline:
        time.sleep(0.05)
    if not path.exists():
        return
    if not path.stat().st_size:
        raise RegistryError(f"registry {path}: an empty file, not a registry: give a registry, or a path where none "
                            "is yet")  # fmt: skip
    try:
        database = sqlite3.connect(f"{path.as_uri()}?mode=ro", uri=True)
        try:
            tables = {row[0] for row in database.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        finally:
            database.close()
    except sqlite3.Error as error:
        raise RegistryError(f"registry {path}: not an SQLite database ({error}): give a registry, or a path where "
                            "none is yet") from None  # fmt: skip
    if tables and ("alembic_version" not in tables or not {t.name for t in (robots, calibrations)} <= tables):
        raise RegistryError(f"registry {path}: its tables are not a registry's: give a registry, or a path where "
                            "none is yet")  # fmt: skip


def _refuse_missing_file(url: URL) -> None:
    """An SQLite registry whose file is not there: refused before connecting, which would make the file."""
    if url.get_backend_name() == "sqlite" and not Path(str(url.database)).exists():
        raise RegistryError(_none_yet(url))

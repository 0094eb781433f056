"""The registry's tables as this version's migrations leave them (SQLAlchemy Core); times in ns since the epoch, UTC."""

from __future__ import annotations

from sqlalchemy import (
    BigInteger,
    Boolean,
    Column,
    Float,
    ForeignKey,
    Integer,
    MetaData,
    String,
    Table,
    Text,
    UniqueConstraint,
)

SCHEMA_HEAD = "0002"
"""The schema revision this version reads and writes (migrations/versions/v<revision>_*.py)."""

metadata = MetaData()

robots = Table(
    "robots",
    metadata,
    Column("serial", String(128), primary_key=True),
    Column("name", String(200), nullable=False),
    Column("first_recorded_ns", BigInteger, nullable=False),
)

calibrations = Table(
    "calibrations",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("serial", String(128), ForeignKey("robots.serial"), nullable=False, index=True),
    Column("campaign_id", String(64)),
    Column("date_ns", BigInteger, nullable=False),
    Column("recorded_ns", BigInteger, nullable=False),
    Column("plan", Text),
    Column("robot_description", Text, nullable=False),
    Column("tracker", String(200)),
    Column("bag_path", Text),
    Column("bag_sha256", String(64)),
    Column("document", Text, nullable=False),
    Column("document_sha256", String(64), nullable=False),
    Column("method", String(16), nullable=False),
    Column("points", Integer, nullable=False),
    Column("sigma_m", Float),
    Column("iso9283", Text),
    Column("software", String(32)),
    UniqueConstraint("serial", "campaign_id", name="uq_calibrations_campaign"),
    UniqueConstraint("serial", "document_sha256", name="uq_calibrations_document"),
)

drift_checks = Table(
    "drift_checks",
    metadata,
    Column("id", Integer, primary_key=True, autoincrement=True),
    Column("serial", String(128), ForeignKey("robots.serial"), nullable=False, index=True),
    Column("calibration_id", Integer, ForeignKey("calibrations.id"), nullable=False),
    Column("checked_ns", BigInteger, nullable=False),
    Column("changed", Boolean, nullable=False),
    Column("statistic", Float, nullable=False),
    Column("threshold", Float, nullable=False),
    Column("false_alarm", Float, nullable=False),
    Column("poses", Integer, nullable=False),
    Column("largest_deviation_m", Float, nullable=False),
    Column("document", Text, nullable=False),
)

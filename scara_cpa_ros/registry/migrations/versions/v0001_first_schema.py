"""The first schema: robots, their calibrations (each with its campaign) and their drift checks."""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0001"
down_revision = None
branch_labels = None
depends_on = None


def upgrade() -> None:
    op.create_table(
        "robots",
        sa.Column("serial", sa.String(128), primary_key=True),
        sa.Column("name", sa.String(200), nullable=False),
        sa.Column("first_recorded_ns", sa.BigInteger, nullable=False),
    )
    op.create_table(
        "calibrations",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("serial", sa.String(128), sa.ForeignKey("robots.serial"), nullable=False, index=True),
        sa.Column("campaign_id", sa.String(64)),
        sa.Column("date_ns", sa.BigInteger, nullable=False),
        sa.Column("recorded_ns", sa.BigInteger, nullable=False),
        sa.Column("plan", sa.Text),
        sa.Column("robot_description", sa.Text, nullable=False),
        sa.Column("tracker", sa.String(200)),
        sa.Column("bag_path", sa.Text),
        sa.Column("bag_sha256", sa.String(64)),
        sa.Column("document", sa.Text, nullable=False),
        sa.Column("document_sha256", sa.String(64), nullable=False),
        sa.Column("method", sa.String(16), nullable=False),
        sa.Column("points", sa.Integer, nullable=False),
        sa.Column("sigma_m", sa.Float),
        sa.Column("iso9283", sa.Text),
        sa.UniqueConstraint("serial", "campaign_id", name="uq_calibrations_campaign"),
        sa.UniqueConstraint("serial", "document_sha256", name="uq_calibrations_document"),
    )
    op.create_table(
        "drift_checks",
        sa.Column("id", sa.Integer, primary_key=True, autoincrement=True),
        sa.Column("serial", sa.String(128), sa.ForeignKey("robots.serial"), nullable=False, index=True),
        sa.Column("calibration_id", sa.Integer, sa.ForeignKey("calibrations.id"), nullable=False),
        sa.Column("checked_ns", sa.BigInteger, nullable=False),
        sa.Column("changed", sa.Boolean, nullable=False),
        sa.Column("statistic", sa.Float, nullable=False),
        sa.Column("threshold", sa.Float, nullable=False),
        sa.Column("false_alarm", sa.Float, nullable=False),
        sa.Column("poses", sa.Integer, nullable=False),
        sa.Column("largest_deviation_m", sa.Float, nullable=False),
        sa.Column("document", sa.Text, nullable=False),
    )


def downgrade() -> None:
    op.drop_table("drift_checks")
    op.drop_table("calibrations")
    op.drop_table("robots")

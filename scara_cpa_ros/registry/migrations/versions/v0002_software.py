"""Each calibration says which scara_cpa_ros version recorded it (null for those recorded before)."""

from __future__ import annotations

import sqlalchemy as sa
from alembic import op

revision = "0002"
down_revision = "0001"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("calibrations") as batch:
        batch.add_column(sa.Column("software", sa.String(32)))


def downgrade() -> None:
    with op.batch_alter_table("calibrations") as batch:
        batch.drop_column("software")

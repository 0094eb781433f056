"""Alembic's environment: migrations run on the registry's own connection, inside its transaction."""

from __future__ import annotations

from alembic import context

from scara_cpa_ros.registry.schema import metadata

connection = context.config.attributes["connection"]
context.configure(connection=connection, target_metadata=metadata, render_as_batch=True)
with context.begin_transaction():
    context.run_migrations()

"""The registry's Alembic migrations: env.py runs them on the connection the registry gives it."""

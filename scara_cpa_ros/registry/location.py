"""Where the registry is: --registry, else SCARA_CPA_REGISTRY, else an SQLite file in the user's data directory."""

from __future__ import annotations

import os
from pathlib import Path

from sqlalchemy.engine import URL, make_url
from sqlalchemy.exc import ArgumentError

from scara_cpa_ros.errors import RegistryError

ENVIRONMENT = "SCARA_CPA_REGISTRY"
"""The environment variable naming the registry when no --registry is given."""


def default_path() -> Path:
    """$XDG_DATA_HOME/scara_cpa_ros/registry.sqlite (~/.local/share when XDG_DATA_HOME is unset)."""
    data = os.environ.get("XDG_DATA_HOME") or str(Path.home() / ".local" / "share")
    return Path(data) / "scara_cpa_ros" / "registry.sqlite"


def registry_url(given: str | None) -> URL:
    """The SQLAlchemy URL of the registry: `given` (a URL or an SQLite file's path), else the environment's,
    else the default SQLite file (its directory made). postgresql:// is taken with psycopg 3."""
    if given is not None and not given.strip():
        raise RegistryError(f"registry {given!r}: {_FORMS}")
    text = given or os.environ.get(ENVIRONMENT) or ""
    if not text:
        path = default_path()
        path.parent.mkdir(parents=True, exist_ok=True)
        return URL.create("sqlite", database=str(path))
    if "://" not in text:
        return _sqlite(Path(text), text)
    try:
        url = make_url(text)
    except ArgumentError:
        raise RegistryError(f"registry {text!r} is not a URL: {_FORMS}") from None
    if url.drivername in ("postgresql", "postgresql+psycopg"):
        return url.set(drivername="postgresql+psycopg")
    if url.drivername == "sqlite" and url.database and url.database != ":memory:":
        return _sqlite(Path(url.database), text)
    raise RegistryError(f"registry {display(url)}: {_FORMS}")


_FORMS = "give an SQLite file (PATH or sqlite:///PATH) or a PostgreSQL server (postgresql://USER@HOST:PORT/DATABASE)"


def _sqlite(path: Path, given: str) -> URL:
    if path.is_dir():
        raise RegistryError(f"registry {given}: is a directory: give the path of a registry file in it")
    if not path.parent.is_dir():
        raise RegistryError(f"registry {given}: no directory {path.parent}: make it, or give another path")
    return URL.create("sqlite", database=str(path.resolve()))


def display(url: URL) -> str:
    """The URL as a person reads it: an SQLite file's path, a server's URL without its password."""
    if url.get_backend_name() == "sqlite":
        return str(url.database)
    return url.set(drivername=url.get_backend_name()).render_as_string(hide_password=True)

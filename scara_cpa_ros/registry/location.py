"""Where the registry is: --registry, else SCARA_CPA_REGISTRY, else an SQLite file in the user's data directory."""

from __future__ import annotations

import os
import re
from pathlib import Path

from sqlalchemy.engine import URL, make_url
from sqlalchemy.exc import ArgumentError

from scara_cpa_ros.errors import RegistryError
from scara_cpa_ros.files import note_kept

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
    environment = os.environ.get(ENVIRONMENT)
    if given is None and environment is not None and environment and not environment.strip():
        raise RegistryError(f"{ENVIRONMENT} is {environment!r}: {_FORMS}, or unset it")
    text = given or environment or ""
    if not text:
        return _default()
    if "://" not in text:
        return _sqlite(Path(text), text)
    try:
        url = make_url(text)
        port = url.port  # a port that is not a number is only found when asked for
    except (ArgumentError, ValueError):
        raise RegistryError(f"registry {redacted(text)!r} is not a URL: {_FORMS}") from None
    if url.drivername in ("postgresql", "postgresql+psycopg") and (port is None or 0 < port < 65536):
        return url.set(drivername="postgresql+psycopg")
    if url.drivername == "sqlite" and url.database and url.database != ":memory:":
        return _sqlite(Path(url.database), text)
    raise RegistryError(f"registry {redacted(text)}: {_FORMS}")


def _default() -> URL:
    path = default_path()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise RegistryError(f"the default registry's directory {path.parent} cannot be made ({error.strerror}): set "
                            "XDG_DATA_HOME to a writable directory, or give --registry") from None  # fmt: skip
    return _kept(path)


_SECRET = re.compile(r"(?i)((?:^|[?&;\s])(?:[a-z_]*pass[a-z_]*|[a-z_]*secret[a-z_]*|sslkey)=)[^&;\s]*")
"""A query or connection-string entry that holds a secret: its value is never printed."""


def redacted(text: str) -> str:
    """A registry as the user gave it, its password (in the URL or its query) replaced by ***."""
    text = re.sub(r"(://[^/@:]*:)[^@/]*@", r"\1***@", text)
    return _SECRET.sub(r"\1***", text)


_FORMS = "give an SQLite file (PATH or sqlite:///PATH) or a PostgreSQL server (postgresql://USER@HOST:PORT/DATABASE)"


def _sqlite(path: Path, given: str) -> URL:
    if path.is_dir():
        raise RegistryError(f"registry {given}: is a directory: give the path of a registry file in it")
    if not path.parent.is_dir():
        raise RegistryError(f"registry {given}: no directory {path.parent}: make it, or give another path")
    return _kept(path.resolve())


def _kept(path: Path) -> URL:
    """An SQLite registry's URL; its file and the journal and WAL files SQLite keeps beside it are never an
    output (files.note_kept)."""
    note_kept([path, *(path.with_name(path.name + suffix) for suffix in SIDE_SUFFIXES)], f"the registry {path}'s files")
    return URL.create("sqlite", database=str(path))


SIDE_SUFFIXES = ("-wal", "-shm", "-journal")
"""The files SQLite keeps beside a database."""


def display(url: URL) -> str:
    """The URL as a person reads it: an SQLite file's path, a server's URL without its password."""
    if url.get_backend_name() == "sqlite":
        return str(url.database)
    return redacted(url.set(drivername=url.get_backend_name()).render_as_string(hide_password=True))

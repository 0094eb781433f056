"""Files whole: every file read remembered, YAML documents read with one-line errors; outputs checked first
(never over a file read), written to a temporary file beside them, then renamed."""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from scara_cpa_ros.errors import OutputError, ScaraCpaError

_READ: set[tuple[int, int]] = set()
"""Every file this process has read (device, inode): a command's outputs never replace one of them, its
inputs, the files beside them it took, a xacro's includes alike."""


_KEPT: dict[Path, tuple[str, str]] = {}
"""Paths, there or not yet, that belong to what this process reads (a bag's side files, an SQLite registry's
journal and WAL files), each with what it is and the one kind of output it takes ('' none): no other output
may be written onto one, even with --force."""


CALIBRATION_OUTPUT = "calibration"
"""The kind of output a calibration file is (identification.calibration_file writes it): the only one a bag's
calibration beside it takes."""


def forget_reads() -> None:
    """A command starts: what an earlier one in this process read is not its input."""
    _READ.clear()
    _KEPT.clear()


def note_kept(paths: Sequence[Path], what: str, takes: str = "") -> None:
    """`paths` are `what` (e.g. "the registry's files"): never an output, whether they exist yet or not, but
    one of the kind `takes` (a bag's calibration beside it, which identify writes)."""
    for path in paths:
        _KEPT[path.resolve()] = (what, takes)


def note_read(path: Path) -> None:
    """`path` (a file, or each file of a directory) is read by this process: no output may replace it."""
    for file in sorted(path.iterdir()) if path.is_dir() else [path]:
        try:
            status = file.stat()
        except OSError:
            continue
        _READ.add((status.st_dev, status.st_ino))


def read_text(path: Path, encoding: str = "utf-8") -> str:
    """A text file whole (OSError, UnicodeDecodeError as open gives them), remembered as read."""
    text = path.read_text(encoding=encoding)
    note_read(path)
    return text


class _StrictLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses a mapping with a key given twice, which PyYAML reads as the last value."""


def _mapping(loader: _StrictLoader, node: yaml.MappingNode) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            continue  # `<<: *anchor`: the keys given beside it override the anchor's, as YAML says
        key = loader.construct_object(key_node)
        try:
            twice = key in seen
        except TypeError:
            continue  # an unhashable key: construct_mapping says so
        if twice:
            raise yaml.constructor.ConstructorError(
                None, None, f"the key {key!r} is given twice (which one is meant?)", key_node.start_mark
            )
        seen.add(key)
    return loader.construct_mapping(node)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


def load_yaml(text: str) -> Any:
    """A YAML document, as yaml.safe_load reads it but for a key given twice: a yaml.YAMLError (every document
    this package reads goes through here)."""
    return yaml.load(text, Loader=_StrictLoader)


def yaml_problem(error: Exception) -> str:
    """What is wrong with a YAML text, in a few words and where (a MarkedYAMLError's problem and line)."""
    if isinstance(error, yaml.MarkedYAMLError) and error.problem:
        where = f" at line {error.problem_mark.line + 1}" if error.problem_mark is not None else ""
        return f"{error.problem}{where}"
    return type(error).__name__


def read_yaml(path: Path, error: type[ScaraCpaError], missing: str, unreadable: str = "") -> Any:
    """The YAML document of a file; `error` says in one line that it is missing (with the hint `missing`)
    or not YAML (with `unreadable`)."""
    try:
        return load_yaml(read_text(path))
    except FileNotFoundError:
        raise error(f"{path}: {missing}") from None
    except yaml.YAMLError as caught:
        raise error(f"{path}: cannot be read as YAML ({yaml_problem(caught)}){unreadable}") from None
    except (OSError, UnicodeDecodeError) as caught:
        raise error(f"{path}: cannot be read as YAML ({type(caught).__name__}){unreadable}") from None


def _new_file_mode() -> int:
    """The permissions of an ordinary new file under the process's umask (0644 under the common 022)."""
    mask = os.umask(0)  # the umask can only be read by setting it
    os.umask(mask)
    return 0o666 & ~mask


def _staged(path: Path, text: str) -> Path:
    """A temporary file beside `path` holding `text`, flushed to disk, with the permissions of an ordinary new
    file (mkstemp makes it 0600); OSError if the directory refuses it."""
    directory = path.parent if str(path.parent) else Path(".")
    handle, temporary = tempfile.mkstemp(prefix=f".{path.name}.", dir=directory)
    try:
        os.fchmod(handle, _new_file_mode())
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
            stream.flush()
            os.fsync(stream.fileno())
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return Path(temporary)


def write_atomically(path: Path, text: str) -> None:
    """Replaces `path` with `text` all at once: a reader sees the old file or the new, never a part.

    Raises OSError (the temporary file removed) when the directory refuses the write; an interrupt removes it
    too.
    """
    temporary = _staged(path, text)
    try:
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


def check_output(path: Path, inputs: Sequence[Path] = (), force: bool = False, kind: str = "") -> None:
    """Refuses, with an OutputError, an output that exists and is not a regular file, is a file the command
    read (note_read) or one of `inputs` (not read yet), exists without force, or lies in a directory that
    does not exist, or is one of the files note_kept keeps (unless the output is of the `kind` it takes)."""
    what, takes = _KEPT.get(path.resolve(), ("", ""))
    if what and not (takes and kind == takes):
        raise OutputError(f"{path} is one of {what}: write the output to another path")
    if path.exists():
        if not path.is_file():
            raise OutputError(f"{path} exists and is not a regular file (a directory, a device...): choose a file path")
        status = path.stat()
        if (status.st_dev, status.st_ino) in _READ or any(
            other.exists() and os.path.samefile(path, other) for other in inputs
        ):
            raise OutputError(f"{path} is an input of this command (a file it reads): write the output to another path")
        if not force:
            raise OutputError(f"{path} exists: choose another path or pass --force to replace it")
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise OutputError(f"{directory}: no such directory: create it or choose another path")


_PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,199}")


def plain_name(name: str, what: str) -> str:
    """`name`, or an OutputError when it is not a plain name: one file name, no directory (no '/', no
    '..'), so that everything named by it lands where its directory says. `what` names the option."""
    if not _PLAIN_NAME.fullmatch(name) or ".." in name:
        raise OutputError(
            f"{what} {name!r} is not a plain name: give letters, digits, '.', '_' or '-' (no '/', no '..', "
            "at most 200), and the directory with its own option"
        )
    return name


def output_directory(path: Path, what: str) -> Path:
    """`path`, a directory outputs may be written into once made (it or its nearest existing parent is a
    writable directory), or an OutputError saying why not. `what` names the option."""
    existing = path
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise OutputError(f"{what} {path}: {existing} is not a directory: choose a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise OutputError(f"{what} {path}: {existing} is not writable: choose a directory you may write in")
    return path


def write_outputs(
    outputs: Sequence[tuple[Path, str]], inputs: Sequence[Path] = (), force: bool = False, kind: str = ""
) -> None:
    """Writes every output, or none: all are checked (check_output, and two outputs are never one
    file), staged beside their paths, and only then renamed into place."""
    paths = [path for path, _ in outputs]
    if len({p.resolve() for p in paths}) < len(paths):
        raise OutputError(f"{', '.join(map(str, paths))}: two outputs are the same file: give each its own path")
    for path in paths:
        check_output(path, inputs, force, kind)
    staged: list[tuple[Path, Path]] = []
    try:
        for path, text in outputs:
            staged.append((_staged(path, text), path))
        while staged:
            path = staged[0][1]
            os.replace(*staged[0])
            staged.pop(0)
    except BaseException as error:  # an interrupt too: no temporary file is left behind
        for temporary, _ in staged:
            temporary.unlink(missing_ok=True)
        if isinstance(error, OSError):
            raise OutputError(
                f"{path}: cannot be written ({error.strerror}): free space or choose another path"
            ) from None
        raise

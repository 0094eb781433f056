"""A decoded document's fields (a YAML or JSON file's, a topic's), each read as its type or refused in one line
that names where the document came from, the field, and what to do."""

from __future__ import annotations

import math
from typing import Any, TypeGuard

from scara_cpa_ros.errors import ScaraCpaError


def is_number(value: object) -> TypeGuard[int | float]:
    """A finite number (not a bool)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def is_count(value: object) -> TypeGuard[int]:
    """A whole number >= 0 (not a bool)."""
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


class Fields:
    """The fields of `document` (a mapping, or it is refused), from `where`; a refusal is an `error` whose line
    ends with `hint` (what to do)."""

    def __init__(self, document: Any, where: str, error: type[ScaraCpaError], hint: str) -> None:
        self.document: dict[Any, Any] = document if isinstance(document, dict) else {}
        self.where, self.error, self.hint = where, error, hint

    def refuse(self, what: str) -> ScaraCpaError:
        """The error that says `what` is wrong (it names the field, and says what to do where the hint would not)."""
        return self.error(f"{self.where}: {what}")

    def required(self, key: str, hint: str | None = None) -> Any:
        if key not in self.document:
            raise self.refuse(f"field {key!r} is missing: {hint or self.hint}")
        return self.document[key]

    def number(self, value: Any, field: str) -> float:
        if not is_number(value):
            raise self.refuse(f"{field} is {value!r}, not a finite number: {self.hint}")
        return float(value)

    def optional_number(self, value: Any, field: str) -> float | None:
        return None if value is None else self.number(value, field)

    def count(self, value: Any, field: str) -> int:
        if not is_count(value):
            raise self.refuse(f"{field} is {value!r}, not a count: {self.hint}")
        return value

    def optional_count(self, value: Any, field: str) -> int | None:
        return None if value is None else self.count(value, field)

    def mapping(self, value: Any, field: str) -> dict[Any, Any]:
        if not isinstance(value, dict):
            raise self.refuse(f"{field} is not a mapping: {self.hint}")
        return value

    def text(self, key: str, default: str = "") -> str:
        value = self.document.get(key, default)
        if not isinstance(value, str):
            raise self.refuse(f"{key} is not text: {self.hint}")
        return value

    def texts(self, key: str) -> tuple[str, ...]:
        value = self.document.get(key) or []
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.refuse(f"{key} is not a list of text: {self.hint}")
        return tuple(value)

    def joint_key(self, key: Any, field: str) -> int:
        if not str(key).isdigit() or int(str(key)) < 1:
            raise self.refuse(f"{field} names {key!r}, not a joint number: {self.hint}")
        return int(str(key))

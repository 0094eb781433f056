"""Typed parameter sets: a frozen dataclass whose fields are a node's parameters, each with its default
and, for a number, its inclusive range (field metadata), read by the node's declaration and by
whoever starts it."""

from __future__ import annotations

import dataclasses
from typing import Any

_RANGE = "range"


def ranged(default: float, low: float, high: float) -> Any:
    """A numeric parameter's field: its default and its inclusive range [low, high]."""
    return dataclasses.field(default=default, metadata={_RANGE: (low, high)})


def parameter_range(field: dataclasses.Field[Any]) -> tuple[float, float] | None:
    """The inclusive range of a parameter's field; None when it has none (text, flags, lists)."""
    bounds = field.metadata.get(_RANGE)
    return None if bounds is None else (float(bounds[0]), float(bounds[1]))


def field_default(field: dataclasses.Field[Any]) -> Any:
    """A parameter's default, as its set declares it."""
    if field.default is dataclasses.MISSING and field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return field.default

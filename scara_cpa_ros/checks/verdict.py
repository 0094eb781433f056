"""A check's verdict: numbered clauses, each passed or failed with what was seen."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Clause:
    number: int
    title: str
    passed: bool
    seen: str

    def line(self) -> str:
        return f"{'PASS' if self.passed else 'FAIL'} {self.number}. {self.title}: {self.seen}"


def all_passed(clauses: Sequence[Clause]) -> bool:
    return all(c.passed for c in clauses)

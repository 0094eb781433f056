"""Bars on a terminal: the campaign's, one line updated in place (tqdm), plain lines when not a terminal; a long
computation's, said with its estimate before it runs on."""

from __future__ import annotations

import io
import os
import sys
import time
from typing import TYPE_CHECKING, Any, TextIO

from tqdm import tqdm

from scara_cpa_ros.status import Level

if TYPE_CHECKING:
    from scara_cpa_ros.nodes.monitor import StatusWatch

_BAR_FORMAT = "{desc}measured {n_fmt} of {total_fmt} {unit} |{bar}| {elapsed}{postfix}"
"""The sequencer's ETA (its postfix) rather than tqdm's rate: a stop's pace varies with its move."""


def counted(stops: int, sweeps: int) -> str:
    """What a campaign's progress counts: its stops, its continuous sweeps, or both."""
    return "sweeps" if not stops and sweeps else "stops and sweeps" if sweeps else "stops"


def _columns(stream: TextIO) -> int:
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (OSError, ValueError, io.UnsupportedOperation):
        return 0


class CampaignBar:
    """Stops measured and ETA; each WARN or ERROR of the node measuring them (the sequencer, the verifier)
    on a line of its own that stays."""

    def __init__(self, total: int, stream: TextIO | None = None, node: str = "sequencer", unit: str = "stops") -> None:
        self.stream = stream or sys.stdout
        self.total, self.unit = total, unit
        self.node = node
        self._prefix = "" if node == "sequencer" else f"{node}: "
        self._bar = None
        if self.stream.isatty():
            # A terminal that reports no width (some pseudo-terminals) gets a fixed one, not an empty bar.
            size = {} if _columns(self.stream) else {"ncols": 100, "nrows": 24}
            self._bar = tqdm(total=total, file=self.stream, dynamic_ncols=not size, unit=unit,
                             bar_format=_BAR_FORMAT, desc=self._prefix, **size)  # fmt: skip
        self._shown = ""

    def problem(self, level: Level, message: str) -> None:
        """A WARN or ERROR of the node: written above the bar, never overwritten by it."""
        line = f"{self.node} {level.name}: {message}"
        if self._bar is not None:
            self._bar.write(line, file=self.stream)
        else:
            print(line, file=self.stream, flush=True)

    def update(self, stop: int, total: int, eta_s: float | None) -> None:
        if self._bar is not None:
            self._bar.total = total
            self._bar.n = stop
            self._bar.set_postfix_str(f"ETA {eta_s:.0f} s" if eta_s is not None else "", refresh=False)
            self._bar.refresh()
            return
        eta = f", ETA {eta_s:.0f} s" if eta_s is not None else ""
        line = f"{self._prefix}measured {stop} of {total} {self.unit}{eta}"
        if line != self._shown:
            print(line, file=self.stream, flush=True)
            self._shown = line

    def show(self, watch: StatusWatch[Any]) -> None:
        """The node's WARN and ERROR lines since the last look, then its progress."""
        for level, message in watch.problems:
            self.problem(level, message)
        watch.problems.clear()
        if watch.last is None:
            self.update(0, self.total, None)
        else:
            self.update(*watch.last.progress)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None


LONG_S = 5.0
"""A computation expected to take longer than this says so, with its estimate, and shows its progress."""


class WorkBar:
    """A computation of `total` steps (or as many as its updates say) on stderr: after its first step, when
    the steps left will take longer than LONG_S, one line with the estimate, then a bar (on a terminal);
    nothing for short work."""

    def __init__(self, what: str, total: int, unit: str, stream: TextIO | None = None) -> None:
        self.what, self.total, self.unit = what, total, unit
        self.stream = stream or sys.stderr
        self._started = time.monotonic()
        self._bar: Any = None
        self._said = False
        self._tenths = -1
        """Without a terminal: the tenths of the work said so far on lines of their own (-1: not long work)."""

    def update(self, done: int, total: int | None = None) -> None:
        self.total = total if total is not None else self.total
        if not self._said and done >= 1:
            self._said = True
            estimate_s = (time.monotonic() - self._started) * self.total / done
            if estimate_s > LONG_S:
                print(f"{self.what}: {self.total} {self.unit}, about {estimate_s:.0f} s", file=self.stream, flush=True)
                if self.stream.isatty():
                    self._bar = tqdm(total=self.total, file=self.stream, unit=self.unit, leave=False)
                else:
                    self._tenths = 0
        if self._bar is not None:
            self._bar.n = min(done, self.total)
            self._bar.refresh()
        elif self._tenths >= 0 and 10 * done // self.total > self._tenths:
            self._tenths = 10 * done // self.total
            print(f"{self.what}: {10 * self._tenths} %", file=self.stream, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

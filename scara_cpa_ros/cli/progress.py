"""The campaign's progress on a terminal: one line updated in place (tqdm), plain lines when not a terminal."""

from __future__ import annotations

import io
import os
import sys
from typing import TYPE_CHECKING, Any, TextIO

from tqdm import tqdm

from scara_cpa_ros.status import Level

if TYPE_CHECKING:
    from scara_cpa_ros.nodes.monitor import StatusWatch

_BAR_FORMAT = "{desc}measured {n_fmt} of {total_fmt} stops |{bar}| {elapsed}{postfix}"
"""The sequencer's ETA (its postfix) rather than tqdm's rate: a stop's pace varies with its move."""


def _columns(stream: TextIO) -> int:
    try:
        return os.get_terminal_size(stream.fileno()).columns
    except (OSError, ValueError, io.UnsupportedOperation):
        return 0


class CampaignProgress:
    """Stops measured and ETA; each WARN or ERROR of the node measuring them (the sequencer, the verifier)
    on a line of its own that stays."""

    def __init__(self, total: int, stream: TextIO | None = None, node: str = "sequencer") -> None:
        self.stream = stream or sys.stdout
        self.total = total
        self.node = node
        self._prefix = "" if node == "sequencer" else f"{node}: "
        self._bar = None
        if self.stream.isatty():
            # A terminal that reports no width (some pseudo-terminals) gets a fixed one, not an empty bar.
            size = {} if _columns(self.stream) else {"ncols": 100, "nrows": 24}
            self._bar = tqdm(total=total, file=self.stream, dynamic_ncols=not size, bar_format=_BAR_FORMAT,
                             desc=self._prefix, **size)  # fmt: skip
        self._shown = ""

    def problem(self, level: Level, message: str) -> None:
        """A WARN or ERROR of the node: written above the progress line, never overwritten by it."""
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
        line = f"{self._prefix}measured {stop} of {total} stops" + (f", ETA {eta_s:.0f} s" if eta_s is not None else "")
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

"""The campaign's progress on a terminal (one line updated in place) and in a log (plain lines)."""

from __future__ import annotations

import io
import re

from scara_cpa_ros.cli.bars import CampaignBar
from scara_cpa_ros.status import Level


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def _screen(text: str) -> list[str]:
    """The lines a terminal keeps: each line's text after its last carriage return, escapes removed."""
    text = re.sub(r"\x1b\[[0-9;]*[A-Za-z]", "", text)
    return [line.rsplit("\r", 1)[-1].rstrip() for line in text.split("\n")]


def _run(stream: io.StringIO) -> None:
    bar = CampaignBar(5, stream)
    bar.update(1, 5, None)
    bar.update(2, 5, 12.0)
    bar.problem(Level.ERROR, "stopped: stop 3: the robot did not stop within 5 s")
    bar.update(2, 5, 12.0)
    bar.problem(Level.WARN, "measuring: stop 3: the tracker gave no answer; measuring again")
    bar.update(5, 5, 0.0)
    bar.close()


def test_on_a_terminal_the_progress_is_one_line_and_a_stall_stays_above_it():
    terminal = Terminal()
    _run(terminal)
    screen = [line for line in _screen(terminal.getvalue()) if line]
    error = "sequencer ERROR: stopped: stop 3: the robot did not stop within 5 s"
    warning = "sequencer WARN: measuring: stop 3: the tracker gave no answer; measuring again"
    assert screen.index(error) < screen.index(warning)  # the WARN comes after the ERROR, not over it
    assert screen[-1].startswith("measured 5 of 5 stops |") and screen[-1].endswith(", ETA 0 s")
    progress_lines = [line for line in screen if line.startswith("measured")]
    assert len(progress_lines) <= 3  # redrawn in place, not a line per update


def test_in_a_log_the_progress_is_plain_lines():
    log = io.StringIO()
    _run(log)
    assert log.getvalue().splitlines() == [
        "measured 1 of 5 stops",
        "measured 2 of 5 stops, ETA 12 s",
        "sequencer ERROR: stopped: stop 3: the robot did not stop within 5 s",
        "sequencer WARN: measuring: stop 3: the tracker gave no answer; measuring again",
        "measured 5 of 5 stops, ETA 0 s",
    ]

"""Ctrl-C and SIGTERM as a command's KeyboardInterrupt, and whether one came: raised in the middle of an import,
it may come out as another exception (rclpy's C extension wraps it in an ImportError)."""

from __future__ import annotations

import signal
import threading

received: list[int] = []
"""The signals that interrupted this command, in order."""


def _interrupt(signum: int, _frame: object) -> None:
    received.append(signum)
    raise KeyboardInterrupt


def make_interruptible() -> None:
    """Ctrl-C (SIGINT) is a KeyboardInterrupt even when the command was started with it ignored, as a
    script's background job is: `kill -INT` then stops a campaign as a terminal's Ctrl-C does. So is SIGTERM:
    every command ends as Ctrl-C ends it (a campaign's nodes stopped and its bag complete, an output's
    temporary file removed), exit 130."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, _interrupt)
        signal.signal(signal.SIGTERM, _interrupt)


def interrupted_by(error: BaseException) -> bool:
    """Whether `error` is the stop asked for: a KeyboardInterrupt, or anything but an exit raised after a signal
    came."""
    return isinstance(error, KeyboardInterrupt) or (bool(received) and not isinstance(error, SystemExit))

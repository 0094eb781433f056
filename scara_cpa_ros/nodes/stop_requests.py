"""The Ctrl-C and SIGTERM a node's process has received, kept from its start to its spin's end."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from types import FrameType

received: list[int] = []
"""The stop signals received so far, in order: the first asks the node to stop at its spin's next turn."""


def while_starting(signum: int, _frame: FrameType | None) -> None:
    """The handler while the node's modules are imported: it records and never raises. Raised there, an
    exception is reported as 'ignored' with a traceback when it lands in one of importlib's callbacks, or comes
    out as another exception (a RuntimeError of __set_name__), and the import goes on. A second signal ends the
    process at once: nothing is open yet."""
    received.append(signum)
    if len(received) > 1:
        os._exit(128 + received[0])


def while_running(signum: int, _frame: FrameType | None) -> None:
    """The handler while the node runs: the first stops the spin at its next turn, a second interrupts the
    callback under way (as a KeyboardInterrupt)."""
    received.append(signum)
    if len(received) > 1:
        raise KeyboardInterrupt


def handle(handler: Callable[[int, FrameType | None], None]) -> None:
    """Makes `handler` the one for SIGINT and SIGTERM."""
    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)

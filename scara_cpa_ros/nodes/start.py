"""Starts a node of the graph by its module name: a Ctrl-C (SIGINT) that comes while Python starts (the graph
holds it blocked until then) or while the node's modules are imported ends it quietly, exit 130, rather than
with a traceback in its log."""

from __future__ import annotations

import importlib
import signal
import sys
from types import FrameType

_stopped_by: list[int] = []
"""The signal that came while the node's modules were imported, if one did."""


def _quiet(signum: int, _frame: FrameType | None) -> None:
    _stopped_by.append(signum)
    raise SystemExit(128 + signum)


def main() -> int:
    signal.signal(signal.SIGINT, _quiet)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    node = sys.argv.pop(1)
    try:
        module = importlib.import_module(f"scara_cpa_ros.nodes.{node}")
    except BaseException:
        # The SystemExit raised in the middle of an import may come out as another exception (one raised
        # while a class is made comes out as a RuntimeError of __set_name__): still the quiet stop asked for.
        if _stopped_by:
            return 128 + _stopped_by[0]
        raise
    # nodes.base.run installs its own handler, the clean stop; until then a Ctrl-C is still the quiet exit.
    code: int = module.main()
    return code


if __name__ == "__main__":
    raise SystemExit(main())

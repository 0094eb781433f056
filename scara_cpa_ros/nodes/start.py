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
    # From here nodes.base.run takes a Ctrl-C as the clean stop it is (rclpy then installs its own handler).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    code: int = module.main()
    return code


if __name__ == "__main__":
    raise SystemExit(main())

"""Starts a node of the graph by its module name: a Ctrl-C (SIGINT) or SIGTERM that comes while Python starts
(the graph holds both blocked until then) or while the node's modules are imported ends it quietly once they
are, exit 128 + the signal, rather than with a traceback in its log."""

from __future__ import annotations

import importlib
import signal
import sys

from scara_cpa_ros.nodes import stop_requests


def main() -> int:
    stop_requests.handle(stop_requests.while_starting)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
    node = sys.argv.pop(1)
    module = importlib.import_module(f"scara_cpa_ros.nodes.{node}")
    if stop_requests.received:
        return 128 + stop_requests.received[0]
    # A signal from here until nodes.base.run has its handler is kept: the node then stops at once, cleanly.
    code: int = module.main()
    return code


if __name__ == "__main__":
    raise SystemExit(main())

"""A service call that asks again where its response was lost to DDS's discovery race."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

REASK_S = 5.0
"""How long a call waits for its response before it asks again."""


def call_asking_again(client: Any, request: Any, spin: Callable[[float], None], timeout_s: float) -> Any | None:
    """The response of the rclpy `client`'s service to `request` (None after `timeout_s`), spinning with `spin`
    (seconds) while it waits, and asking again every REASK_S where none came: a response is lost where the service
    sends it before it has matched this client's response reader (rmw_fastrtps waits 100 ms for the match,
    ros2/rmw_fastrtps#390 and #467; discovery takes longer on a loaded machine), and none would ever come. For a
    request that the service answers alike when asked twice."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        future = client.call_async(request)
        asked = time.monotonic()
        while not future.done() and time.monotonic() < min(asked + REASK_S, deadline):
            spin(0.05)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
    return None

"""Subscriptions emptied by a timer, or when their node asks, rather than woken by the executor: for topics of
100 Hz and more."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy.node import Node
from rclpy.qos import QoSProfile
from rclpy.subscription import Subscription

DRAIN_PERIOD_S = 0.05
"""How often the queues are emptied. The executor then wakes 20 times a second however fast messages
come: a wake-up costs about 0.8 ms on a 2 GHz Xeon (a plain rclpy node with a 100 Hz timer idles at 8 %
of a core, at 20 Hz at 1.8 %), a message taken from the queue a few microseconds. The subscriptions'
depth (1000 and more) holds 50 ms of a stream of up to 20 kHz."""

TOPIC_BUDGET_S = 0.1
"""How long a drain takes one topic's messages at most. A node slower than what comes (a loaded machine: the
identification node takes a joint state in about 0.2 ms on a 2 GHz Xeon, and /joint_states comes at 1.2 kHz at
time scale 12) would otherwise never leave the drain, its other callbacks (the plan, the sweeps' events, its
status) never run; what is left waits for the next drain, the queue's depth bounding what is lost."""

CLOSE_LIMIT_S = 5.0
"""How long the close drains at most: the queues' backlog taken (the recorder is stopped after the other nodes,
its publishers gone), within the graph's 10 s before a SIGTERM; a publisher that goes on does not hold it up."""

Taken = Callable[[str, Any, int], None]
"""Called with the topic, the message (or its serialized bytes, for a raw subscription) and its reception
time (the middleware's, ns)."""


class DrainedSubscriptions:
    """Subscriptions that live on a node no executor spins (a wake-up of the executor per message costs
    more than the message); `owner`'s timer takes every waiting message every `period_s`, or (None) `owner`
    calls drain when it needs them."""

    def __init__(
        self,
        owner: Node,
        taken: Taken,
        drained: Callable[[], None] | None = None,
        period_s: float | None = DRAIN_PERIOD_S,
    ) -> None:
        """`taken` is called with each message, `drained` (if given) once after each drain."""
        self.owner, self.taken, self.drained = owner, taken, drained
        self.reader: Node | None = rclpy.create_node(
            f"{owner.get_name()}_reader",
            namespace=owner.get_namespace(),
            context=owner.context,
            use_global_arguments=False,
            enable_rosout=False,
            start_parameter_services=False,
        )
        self.subscriptions: dict[str, Subscription] = {}
        self.timer = None if period_s is None else owner.create_timer(period_s, self.drain)

    def add(self, message_type: Any, topic: str, qos: QoSProfile, raw: bool = False) -> None:
        assert self.reader is not None, "a subscription added once ended"
        self.subscriptions[topic] = self.reader.create_subscription(message_type, topic, lambda _: None, qos, raw=raw)

    def drain(self) -> int:
        """The messages waiting on every subscription, in the order of the topics, each in its arrival order (for
        TOPIC_BUDGET_S at most a topic); how many were taken."""
        count = 0
        for topic, subscription in self.subscriptions.items():
            deadline = time.monotonic() + TOPIC_BUDGET_S
            with subscription.handle:
                while (taken := subscription.handle.take_message(subscription.msg_type, subscription.raw)) is not None:
                    message, info = taken
                    received = info.get("received_timestamp") or self.owner.get_clock().now().nanoseconds
                    self.taken(topic, message, received)
                    count += 1
                    if time.monotonic() > deadline:
                        break
        if self.drained is not None:
            self.drained()
        return count

    def close(self) -> None:
        """Takes what came since the last drain, drain after drain until the queues are empty or CLOSE_LIMIT_S
        has passed (nothing once the context is gone), then ends the reader."""
        deadline = time.monotonic() + CLOSE_LIMIT_S
        while self.drain() and time.monotonic() < deadline:
            pass
        self.end()

    def end(self) -> None:
        """Ends the reader and the timer, what waits in the queues left untaken; once."""
        if self.timer is not None:
            self.owner.destroy_timer(self.timer)
            self.timer = None
        if self.reader is not None:
            self.subscriptions.clear()
            self.reader.destroy_node()
            self.reader = None

"""player: replays a recorded bag onto the graph with its original timing, scaled by a rate."""

from __future__ import annotations

import time
from pathlib import Path

from scara_cpa_ros.bag.qos import matching_policies
from scara_cpa_ros.bag.reader import BagMessage, BagReader
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.graph.parameters import PlayerParameters
from scara_cpa_ros.nodes.base import ScaraCpaNode, run
from scara_cpa_ros.nodes.messages import message_class
from scara_cpa_ros.nodes.qos import subscription_qos

_MATCHED_FOR_S = 0.5
"""The subscribers found must stay matched this long: a node's endpoints are discovered one by one."""


class Player(ScaraCpaNode):
    """Publishes each recorded message as recorded (serialized), at its log time's offset / rate."""

    NODE_NAME = "player"

    def __init__(self) -> None:
        super().__init__()
        p = self.declare(PlayerParameters())
        if not p.bag:
            raise ScaraCpaError("parameter bag is empty: give the bag directory to replay (-p bag:=PATH)")
        self.bag = BagReader(Path(p.bag))
        wanted = {t for t in p.topics if t}
        topics = self.bag.topics
        unknown = wanted - set(topics)
        if unknown:
            raise ScaraCpaError(
                f"topics {', '.join(sorted(unknown))} are not in the bag: choose among {', '.join(topics)}"
            )
        self.selected = wanted or set(topics)
        self.publishers_by_topic = {
            name: self.create_publisher(
                message_class(meta["type"]), name, subscription_qos(*matching_policies(meta["offered_qos_profiles"]))
            )
            for name, meta in topics.items()
            if name in self.selected
        }
        self.rate = p.rate
        self.wait_s = p.wait_for_subscribers_s
        self.linger_s = p.linger_s
        self.messages = self.bag.messages(self.selected)
        self.started = time.monotonic()
        self.matched_since: float | None = None
        self.first_log_ns: int | None = None
        self.next_message: BagMessage | None = None
        self.published = 0
        self.end_time: float | None = None
        self.create_timer(0.001, self._tick)
        self.get_logger().info(f"replaying {self.bag.path} at rate {self.rate:g}: {', '.join(sorted(self.selected))}")

    def _tick(self) -> None:
        now = time.monotonic()
        if self.first_log_ns is None:
            if not self._ready_to_play(now):
                return
            self.started = now
        while True:
            if self.next_message is None:
                self.next_message = next(self.messages, None)
                if self.next_message is None:
                    self._finish(now)
                    return
                if self.first_log_ns is None:
                    self.first_log_ns = self.next_message.log_time_ns
            assert self.first_log_ns is not None  # set with the first message
            due = self.started + (self.next_message.log_time_ns - self.first_log_ns) * 1e-9 / self.rate
            if due > now:
                return
            self.publishers_by_topic[self.next_message.topic].publish(self.next_message.data)
            self.published += 1
            self.next_message = None

    def _ready_to_play(self, now: float) -> bool:
        """At once without wait_for_subscribers_s; else once every subscriber that the graph shows on
        the replayed topics (at least one) is matched, or when the wait is over."""
        if self.wait_s <= 0:
            return True
        subscribers = [len(self.get_subscriptions_info_by_topic(t)) for t in self.publishers_by_topic]
        matched = [pub.get_subscription_count() for pub in self.publishers_by_topic.values()]
        if sum(subscribers) and all(m >= s for m, s in zip(matched, subscribers, strict=True)):
            self.matched_since = self.matched_since or now
        else:
            self.matched_since = None
        waited = now - self.started
        if self.matched_since is not None and now - self.matched_since >= _MATCHED_FOR_S:
            self.get_logger().info(f"{sum(matched)} subscribers matched after {waited:.1f} s: replaying")
            return True
        if waited >= self.wait_s:
            self.get_logger().warning(f"waited {waited:.1f} s; {sum(matched)} subscribers matched: replaying")
            return True
        return False

    def _finish(self, now: float) -> None:
        if self.end_time is None:
            self.end_time = now
            self.get_logger().info(f"replayed {self.published} messages")
        # Stay a moment so that reliable subscribers receive the last messages.
        self.finished = now - self.end_time >= self.linger_s


def main(args: list[str] | None = None) -> int:
    return run(Player, args)


if __name__ == "__main__":
    raise SystemExit(main())

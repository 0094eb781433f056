"""player: replays a recorded bag onto the graph with its original timing, scaled by a rate."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from scara_cpa_ros.bag.reader import BagReader
from scara_cpa_ros.errors import ScaraCpaError
from scara_cpa_ros.nodes.common import message_class, run


def _qos(offered: list[dict[str, Any]]) -> QoSProfile:
    """The recorded publishers' QoS: reliable and transient-local when they all were."""
    reliable = bool(offered) and all(o.get("reliability") == "reliable" for o in offered)
    latched = bool(offered) and all(o.get("durability") == "transient_local" for o in offered)
    return QoSProfile(
        depth=1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


class Player(Node):
    """Publishes each recorded message as recorded (serialized), at its log time's offset / rate."""

    def __init__(self) -> None:
        super().__init__("player")
        defaults = {"bag": "", "rate": 1.0, "topics": [""], "wait_for_subscribers_s": 0.0, "linger_s": 1.0}
        p = {name: self.declare_parameter(name, value).value for name, value in defaults.items()}
        if not p["bag"]:
            raise ScaraCpaError("parameter bag is empty: give the bag directory to replay (-p bag:=PATH)")
        if float(p["rate"]) <= 0:
            raise ScaraCpaError(f"parameter rate is {p['rate']}: it must be positive")
        self.bag = BagReader(Path(p["bag"]))
        wanted = {t for t in p["topics"] if t}
        topics = self.bag.topics
        unknown = wanted - set(topics)
        if unknown:
            raise ScaraCpaError(
                f"topics {', '.join(sorted(unknown))} are not in the bag: choose among {', '.join(topics)}"
            )
        self.selected = wanted or set(topics)
        self.publishers_by_topic = {
            name: self.create_publisher(message_class(meta["type"]), name, _qos(meta["offered_qos_profiles"]))
            for name, meta in topics.items()
            if name in self.selected
        }
        self.rate = float(p["rate"])
        self.wait_s = float(p["wait_for_subscribers_s"])
        self.linger_s = float(p["linger_s"])
        self.messages = self.bag.messages(self.selected)
        self.started = time.monotonic()
        self.first_log_ns: int | None = None
        self.next_message = None
        self.published = 0
        self.finished = False
        self.end_time: float | None = None
        self.create_timer(0.001, self._tick)
        self.get_logger().info(f"replaying {self.bag.path} at rate {self.rate:g}: {', '.join(sorted(self.selected))}")

    def _tick(self) -> None:
        now = time.monotonic()
        if self.first_log_ns is None:
            matched = all(pub.get_subscription_count() > 0 for pub in self.publishers_by_topic.values())
            if not matched and now - self.started < self.wait_s:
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
            due = self.started + (self.next_message.log_time_ns - self.first_log_ns) * 1e-9 / self.rate
            if due > now:
                return
            self.publishers_by_topic[self.next_message.topic].publish(self.next_message.data)
            self.published += 1
            self.next_message = None

    def _finish(self, now: float) -> None:
        if self.end_time is None:
            self.end_time = now
            self.get_logger().info(f"replayed {self.published} messages")
        # Stay a moment so that reliable subscribers receive the last messages.
        self.finished = now - self.end_time >= self.linger_s


def main(args: list[str] | None = None) -> int:
    return run(Player, "player", args)


if __name__ == "__main__":
    raise SystemExit(main())

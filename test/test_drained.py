"""Drained subscriptions on real DDS: a node slower than what comes still leaves each drain, in order."""

from __future__ import annotations

import time

import pytest
from graph_helpers import probe_node

from scara_cpa_ros.nodes.drained import TOPIC_BUDGET_S, DrainedSubscriptions

COUNT = 400
TAKE_S = 0.002
"""What the test's node spends on each message: far slower than the publisher."""


@pytest.mark.timeout(120)
def test_a_node_slower_than_its_topic_leaves_each_drain_within_its_budget_and_takes_every_message_in_order(domain):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    qos = QoSProfile(depth=COUNT, reliability=ReliabilityPolicy.RELIABLE)
    taken: list[str] = []
    drains: list[int] = []

    def take(_topic: str, message: String, _received_ns: int) -> None:
        time.sleep(TAKE_S)
        taken.append(message.data)

    with probe_node(domain, "drained_test") as probe:
        drained = DrainedSubscriptions(probe.node, take, lambda: drains.append(len(taken)))
        drained.add(String, "/drained_test", qos)
        publisher = probe.node.create_publisher(String, "/drained_test", qos)
        assert probe.spin_until(lambda: publisher.get_subscription_count() == 1, 30)
        for k in range(COUNT):
            publisher.publish(String(data=str(k)))
        durations = []
        while len(taken) < COUNT / 2 and len(durations) < 10 * COUNT:
            started = time.monotonic()
            drained.drain()
            durations.append(time.monotonic() - started)
        drained.close()  # the backlog taken whole
    assert taken == [str(k) for k in range(COUNT)]
    assert max(durations) < TOPIC_BUDGET_S + 10 * TAKE_S, durations  # the budget, and the message under way
    assert len(drains) > (COUNT * TAKE_S) / (TOPIC_BUDGET_S + TAKE_S) - 1  # `drained` once after each drain
    assert drains == sorted(drains)


@pytest.mark.timeout(120)
def test_a_subscription_its_node_drains_waits_until_asked_and_once_ended_takes_nothing(domain):
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
    taken: list[tuple[str, int]] = []
    with probe_node(domain, "asked_test") as probe:
        drained = DrainedSubscriptions(probe.node, lambda _t, m, at: taken.append((m.data, at)), period_s=None)
        assert drained.timer is None
        drained.add(String, "/asked_test", qos)
        publisher = probe.node.create_publisher(String, "/asked_test", qos)
        assert probe.spin_until(lambda: publisher.get_subscription_count() == 1, 30)
        for k in range(5):
            publisher.publish(String(data=str(k)))
        probe.spin(0.5)
        assert taken == []  # no timer: nothing taken until the node asks
        assert probe.spin_until(lambda: drained.drain() >= 0 and len(taken) == 5, 10)
        assert [data for data, _ in taken] == ["0", "1", "2", "3", "4"]
        received = [at for _, at in taken]
        assert received == sorted(received) and received[-1] <= probe.node.get_clock().now().nanoseconds
        publisher.publish(String(data="after"))
        probe.spin(0.2)
        drained.end()
        drained.end()  # once: a second end does nothing
        assert drained.drain() == 0 and len(taken) == 5

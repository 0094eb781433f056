"""Bad data fed to a running identification node: set aside with a reason, the good points kept."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from graph_helpers import probe_node

from scara_cpa_ros.config import config_file
from scara_cpa_ros.data.points_csv import read_points_csv
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.paper import appendix_a_points
from scara_cpa_ros.sequencing.plan_file import with_campaign_id
from scara_cpa_ros.topics import (
    CALIBRATION_RESULT,
    CALIBRATION_STATUS,
    PLAN,
    SEQUENCER_SWEEP,
    TRACKER_POINT,
    TRACKER_STREAM,
    sweep_pose_topic,
)


@pytest.mark.timeout(180)
def test_the_identification_node_sets_bad_points_aside_and_keeps_running(domain, graph):
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PointStamped
    from sensor_msgs.msg import JointState, PointCloud2
    from std_msgs.msg import String

    from scara_cpa_ros.nodes.messages import to_stamp
    from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE, TIED

    # Pointed at another campaign's bag, as a restarted node would be at its own: it must refuse it.
    other = Path(__file__).resolve().parents[1] / "bags" / "paper_plan_campaign"
    graph.start("identification", {"method": "cpa", "recover_from": str(other)})
    with probe_node(domain, "bad_data_source") as probe:
        node = probe.node
        statuses, results = [], []
        node.create_subscription(DiagnosticArray, CALIBRATION_STATUS, lambda m: statuses.extend(m.status), RELIABLE)
        node.create_subscription(String, CALIBRATION_RESULT, lambda m: results.append(json.loads(m.data)), LATCHED)
        plan_pub = node.create_publisher(String, PLAN, LATCHED)
        point_pub = node.create_publisher(PointStamped, TRACKER_POINT, TIED)
        pose_pubs = {k: node.create_publisher(JointState, sweep_pose_topic(k), TIED) for k in (1, 2)}
        stream_pub = node.create_publisher(PointCloud2, TRACKER_STREAM, RELIABLE)
        sweep_pub = node.create_publisher(String, SEQUENCER_SWEEP, TIED)
        plan_pub.publish(String(data=with_campaign_id(config_file("paper_plan.yaml").read_text(), "test")))
        publishers = [*pose_pubs.values(), stream_pub, sweep_pub]
        assert probe.spin_until(lambda: all(p.get_subscription_count() for p in publishers), 30)
        torn = PointCloud2(width=1, point_step=32, row_step=32, data=bytes(7))  # not whole points
        torn.header.frame_id = "laser_tracker"
        stream_pub.publish(torn)
        stream_pub.publish(PointCloud2())  # an empty batch
        sweep_pub.publish(String(data="{not json"))

        points = read_points_csv(appendix_a_points())
        t0 = 1_000_000_000_000

        def reading(stamp, p, frame="laser_tracker"):
            message = PointStamped()
            message.header.stamp, message.header.frame_id = to_stamp(stamp), frame
            message.point.x, message.point.y, message.point.z = (float(c) for c in p)
            point_pub.publish(message)

        def pose(stamp, sweep, q):
            message = JointState(name=["joint1", "joint2"], position=[float(v) for v in q])
            message.header.stamp = to_stamp(stamp)
            pose_pubs[sweep].publish(message)

        moved = 5  # this point's pose says both joints moved: q2 off by 5 deg in joint 1's sweep
        for i, (sweep, q, p) in enumerate(zip(points.sweep, points.q, points.p_tracker, strict=True)):
            stamp = t0 + i * 1_000_000
            q = q + ([0.0, math.radians(5.0)] if i == moved else 0.0)
            reading(stamp, p)
            pose(stamp, int(sweep), q)
            if i == 10:
                reading(stamp, p + 1.0)  # the same stamp again
                reading(t0 - 5, [math.nan, 0.0, 0.0])  # a NaN coordinate (and out of order)
                reading(t0 + 999, p, frame="map")  # another frame
                pose(t0 + 7, 1, [0.0])  # too few joint values
                reading(t0 + 11, p)  # a reading no pose ever claims
        assert probe.spin_until(lambda: bool(results), 60), [s.message for s in statuses]
        probe.spin(0.5)
        messages = [s.message for s in statuses]
        result = results[0]
        assert graph.dead() == []

    def said(text):
        return any(text in m for m in messages)

    assert said("paper_plan_campaign is from another campaign (its plan differs; campaign ")
    assert said(", not test): not used")
    assert said("a second reading stamped 1000010000000 ns: the first is kept")
    assert said("reading at 999999999995 ns has non-finite coordinates: set aside")
    assert said("is in frame 'map', not 'laser_tracker': set aside")
    assert said("pose at 1000000000007 ns has 1 joint values, the robot 2: set aside")
    assert said("a stream batch of 7 bytes is not whole points of 32 bytes: set aside")
    assert said("a /sequencer/sweep message: not JSON")
    assert said(f"quarantined 1 points: in sweep 1, joint 2 moved by up to 5.000 deg (rows {moved + 1})")
    assert said("calibrated from 55 points; 1 readings without a pose not used")
    assert result["fit"]["points"] == 55 and len(result["quarantined"]) == 1
    good = points.select(np.arange(len(points)) != moved)
    expected = identify(good, "cpa").model.parameters
    for name, entry in result["parameters"].items():
        assert entry["value"] == pytest.approx(expected[name], abs=1e-12)

"""Each convention in its one home: stamps, frames, units, whole-file writes, QoS, the measure reply,
the plan's campaign-id header."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest
import yaml

from scara_cpa_ros.bag.qos import INFINITE_NS, matching_policies, offered_qos
from scara_cpa_ros.files import write_atomically, write_outputs
from scara_cpa_ros.frames import BASE_FRAME, TRACKER_FRAME
from scara_cpa_ros.identification.calibration_document import CalibrationDocument
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.model.vector_model import PRISMATIC, REVOLUTE
from scara_cpa_ros.sequencing.plan_file import campaign_id_of, paper_plan, plan_from_document, with_campaign_id
from scara_cpa_ros.stamps import stamp_ns, stamp_parts
from scara_cpa_ros.topics import measure_reply, measured_stamp_ns, sweep_of_pose_topic, sweep_pose_topic
from scara_cpa_ros.units import ANGLE_UNITS, LENGTH_UNITS, describe_joint_value, display_scales, joint_unit


class _Time:
    def __init__(self, sec: int, nanosec: int) -> None:
        self.sec, self.nanosec = sec, nanosec


@pytest.mark.parametrize("ns", [0, 1, 999_999_999, 1_000_000_000, 1_734_000_000_123_456_789])
def test_stamps_round_trip(ns):
    sec, nanosec = stamp_parts(ns)
    assert 0 <= nanosec < 1_000_000_000
    assert stamp_ns(_Time(sec, nanosec)) == ns


def test_stamps_of_rclpy_and_rosbags_messages():
    from builtin_interfaces.msg import Time
    from rosbags.typesys import Stores, get_typestore

    rosbags_time = get_typestore(Stores.ROS2_JAZZY).types["builtin_interfaces/msg/Time"](sec=12, nanosec=34)
    assert stamp_ns(Time(sec=12, nanosec=34)) == stamp_ns(rosbags_time) == 12_000_000_034


def test_frames_are_those_of_the_calibration_document(paper_points):
    document = CalibrationDocument.of(identify(paper_points, "cpa"), "test").encode()
    assert (
        document["frames"]
        == {"tracker": TRACKER_FRAME, "base": BASE_FRAME}
        == {
            "tracker": "laser_tracker",
            "base": "scara_base",
        }
    )


def test_units_and_display_scales():
    assert ANGLE_UNITS == {"deg": math.pi / 180, "rad": 1.0} and LENGTH_UNITS == {"mm": 1e-3, "m": 1.0}
    assert [joint_unit(t) for t in (REVOLUTE, PRISMATIC)] == ["deg", "mm"]
    np.testing.assert_allclose(display_scales((REVOLUTE, PRISMATIC)), [180 / math.pi, 1e3])
    assert describe_joint_value(math.radians(5), REVOLUTE) == "5.000 deg"
    assert describe_joint_value(1.2e-4, PRISMATIC) == "0.120 mm"


def test_a_whole_file_write_replaces_the_old_file(tmp_path):
    path = tmp_path / "file.yaml"
    path.write_text("old")
    write_atomically(path, "new")
    assert path.read_text() == "new" and [p.name for p in tmp_path.iterdir()] == ["file.yaml"]


def test_a_failed_whole_file_write_removes_its_temporary(tmp_path, monkeypatch):
    path = tmp_path / "file.yaml"
    path.write_text("old")

    def full_disk(*_args):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(OSError, match="No space left"):
        write_atomically(path, "new")
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["file.yaml"]


@pytest.mark.parametrize("write", ["atomically", "outputs"])
def test_an_interrupt_at_the_rename_leaves_no_temporary_file(write, tmp_path, monkeypatch):
    """Ctrl-C, or SIGTERM (cli.main makes it one), at the moment the temporary output exists (issue 26: it was
    left in 4 of 4 runs at SIGTERM)."""
    path, other = tmp_path / "file.yaml", tmp_path / "other.yaml"
    path.write_text("old")

    def interrupted(*_args):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", interrupted)
    with pytest.raises(KeyboardInterrupt):
        if write == "atomically":
            write_atomically(path, "new")
        else:
            write_outputs([(other, "a"), (path, "new")], force=True)
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["file.yaml"]


def test_qos_as_rosbag2_records_it():
    forever = {"sec": 9223372036, "nsec": 854775807}
    assert INFINITE_NS == 9223372036 * 1_000_000_000 + 854775807
    assert offered_qos(1000) == {
        "history": "keep_last",
        "depth": 1000,
        "reliability": "reliable",
        "durability": "transient_local",
        "deadline": forever,
        "lifespan": forever,
        "liveliness": "automatic",
        "liveliness_lease_duration": forever,
        "avoid_ros_namespace_conventions": False,
    }
    assert offered_qos(5, deadline_ns=1_500_000_000)["deadline"] == {"sec": 1, "nsec": 500_000_000}


def test_qos_is_reliable_or_latched_only_when_every_publisher_offers_it():
    latched, volatile = offered_qos(1), offered_qos(1, durability="volatile")
    best_effort = offered_qos(1, reliability="best_effort", durability="volatile")
    assert matching_policies([latched, latched]) == (True, True)
    assert matching_policies([latched, volatile]) == (True, False)
    assert matching_policies([latched, best_effort]) == (False, False)
    assert matching_policies([]) == (False, False)


def test_qos_of_an_rclpy_publisher():
    from scara_cpa_ros.nodes.qos import LATCHED, RELIABLE, offered_qos_of

    assert offered_qos_of(LATCHED)["durability"] == "transient_local"
    assert offered_qos_of(LATCHED)["depth"] == 1
    assert offered_qos_of(RELIABLE)["durability"] == "volatile"
    assert matching_policies([offered_qos_of(LATCHED), offered_qos_of(RELIABLE)]) == (True, False)


def test_the_measure_reply_carries_the_readings_stamp():
    assert measure_reply(1_734_000_000_123_456_789) == "measured stamp_ns=1734000000123456789"
    assert measured_stamp_ns(measure_reply(42)) == 42
    for other in ("beam break: no reading, measure again", "measured stamp_ns=", "measured stamp_ns=12 ns", ""):
        assert measured_stamp_ns(other) is None


def test_sweep_topics():
    assert sweep_pose_topic(3) == "/calibration/sweep_3/pose"
    assert sweep_of_pose_topic("/calibration/sweep_12/pose") == 12
    for other in ("/calibration/sweep_/pose", "/calibration/sweep_x/pose", "/laser_tracker/point"):
        assert sweep_of_pose_topic(other) is None


def test_the_campaign_id_header_keeps_the_plan_readable():
    text = (Path(__file__).resolve().parents[1] / "scara_cpa_ros" / "config" / "paper_plan.yaml").read_text()
    published = with_campaign_id(text, "0123abcd")
    assert published.splitlines()[0] == "# campaign_id: 0123abcd"
    assert campaign_id_of(published) == "0123abcd"
    assert campaign_id_of(text) is None
    plan, _ = plan_from_document(yaml.safe_load(published), Path("plan"))
    np.testing.assert_array_equal(plan.q, paper_plan().q)


def test_a_date_given_to_at_is_the_end_of_what_it_names():
    from scara_cpa_ros.cli.registry_commands import parse_date

    day_end = parse_date("2026-12-16T00:00:00.000000Z") - 1
    assert parse_date("2026-12-15") == parse_date("20261215") == day_end == parse_date("2026-W51-2")
    assert (
        parse_date("2026-W51") == parse_date("2026-12-20")
        and parse_date("2026-12-15T03:56Z") == parse_date("2026-12-15T03:57:00.000000Z") - 1
    )
    assert parse_date("2026-12-15T03:56:12Z") == parse_date("2026-12-15T03:56:13.000000Z") - 1
    assert parse_date("2026-12-15T03:56:12.25+01:00") == 1797303372250000000

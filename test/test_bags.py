"""Bags without a graph: the committed ones, bag tools, and bad bags named as such."""

import json
import shutil
from pathlib import Path

import pytest
import yaml
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.identification.identify import identify
from scara_cpa_ros.paper import appendix_a_points

BAGS = Path(__file__).resolve().parents[1] / "bags"
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.parametrize("name", ["paper_plan_campaign", "paper_appendix_a"])
def test_committed_bags_decode_completely(name):
    with Reader(BAGS / name) as reader:
        count = 0
        for connection, _, raw in reader.messages():
            TYPESTORE.deserialize_cdr(raw, connection.msgtype)
            count += 1
        assert count == reader.message_count


def test_committed_campaign_identifies_to_its_calibration():
    campaign = read_campaign(BAGS / "paper_plan_campaign")
    assert len(campaign.points) == 56 and not campaign.set_aside
    recorded = yaml.safe_load((BAGS / "paper_plan_campaign.calibration.yaml").read_text())
    result = identify(campaign.points, "vector")
    for name, value in result.model.parameters.items():
        # The calibration was published by the campaign's node: the same fit, converged to within 1e-9
        # (m, rad), a thousand times below any parameter's std.
        assert value == pytest.approx(recorded["parameters"][name]["value"], abs=1e-9)


def test_paper_bag_identifies_as_the_csv(scara_cpa, paper_points):
    run = scara_cpa("identify", BAGS / "paper_appendix_a", "--method", "cpa", "--json")
    assert run.code == 0
    from_csv = identify(paper_points, "cpa").model.parameters
    for name, entry in json.loads(run.out)["parameters"].items():
        assert entry["value"] == pytest.approx(from_csv[name], abs=1e-12)


def test_bag_info_and_from_csv(scara_cpa, tmp_path):
    bag = tmp_path / "paper"
    assert scara_cpa("bag", "from-csv", appendix_a_points(), bag).code == 0
    run = scara_cpa("bag", "info", bag)
    assert run.code == 0
    assert "Storage id:        mcap" in run.out and "Messages:          113" in run.out
    assert "Topic: /laser_tracker/point | Type: geometry_msgs/msg/PointStamped | Count: 56" in run.out
    run = scara_cpa("bag", "from-csv", appendix_a_points(), bag)
    assert run.code == 2 and "exists: choose another bag name" in run.err


@pytest.mark.parametrize("kept", [0.2, 0.41, 0.5, 0.67, 0.93])
def test_recover_truncated_bag(kept, scara_cpa, tmp_path):
    bag = tmp_path / "cut"
    shutil.copytree(BAGS / "paper_plan_campaign", bag)
    mcap = bag / "paper_plan_campaign.mcap"
    (bag / "metadata.yaml").unlink()
    data = mcap.read_bytes()
    mcap.write_bytes(data[: int(len(data) * kept)])
    run = scara_cpa("identify", bag)
    assert run.code == 2 and "no metadata.yaml" in run.err and "scara-cpa bag recover" in run.err
    run = scara_cpa("bag", "recover", bag)
    assert run.code == 0, run.err
    assert (bag / "paper_plan_campaign.mcap.interrupted").exists()
    with Reader(bag) as reader:
        total = yaml.safe_load((BAGS / "paper_plan_campaign" / "metadata.yaml").read_text())
        # Cut in the summary at the end, nothing is lost; cut earlier, the complete chunks are kept.
        assert 0 < reader.message_count <= total["rosbag2_bagfile_information"]["message_count"]
    assert scara_cpa("bag", "recover", bag).code == 2


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda _p: None, "no such bag directory"),
        (lambda p: p.mkdir(), "no metadata.yaml"),
        (lambda p: (p.mkdir(), (p / "metadata.yaml").write_text("x: 1\n")), "not a rosbag2 metadata file"),
    ],
)
def test_bad_bags_are_named(make, message, scara_cpa, tmp_path):
    bag = tmp_path / "bag"
    make(bag)
    run = scara_cpa("identify", bag) if bag.exists() else scara_cpa("export", bag, tmp_path / "x.csv")
    assert run.code == 2 and message in run.err and len(run.err.splitlines()) == 1


def test_a_bag_of_another_kind_is_not_identified(scara_cpa, tmp_path):
    bag = tmp_path / "other"
    shutil.copytree(BAGS / "paper_appendix_a", bag)
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())
    info = metadata["rosbag2_bagfile_information"]
    info["topics_with_message_count"] = [
        t for t in info["topics_with_message_count"] if t["topic_metadata"]["name"] != "/sequencer/plan"
    ]
    (bag / "metadata.yaml").write_text(yaml.safe_dump(metadata))
    run = scara_cpa("identify", bag)
    assert run.code == 2 and "has no /sequencer/plan: it is not a campaign recording" in run.err


def test_a_topic_of_an_unknown_type_is_left_aside(scara_cpa, tmp_path, monkeypatch):
    from graph_helpers import allocate_domain, release_domain
    from mcap.writer import Writer

    bag = tmp_path / "mixed"
    assert scara_cpa("bag", "from-csv", appendix_a_points(), bag).code == 0
    with (bag / "mixed_1.mcap").open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema("my_msgs/msg/Thing", "ros2msg", b"float64 value\n")
        channel = writer.register_channel("/thing", "cdr", schema, {"offered_qos_profiles": "[]"})
        writer.add_message(channel, 1, b"\x00\x01\x00\x00" + bytes(8), 1)
        writer.finish()
    (bag / "metadata.yaml").unlink()
    assert scara_cpa("bag", "recover", bag).code == 0
    run = scara_cpa("bag", "info", bag)
    assert "Topic: /thing | Type: my_msgs/msg/Thing | Count: 1" in run.out
    run = scara_cpa("identify", bag, "--method", "cpa", "--json")
    assert run.code == 0 and json.loads(run.out)["fit"]["points"] == 56
    domain = allocate_domain()
    try:
        # The player runs in this process: on a domain of its own, localhost only (restored after).
        monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
        monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
        run = scara_cpa("replay", bag, "--domain-id", domain)
    finally:
        release_domain(domain)
    assert run.code == 2
    assert run.err.strip().splitlines() == [
        "player: error: message type my_msgs/msg/Thing is not installed here: leave its topic out; "
        "see msg_docs/topics.md for its parameters"
    ]


def test_bag_from_csv_sets_aside_a_point_of_no_sweep_as_identify_does(scara_cpa, tmp_path):
    """A row of sweep 0 has no place in a plan: bag from-csv leaves it out with the warning identify gives the
    CSV, and the bag identifies as the CSV does."""
    lines = appendix_a_points().read_text().splitlines()
    points = tmp_path / "with sweep 0.csv"
    points.write_text("\n".join([lines[0], "0" + lines[1][1:], *lines[1:]]) + "\n")
    from_csv = scara_cpa("identify", points, "--json")
    set_aside = [line for line in from_csv.err.splitlines() if "leaves structure in the residuals" not in line]
    assert scara_cpa("bag", "from-csv", points, tmp_path / "bag").err.splitlines() == set_aside
    from_bag = scara_cpa("identify", tmp_path / "bag", "--json")
    assert from_csv.code == from_bag.code == 0 and "line 2 (sweep 0) set aside" in from_csv.err
    bag_parameters = json.loads(from_bag.out)["parameters"]
    for name, entry in json.loads(from_csv.out)["parameters"].items():
        assert bag_parameters[name]["value"] == pytest.approx(entry["value"], abs=1e-12)

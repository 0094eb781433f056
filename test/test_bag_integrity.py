"""Damaged bags: a bit flipped anywhere is refused (with the file and byte) or changes nothing; recovery keeps
the intact chunks; the campaign topics' types are checked before anything is decoded."""

from __future__ import annotations

import shutil
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.bag.mcap_records import read_records
from scara_cpa_ros.bag.reader import BagReader
from scara_cpa_ros.errors import BagError
from scara_cpa_ros.identification.identify import identify

BAGS = Path(__file__).resolve().parents[1] / "bags"


def _calibration(bag: Path) -> tuple:
    model = identify(read_campaign(bag).points, "cpa").model
    return tuple(model.parameters.items()), model.T_tracker_base.as_matrix().tobytes()


def _flipped_copy(name: str, offset: int, directory: Path) -> Path:
    bag = directory / name
    shutil.rmtree(bag, ignore_errors=True)
    shutil.copytree(BAGS / name, bag)
    mcap = bag / f"{name}.mcap"
    data = bytearray(mcap.read_bytes())
    data[offset] ^= 1 << (offset % 8)
    mcap.write_bytes(bytes(data))
    return bag


# The campaign bag (3 MB, 34 000 messages) takes 0.35 s a read: fewer flips, spread over the whole file.
@pytest.mark.parametrize(("name", "flips"), [("paper_appendix_a", 250), ("paper_plan_campaign", 40)])
def test_a_bit_flip_anywhere_is_refused_or_changes_nothing(name, flips, tmp_path):
    expected = _calibration(BAGS / name)
    size = (BAGS / name / f"{name}.mcap").stat().st_size
    outcomes: Counter[str] = Counter()
    for offset in np.unique(np.linspace(0, size - 1, flips).astype(int)):
        bag = _flipped_copy(name, int(offset), tmp_path)
        try:
            result = _calibration(bag)
        except BagError as error:
            assert "\n" not in str(error) and str(bag) in str(error), error
            outcomes["refused"] += 1
            continue
        assert result == expected, f"a bit flipped at byte {offset} changed the calibration and nothing said so"
        outcomes["unchanged"] += 1
    print(f"{name}: {size} bytes, {sum(outcomes.values())} single-bit flips: {dict(outcomes)}")
    assert outcomes["refused"] > 0


def _corrupt_chunk_copy(directory: Path) -> Path:
    """The campaign bag with one bit flipped inside the first chunk past the middle of the file (found from the
    file's chunk index, not by trying offsets: each try copies and reads 3 MB)."""
    from mcap.reader import make_reader

    mcap = BAGS / "paper_plan_campaign" / "paper_plan_campaign.mcap"
    with mcap.open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None
    chunk = min((c for c in summary.chunk_indexes if c.chunk_start_offset > mcap.stat().st_size // 2),
                key=lambda c: c.chunk_start_offset)  # fmt: skip
    bag = _flipped_copy("paper_plan_campaign", chunk.chunk_start_offset + chunk.chunk_length // 2, directory)
    assert read_records(bag / "paper_plan_campaign.mcap").corrupt
    return bag


def test_a_corrupt_chunk_is_named_by_file_and_byte(scara_cpa, tmp_path):
    bag = _corrupt_chunk_copy(tmp_path)
    offset = read_records(bag / "paper_plan_campaign.mcap").corrupt[0].offset
    for args in (("identify", bag), ("export", bag, tmp_path / "points.csv"), ("bag", "info", bag)):
        run = scara_cpa(*args)
        assert run.code == 2 and run.out == ""
        assert run.err.splitlines() == [
            f"scara-cpa: error: {bag / 'paper_plan_campaign.mcap'}: the chunk at byte {offset} holding "
            f"{read_records(bag / 'paper_plan_campaign.mcap').corrupt[0].messages} messages is corrupt (its CRC does "
            f"not hold): run scara-cpa bag recover {bag} to keep the intact chunks"
        ]
    assert not (tmp_path / "points.csv").exists()
    with pytest.raises(BagError, match="is corrupt"):
        read_campaign(bag, in_progress=True)  # as the identification node's recover_from reads it


def test_recover_keeps_the_intact_chunks_and_says_what_it_dropped(scara_cpa, tmp_path):
    bag = _corrupt_chunk_copy(tmp_path)
    lost = read_records(bag / "paper_plan_campaign.mcap").dropped
    run = scara_cpa("bag", "recover", bag)
    assert run.code == 0, run.err
    assert f"1 corrupt chunks left out ({lost} messages dropped)" in run.out
    total = len(read_records(BAGS / "paper_plan_campaign" / "paper_plan_campaign.mcap").messages)
    assert 0 < lost < total
    assert sum(1 for _ in BagReader(bag).messages()) == total - lost
    assert scara_cpa("bag", "recover", bag).err.endswith("the bag is complete: nothing to recover\n")


def test_campaign_topics_of_another_type_are_refused_before_decoding(tmp_path):
    from mcap.writer import Writer

    from scara_cpa_ros.bag.types import message_definition

    bag = tmp_path / "odd"
    shutil.copytree(BAGS / "paper_appendix_a", bag)
    mcap = bag / "paper_appendix_a.mcap"
    # The plan topic re-typed as a PointStamped: the same bytes would decode into nonsense.
    with mcap.open("wb") as stream:
        writer = Writer(stream)
        writer.start(profile="ros2", library="test")
        schema = writer.register_schema(
            "geometry_msgs/msg/PointStamped", "ros2msg", message_definition("geometry_msgs/msg/PointStamped").encode()
        )
        channel = writer.register_channel("/sequencer/plan", "cdr", schema)
        writer.add_message(channel, 1, b"\x00\x01\x00\x00" + bytes(40), 1)
        for topic in ("/laser_tracker/point", "/calibration/sweep_1/pose"):
            writer.register_channel(topic, "cdr", schema)
        writer.finish()
    metadata = (bag / "metadata.yaml").read_text()
    (bag / "metadata.yaml").write_text(metadata)
    with pytest.raises(BagError, match="/sequencer/plan carries geometry_msgs/msg/PointStamped, a campaign records"):
        read_campaign(bag)

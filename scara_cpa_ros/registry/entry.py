"""What the registry keeps of a calibration and of its campaign's bag, read and checked."""

from __future__ import annotations

import hashlib
import time
from pathlib import Path
from typing import Any

from scara_cpa_ros.bag.campaign import read_campaign
from scara_cpa_ros.bag.reader import BagReader, side_files
from scara_cpa_ros.bag.tracker import recorded_tracker
from scara_cpa_ros.errors import RegistryError
from scara_cpa_ros.files import read_text
from scara_cpa_ros.identification.calibration_file import read_calibration_document
from scara_cpa_ros.registry.records import CalibrationEntry
from scara_cpa_ros.robot import RobotDescription


def _bag_sha256(bag: BagReader) -> str:
    """One SHA-256 over the bag's MCAP files, in the order its metadata.yaml lists them."""
    digest = hashlib.sha256()
    for path in bag.files:
        with path.open("rb") as file:
            while chunk := file.read(1 << 20):
                digest.update(chunk)
    return digest.hexdigest()


def calibration_entry(
    calibration: Path, robot: RobotDescription, robot_path: Path, serial: str, bag: Path | None
) -> CalibrationEntry:
    """What the registry keeps of a calibration file, checked as every reader of a calibration checks it, and of
    its campaign's bag (its plan, campaign id, start, tracker, SHA-256; the pose test's document beside it)."""
    document = read_calibration_document(calibration)
    if document.model.joint_types != robot.joint_types:
        raise RegistryError(
            f"{calibration}: a calibration of a robot of joints {', '.join(document.model.joint_types)}, "
            f"{robot_path} describes {', '.join(robot.joint_types)}: give that robot's description"
        )
    facts: dict[str, Any] = {"campaign_id": None, "plan": None, "tracker": None, "bag_sha256": None, "iso9283": None}
    date_ns = time.time_ns()
    if bag is not None:
        campaign = read_campaign(bag, in_progress=True)
        _check_of_bag(calibration, document.campaign_id, bag, campaign.campaign_id)
        reader = BagReader(bag)
        verification = side_files(bag)[1]
        facts = {
            "campaign_id": campaign.campaign_id,
            "plan": campaign.plan_text,
            "tracker": recorded_tracker(reader),
            "bag_sha256": _bag_sha256(reader),
            "iso9283": read_text(verification) if verification.is_file() else None,
        }
        date_ns = int(reader.info.get("starting_time", {}).get("nanoseconds_since_epoch") or date_ns)
    return CalibrationEntry(
        serial=serial, robot_name=robot.name, robot_description=read_text(robot_path), document=read_text(calibration),
        method=document.method, points=document.fit.points if document.fit else 0,
        sigma_m=document.fit.sigma_m if document.fit else None, date_ns=date_ns,
        bag_path=None if bag is None else str(bag.resolve()), **facts,
    )  # fmt: skip


def _check_of_bag(calibration: Path, calibration_campaign: str | None, bag: Path, bag_campaign: str | None) -> None:
    """A calibration is recorded with a bag only if it names that bag's campaign: the registry would otherwise
    keep another campaign's plan, date and hash beside it."""
    if bag_campaign is None:
        raise RegistryError(f"--bag {bag}: its plan names no campaign (it was not recorded by a campaign): record "
                            "the calibration without --bag")  # fmt: skip
    if calibration_campaign is None:
        raise RegistryError(f"{calibration}: it names no campaign (identified from a points file, or by an earlier "
                            f"version), so it cannot be told to be of {bag}: identify the bag again (scara-cpa "
                            f"identify {bag} --output CAL.yaml), or record it without --bag")  # fmt: skip
    if calibration_campaign != bag_campaign:
        raise RegistryError(f"{calibration}: a calibration of campaign {calibration_campaign}, and {bag} is the bag of "
                            f"campaign {bag_campaign}: give the calibration's own bag")  # fmt: skip

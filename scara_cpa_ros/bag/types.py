"""Message types of bags: definitions and RIHS01 hashes from rosbags' Jazzy typestore, and CDR decoding."""

from __future__ import annotations

from functools import cache
from typing import Any

from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.store import Typestore

from scara_cpa_ros.errors import BagError


@cache
def jazzy_typestore() -> Typestore:
    return get_typestore(Stores.ROS2_JAZZY)


def _unknown(type_name: str) -> BagError:
    return BagError(f"message type {type_name} is not a ROS 2 Jazzy type known here: record standard types")


def message_definition(type_name: str) -> str:
    """The ros2msg text (with its dependencies) that Foxglove and rosbag2 decode the type with."""
    try:
        text, _ = jazzy_typestore().generate_msgdef(type_name, ros_version=2)
    except KeyError:
        raise _unknown(type_name) from None
    return text


def type_hash(type_name: str) -> str:
    try:
        return jazzy_typestore().hash_rihs01(type_name)
    except KeyError:
        raise _unknown(type_name) from None


def decode(data: bytes, type_name: str, corrupt: str = "the bag is corrupt") -> Any:
    """A CDR message as rosbags' typed object; a BagError, ending with `corrupt`, if it does not decode."""
    try:
        return jazzy_typestore().deserialize_cdr(data, type_name)
    except KeyError:
        raise _unknown(type_name) from None
    except Exception as error:  # rosbags raises assorted errors on corrupt CDR
        raise BagError(f"a {type_name} message does not decode ({type(error).__name__}): {corrupt}") from None

"""QoS as rosbag2's metadata version 9 records it, and the rule a recorder or player subscribes by."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from scara_cpa_ros.stamps import stamp_parts

INFINITE_NS = 2**63 - 1
"""rmw's infinite duration, as rosbag2 writes it (9223372036 s 854775807 ns)."""


def _duration(ns: int) -> dict[str, int]:
    sec, nsec = stamp_parts(ns)
    return {"sec": sec, "nsec": nsec}


def offered_qos(
    depth: int,
    reliability: str = "reliable",
    durability: str = "transient_local",
    history: str = "keep_last",
    deadline_ns: int = INFINITE_NS,
    lifespan_ns: int = INFINITE_NS,
    liveliness: str = "automatic",
    liveliness_lease_duration_ns: int = INFINITE_NS,
    avoid_ros_namespace_conventions: bool = False,
) -> dict[str, Any]:
    """One publisher's offered QoS, as an entry of metadata.yaml's `offered_qos_profiles`.

    The defaults are the graph's latched topics (reliable, transient-local, no deadline).
    """
    return {
        "history": history,
        "depth": int(depth),
        "reliability": reliability,
        "durability": durability,
        "deadline": _duration(deadline_ns),
        "lifespan": _duration(lifespan_ns),
        "liveliness": liveliness,
        "liveliness_lease_duration": _duration(liveliness_lease_duration_ns),
        "avoid_ros_namespace_conventions": bool(avoid_ros_namespace_conventions),
    }


def matching_policies(offered: Sequence[Mapping[str, Any]]) -> tuple[bool, bool]:
    """(reliable, transient_local) of a subscription that matches every one of these publishers:
    like rosbag2, each only when every publisher offers it (and there is at least one)."""
    reliable = bool(offered) and all(o.get("reliability") == "reliable" for o in offered)
    transient_local = bool(offered) and all(o.get("durability") == "transient_local" for o in offered)
    return reliable, transient_local

"""Stamps: nanoseconds since the epoch <-> the (sec, nanosec) pair of builtin_interfaces/Time."""

from __future__ import annotations

from typing import Protocol

NS_PER_S = 1_000_000_000


class Stamp(Protocol):
    """builtin_interfaces/Time as rclpy and rosbags both give it."""

    sec: int
    nanosec: int


def stamp_ns(stamp: Stamp) -> int:
    """The stamp in nanoseconds (rclpy's Time, rosbags' Time, or any object with sec and nanosec)."""
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def stamp_parts(ns: int) -> tuple[int, int]:
    """(sec, nanosec) of builtin_interfaces/Time for a time in nanoseconds; nanosec in [0, 1e9)."""
    return ns // NS_PER_S, ns % NS_PER_S

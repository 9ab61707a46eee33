"""Time conversions between float seconds, integer nanoseconds and ROS ``Time`` fields.

Stamps in this project are host-clock sample times (see docs/topics.md, "Clocks").
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

NS_PER_S = 1_000_000_000


def sec_nsec_to_ns(sec: int, nanosec: int) -> int:
    return int(sec) * NS_PER_S + int(nanosec)


def ns_to_sec_nsec(ns: int) -> tuple[int, int]:
    sec, nsec = divmod(int(ns), NS_PER_S)
    return sec, nsec


def s_to_ns(t_s: float) -> int:
    if not math.isfinite(t_s):
        raise ValueError(f"time is not finite: {t_s}")
    return round(t_s * NS_PER_S)


def s_to_ns_array(t_s: ArrayLike) -> NDArray[np.int64]:
    """Float seconds (a recording's own time base, say) -> integer nanoseconds, rounded."""
    return np.round(np.asarray(t_s, dtype=np.float64) * NS_PER_S).astype(np.int64)


def ns_to_s(ns: int) -> float:
    return ns / NS_PER_S


def format_stamp_s(ns: int) -> str:
    """Integer nanoseconds as exact decimal seconds (``1765752000.123456789``) for log lines: no
    float rounding, so a reader parsing the line gets the stamp back to the nanosecond."""
    sign = "-" if ns < 0 else ""
    sec, nsec = divmod(abs(int(ns)), NS_PER_S)
    return f"{sign}{sec}.{nsec:09d}"


class RosTime(Protocol):
    """What a ROS ``Time`` stamp (rclpy message or rosbags) has: ``sec`` and ``nanosec``."""

    @property
    def sec(self) -> int: ...

    @property
    def nanosec(self) -> int: ...


def stamp_to_ns(stamp: RosTime) -> int:
    """Nanoseconds of anything with ``sec`` and ``nanosec`` (rclpy or rosbags Time)."""
    return sec_nsec_to_ns(stamp.sec, stamp.nanosec)


def stamp_to_s(stamp: RosTime) -> float:
    return ns_to_s(stamp_to_ns(stamp))

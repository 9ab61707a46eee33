"""Building blocks shared by every converter: message-kind test, array fields, stamps, headers.

A builder takes its message classes as an argument (an rclpy class or a rosbags typestore
type); arrays are handed over the fast way for each (a NumPy array for rosbags, an
``array.array`` filled from bytes for rclpy, which would otherwise check every element in Python).
"""

from __future__ import annotations

import array
import math
from typing import Any

import numpy as np

from shoe_floor_ros.core.timebase import ns_to_sec_nsec


def is_rosbags(cls: Any) -> bool:
    """A rosbags typestore class (rclpy message classes have no ``__msgtype__``)."""
    return hasattr(cls, "__msgtype__")


def typed_array(rb: bool, values: Any, code: str, dtype: Any) -> Any:
    """``values`` as an array field: NumPy for rosbags, ``array.array(code)`` for rclpy."""
    a = np.ascontiguousarray(values, dtype=dtype).ravel()
    if rb:
        return a
    out = array.array(code)
    out.frombytes(a.tobytes())
    return out


def f64_array(rb: bool, values: Any) -> Any:
    return typed_array(rb, values, "d", np.float64)


def u8_array(rb: bool, values: Any) -> Any:
    return typed_array(rb, values, "B", np.uint8)


def time_msg(types: Any, ns: int) -> Any:
    sec, nsec = ns_to_sec_nsec(ns)
    return types.Time(sec=sec, nanosec=nsec)


def header_msg(types: Any, ns: int, frame_id: str) -> Any:
    return types.Header(stamp=time_msg(types, ns), frame_id=frame_id)


def finite_or_zero(v: float) -> float:
    """Published numbers are never NaN/Inf: a non-finite value becomes 0 (with a validity flag
    beside it in the message)."""
    return float(v) if math.isfinite(v) else 0.0

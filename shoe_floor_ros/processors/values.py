"""The core value of each topic a processor consumes: what its decoder makes of a message.

Offline, a stage hands these values to the next (no message is built and decoded back); live,
the node decodes the received message into the same value. One decoder per topic, shared by
every processor that reads it, so the decode policy exists once.
"""

from __future__ import annotations

from typing import Any

from shoe_floor_ros.core.interfaces import (
    CalibratedPsecrFrame,
    ContactPolygon,
    GridField,
    Stamped,
    StampedWrench,
)
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.friction import vision_slip_fraction
from shoe_floor_ros.msgconv.pressure import field_from_msg, polygon_from_contour, psecr_from_msg
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns, wrench_torque


def decode_wrench(msg: Any) -> StampedWrench:
    return StampedWrench(wrench_stamp_ns(msg), *wrench_force(msg), *wrench_torque(msg))


def decode_psecr(msg: Any) -> Stamped[CalibratedPsecrFrame]:
    return Stamped(stamp_to_ns(msg.header.stamp), psecr_from_msg(msg))


def decode_contour(msg: Any) -> Stamped[ContactPolygon]:
    return Stamped(stamp_to_ns(msg.header.stamp), polygon_from_contour(msg))


def decode_pressure_field(msg: Any) -> Stamped[GridField | None]:
    """A PressureField's field, ``None`` when the message is flagged not valid."""
    return Stamped(stamp_to_ns(msg.header.stamp), field_from_msg(msg) if msg.valid else None)


def decode_dots(msg: Any) -> Stamped[float | None]:
    """A DotField's slip-area fraction (``None`` when not usable)."""
    return Stamped(stamp_to_ns(msg.header.stamp), vision_slip_fraction(msg))

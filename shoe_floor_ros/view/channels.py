"""Foxglove channels of the viewer: relayed ROS topics (``cdr`` with their ``ros2msg`` schema),
rendered images (``foxglove.RawImage``), events (``foxglove.Log``) and JSON plot channels.

Every channel is a plain :class:`foxglove.Channel` that is logged encoded bytes, so the hub can
keep the last payload of each and send it again to a client that subscribes late.
"""

from __future__ import annotations

from typing import Any

import foxglove
from foxglove.messages import Log, LogLevel, RawImage, Timestamp

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.core.timebase import ns_to_sec_nsec

VIEW_PREFIX = "/view"
EVENTS_TOPIC = f"{VIEW_PREFIX}/events"
FLOOR_TOPIC = f"{VIEW_PREFIX}/floor"

RCOF_SCHEMA: dict[str, Any] = {
    "title": "shoe_floor_view.RcofVsCof",
    "type": "object",
    "description": "RCOF of one foot beside the floor's available COF (docs/view.md)",
    "properties": {
        "stamp_ns": {"type": "integer", "description": "RcofState.header.stamp [ns]"},
        "rcof": {"type": ["number", "null"], "description": "gated RCOF [-]; null outside the gate"},
        "valid": {"type": "boolean"},
        "normal_force_n": {"type": "number"},
        "shear_force_n": {"type": "number"},
        "stance_percent": {"type": "number"},
        "floor_cof": {"type": ["number", "null"], "description": "floor's static COF [-]"},
        "floor_mu_kinetic": {"type": ["number", "null"], "description": "floor's kinetic COF [-]"},
        "floor": {"type": "string", "description": "floor name"},
        "cof_source": {"type": "string", "description": "where floor_cof came from"},
    },
}

FLOOR_SCHEMA: dict[str, Any] = {
    "title": "shoe_floor_view.Floor",
    "type": "object",
    "properties": {
        "floor": {"type": "string"},
        "mu_static": {"type": ["number", "null"]},
        "mu_kinetic": {"type": ["number", "null"]},
        "source": {"type": "string"},
    },
}


def relay_channel(ctx: foxglove.Context, topic: str, msgtype: str) -> foxglove.Channel:
    """A ``cdr`` channel for a ROS topic; its schema is the full ``ros2msg`` definition (the
    message and every nested type, as rosbag2 stores it in MCAP). ValueError if unknown."""
    store = typestore()
    if msgtype not in store.fielddefs:
        raise ValueError(f"message type {msgtype!r} of {topic} is unknown to the typestore")
    text, _ = store.generate_msgdef(msgtype, ros_version=2)
    schema = foxglove.Schema(name=msgtype, encoding="ros2msg", data=text.encode())
    return foxglove.Channel(topic, schema=schema, message_encoding="cdr", context=ctx)


def typed_channel(ctx: foxglove.Context, topic: str, cls: Any) -> foxglove.Channel:
    """A protobuf channel of a well-known Foxglove schema (``RawImage``, ``Log``)."""
    return foxglove.Channel(topic, schema=cls.get_schema(), message_encoding="protobuf", context=ctx)


def json_channel(ctx: foxglove.Context, topic: str, schema: dict[str, Any]) -> foxglove.Channel:
    return foxglove.Channel(topic, schema=schema, context=ctx)


def stamp(ns: int) -> Timestamp:
    sec, nsec = ns_to_sec_nsec(ns)
    return Timestamp(sec, nsec)


def raw_image(rgb: Any, stamp_ns: int, frame_id: str) -> bytes:
    """An ``rgb8`` :class:`foxglove.messages.RawImage`, encoded."""
    h, w = rgb.shape[:2]
    return RawImage(timestamp=stamp(stamp_ns), frame_id=frame_id, width=w, height=h,
                    encoding="rgb8", step=3 * w, data=rgb.tobytes()).encode()


LEVELS = {"info": LogLevel.Info, "warning": LogLevel.Warning, "error": LogLevel.Error}


def log_entry(stamp_ns: int, level: str, name: str, message: str) -> bytes:
    """A :class:`foxglove.messages.Log`, encoded."""
    return Log(timestamp=stamp(stamp_ns), level=LEVELS[level], message=message, name=name).encode()

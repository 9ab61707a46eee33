"""FloorCondition message <-> :class:`~shoe_floor_ros.core.friction.floors.FloorCondition`.

``/floor/condition`` (docs/topics.md): header.stamp = when the condition took effect, frame "".
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

from shoe_floor_ros.core.friction.floors import FloorCondition
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.common import header_msg


def build_floor_condition(types: Any, fc: FloorCondition, stamp_ns: int) -> Any:
    return types.FloorCondition(header=header_msg(types, int(stamp_ns), ""), name=fc.name,
                                mu_static=float(fc.mu_static), mu_kinetic=float(fc.mu_kinetic),
                                source=fc.source)


def floor_from_msg(msg: Any) -> tuple[int, FloorCondition]:
    """(stamp_ns, condition); ValueError for a non-finite or non-positive COF."""
    return stamp_to_ns(msg.header.stamp), FloorCondition(
        str(msg.name), float(msg.mu_static), float(msg.mu_kinetic), str(msg.source))


def rclpy_floor_types() -> Any:
    from builtin_interfaces.msg import Time
    from shoe_floor_msgs.msg import FloorCondition as FloorConditionMsg
    from std_msgs.msg import Header

    return SimpleNamespace(FloorCondition=FloorConditionMsg, Header=Header, Time=Time)


def rosbags_floor_types() -> Any:
    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    return SimpleNamespace(FloorCondition=ts["shoe_floor_msgs/msg/FloorCondition"],
                           Header=ts["std_msgs/msg/Header"], Time=ts["builtin_interfaces/msg/Time"])

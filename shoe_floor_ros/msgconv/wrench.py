"""geometry_msgs/WrenchStamped <-> arrays and stamps (rclpy or rosbags messages alike).

Shared converter: any node or stage that reads ``ft/*/wrench`` or ``ft/total_wrench`` can use it.
"""

from __future__ import annotations

from types import SimpleNamespace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.common import header_msg


def wrench_stamp_ns(msg: Any) -> int:
    """``header.stamp`` in nanoseconds (host clock, docs/topics.md "Clocks")."""
    return stamp_to_ns(msg.header.stamp)


def wrench_force(msg: Any) -> tuple[float, float, float]:
    """``(F_x, F_y, F_z)`` in N."""
    f = msg.wrench.force
    return float(f.x), float(f.y), float(f.z)


def wrench_torque(msg: Any) -> tuple[float, float, float]:
    """``(T_x, T_y, T_z)`` in N m."""
    m = msg.wrench.torque
    return float(m.x), float(m.y), float(m.z)


def wrench_to_arrays(msg: Any) -> tuple[int, NDArray[np.float64], NDArray[np.float64]]:
    """``(stamp_ns, force[3], torque[3])``."""
    return wrench_stamp_ns(msg), np.array(wrench_force(msg)), np.array(wrench_torque(msg))


def build_wrench_stamped(types: Any, stamp_ns: int, frame_id: str, force: Any,
                         torque: Any = (0.0, 0.0, 0.0)) -> Any:
    """A WrenchStamped from classes ``types.WrenchStamped, .Wrench, .Vector3, .Header, .Time``.

    ``types`` may be any object with those attributes (see :func:`rosbags_geometry_types`).
    """
    V = types.Vector3
    return types.WrenchStamped(
        header=header_msg(types, stamp_ns, frame_id),
        wrench=types.Wrench(force=V(x=float(force[0]), y=float(force[1]), z=float(force[2])),
                            torque=V(x=float(torque[0]), y=float(torque[1]), z=float(torque[2]))))


def rosbags_geometry_types() -> Any:
    """The classes :func:`build_wrench_stamped` needs, from the rosbags typestore."""
    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    return SimpleNamespace(
        WrenchStamped=ts["geometry_msgs/msg/WrenchStamped"], Wrench=ts["geometry_msgs/msg/Wrench"],
        Vector3=ts["geometry_msgs/msg/Vector3"], Header=ts["std_msgs/msg/Header"],
        Time=ts["builtin_interfaces/msg/Time"])

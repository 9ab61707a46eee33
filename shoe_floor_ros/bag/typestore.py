"""A rosbags typestore (ROS 2 Jazzy) that knows the shoe_floor_msgs interfaces.

The .msg files are found by :func:`shoe_floor_ros.resources.msg_dir` (the installed
``share/shoe_floor_msgs/msg``, else the checkout's ``msg_defs/msg``).
"""

from __future__ import annotations

from functools import lru_cache

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from shoe_floor_ros.resources import MSG_PACKAGE, msg_dir

__all__ = ["MSG_PACKAGE", "msg_dir", "typestore"]


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """Jazzy typestore with every shoe_floor_msgs message registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict = {}
    for path in sorted(msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"{MSG_PACKAGE}/msg/{path.stem}"))
    store.register(types)
    return store

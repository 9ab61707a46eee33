"""A rosbags typestore (ROS 2 Jazzy) that knows the shoe_floor_msgs interfaces.

The .msg files are read from the installed package (``<prefix>/share/shoe_floor_msgs/msg``, found
through ``AMENT_PREFIX_PATH`` or this interpreter's prefix) or, in a source checkout, from
``msg_defs/msg``.
"""

from __future__ import annotations

import os
import sys
from functools import lru_cache
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

MSG_PACKAGE = "shoe_floor_msgs"


def msg_dir() -> Path:
    """Directory holding the shoe_floor_msgs .msg files."""
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes += [sys.prefix]
    for prefix in prefixes:
        cand = Path(prefix) / "share" / MSG_PACKAGE / "msg"
        if cand.is_dir():
            return cand
    src = Path(__file__).resolve().parents[2] / "msg_defs" / "msg"
    if src.is_dir():
        return src
    raise FileNotFoundError(
        f"{MSG_PACKAGE} .msg files not found (looked in AMENT_PREFIX_PATH, {sys.prefix}, {src})"
    )


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """Jazzy typestore with every shoe_floor_msgs message registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict = {}
    for path in sorted(msg_dir().glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"{MSG_PACKAGE}/msg/{path.stem}"))
    store.register(types)
    return store

"""Import rclpy message classes from ``pkg/msg/Type`` names (rosidl_runtime_py has no wheel)."""

from __future__ import annotations

import importlib
from functools import cache


@cache
def message_class(msgtype: str) -> type:
    try:
        pkg, kind, name = msgtype.split("/")
        return getattr(importlib.import_module(f"{pkg}.{kind}"), name)
    except (ValueError, ImportError, AttributeError) as exc:
        raise ValueError(f"unknown message type {msgtype!r}: {exc}") from None

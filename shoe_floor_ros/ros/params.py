"""Declare a node's parameters from a dataclass of defaults and read them back, validated.

A node's configuration is a plain dataclass in the core (no rclpy); this adapter declares one ROS
parameter per field (nested dataclass fields as ``group.field``), so a params file, ``ros2 param``
and the offline pipeline all see the same names and defaults.
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar, get_type_hints

from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node

from shoe_floor_ros.config import ConfigError, field_default

C = TypeVar("C")


def declare_config(node: Node, cls: type[C], prefix: str = "") -> C:
    """Declare every field of ``cls`` on ``node`` and build an instance from the values."""
    values: dict[str, Any] = {}
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        name = f"{prefix}{f.name}"
        ftype = hints[f.name]
        if dataclasses.is_dataclass(ftype):
            values[f.name] = declare_config(node, ftype, name + ".")  # type: ignore[arg-type]
            continue
        default = field_default(f)
        try:
            param = node.declare_parameter(
                name, list(default) if isinstance(default, tuple) else default)
        except (ParameterException, InvalidParameterTypeException,
                InvalidParameterValueException) as exc:
            raise ConfigError(f"node {node.get_fully_qualified_name()}: parameter {name!r} "
                              f"(default {default!r}): {exc}") from None
        val = param.value
        if isinstance(default, tuple):
            val = tuple(val) if val is not None else default
        values[f.name] = val
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"node {node.get_fully_qualified_name()}: bad parameter: {exc}") from None

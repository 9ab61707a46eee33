"""Declare a node's parameters from a dataclass of defaults and read them back, validated.

A node's configuration is a plain dataclass in the core (no rclpy); this adapter declares one ROS
parameter per field (nested dataclass fields as ``group.field``), so a params file, ``ros2 param``
and the offline pipeline all see the same names and defaults.

Live parameters: the fields a config class lists in ``LIVE_PARAMETERS`` (a ``ClassVar`` of dotted
names, e.g. the floor's COF) accept changes through the standard parameter services
(``rcl_interfaces/srv/SetParameters``, what ``ros2 param set`` calls). A change is validated by
building the config class with the new values (its ``__post_init__`` checks; a bad value is
refused with that reason), then written into the node's config object in place, so the core
sees it from the next sample (callbacks run on the node's single-threaded executor, between
samples), logged, and handed to the node's ``on_change`` hook (derived state, the floor topic).
Every other field is declared read-only with a description saying so.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Collection
from typing import Any, TypeVar, get_type_hints

from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.exceptions import (
    InvalidParameterTypeException,
    InvalidParameterValueException,
    ParameterException,
)
from rclpy.node import Node
from rclpy.parameter import Parameter

from shoe_floor_ros.config import ConfigError, config_from_dict, field_default, set_field

C = TypeVar("C")
#: ``on_change(changed)``: {parameter name: (old value, new value)} after a live change
ChangeHook = Callable[[dict[str, tuple[Any, Any]]], None]

READ_ONLY_TEXT = "read-only: fixed at start-up (set it in the params file and restart the node)"
LIVE_TEXT = "live: may be changed while the node runs (validated; used from the next sample)"


def live_parameters(cls: type) -> tuple[str, ...]:
    """The dotted names a config class declares safe to change at run time."""
    return tuple(getattr(cls, "LIVE_PARAMETERS", ()))


def declare_config(node: Node, cls: type[C], prefix: str = "",
                   live: Collection[str] | None = None, on_change: ChangeHook | None = None) -> C:
    """Declare every field of ``cls`` on ``node`` and build an instance from the values.

    ``live`` (default ``cls.LIVE_PARAMETERS``) names the fields that may change at run time;
    ``on_change`` is called after each accepted change."""
    live_set = set(live_parameters(cls) if live is None else live)
    names: dict[str, Any] = {}
    cfg = _declare(node, cls, prefix, live_set, names)
    unknown = live_set - set(names)
    if unknown:
        raise ConfigError(f"{cls.__name__}: live parameters {sorted(unknown)} are not fields")
    if live_set:
        LiveConfig(node, cls, cfg, prefix, {prefix + n for n in live_set}, on_change)
    return cfg


def _declare(node: Node, cls: type[C], prefix: str, live: set[str], names: dict[str, Any],
             rel: str = "") -> C:
    values: dict[str, Any] = {}
    hints = get_type_hints(cls)
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        name, rname = f"{prefix}{rel}{f.name}", f"{rel}{f.name}"
        ftype = hints[f.name]
        if dataclasses.is_dataclass(ftype):
            values[f.name] = _declare(node, ftype, prefix, live, names, rname + ".")  # type: ignore[arg-type]
            continue
        default = field_default(f)
        names[rname] = default
        doc = f.metadata.get("doc", "")
        desc = ParameterDescriptor(
            name=name, read_only=rname not in live,
            description=(f"{doc}; " if doc else "") + (LIVE_TEXT if rname in live else READ_ONLY_TEXT))
        try:
            param = node.declare_parameter(
                name, list(default) if isinstance(default, tuple) else default, desc)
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


def _get(cfg: Any, dotted: str) -> Any:
    for part in dotted.split("."):
        cfg = getattr(cfg, part)
    return cfg


def _flat(cfg: Any, rel: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in dataclasses.fields(cfg):
        v = getattr(cfg, f.name)
        if dataclasses.is_dataclass(v):
            out.update(_flat(v, f"{rel}{f.name}."))
        else:
            out[f"{rel}{f.name}"] = v
    return out


class LiveConfig:
    """The parameter-service side of a config object's live fields (see the module docstring)."""

    def __init__(self, node: Node, cls: type, cfg: Any, prefix: str, live: set[str],
                 on_change: ChangeHook | None) -> None:
        self.node, self.cls, self.cfg, self.prefix = node, cls, cfg, prefix
        self.live = live
        self.on_change = on_change
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._apply)

    def _mine(self, params: list[Parameter]) -> list[Parameter]:
        return [p for p in params if p.name in self.live]

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        mine = self._mine(params)
        if not mine:
            return SetParametersResult(successful=True)
        flat = _flat(self.cfg)
        for p in mine:
            rel = p.name[len(self.prefix):]
            flat[rel] = tuple(p.value) if isinstance(flat[rel], tuple) else p.value
        try:
            config_from_dict(self.cls, flat)
        except ConfigError as exc:
            reason = f"refused: {exc}"
            print(f"[params] {self.node.get_fully_qualified_name()} {reason}", flush=True)
            return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        changed: dict[str, tuple[Any, Any]] = {}
        for p in self._mine(params):
            rel = p.name[len(self.prefix):]
            old = _get(self.cfg, rel)
            new = tuple(p.value) if isinstance(old, tuple) else p.value
            if new != old:
                set_field(self.cfg, rel, new)
                changed[p.name] = (old, new)
        if not changed:
            return
        text = ", ".join(f"{k} {o!r} -> {n!r}" for k, (o, n) in changed.items())
        self.node.get_logger().info(f"live parameter change: {text} (from the next sample)")
        print(f"[params] {self.node.get_fully_qualified_name()} set {text}", flush=True)
        if self.on_change is not None:
            self.on_change(changed)

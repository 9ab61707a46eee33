"""ROS 2 parameter files (``ros__parameters`` YAML) read without rclpy.

The same files are handed to nodes with ``--ros-args --params-file``; this module lets the launcher,
the offline pipeline and the simulator read them too, with one clear error per problem.
"""

from __future__ import annotations

import dataclasses
import fnmatch
from pathlib import Path
from typing import Any, TypeVar, get_type_hints

import yaml

PARAMS_KEY = "ros__parameters"
C = TypeVar("C")


class ConfigError(ValueError):
    """A configuration file or value is wrong; the message names the file and the problem."""


def load_yaml(path: str | Path) -> Any:
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p}: config file not found")
    try:
        return yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(f"{p}:{where}: not valid YAML ({getattr(exc, 'problem', exc)})") from None


def load_params_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Node pattern (``/left/ft_driver``, ``/**``) -> flat parameter dict (nested keys joined by '.')."""
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: a ROS 2 params file maps node names to '{PARAMS_KEY}'")
    out: dict[str, dict[str, Any]] = {}
    for node, body in data.items():
        if not isinstance(body, dict) or PARAMS_KEY not in body:
            raise ConfigError(f"{path}: entry {node!r} has no '{PARAMS_KEY}' mapping")
        params = body[PARAMS_KEY] or {}
        if not isinstance(params, dict):
            raise ConfigError(f"{path}: {node!r}.{PARAMS_KEY} must be a mapping")
        out[_normalise(str(node))] = flatten(params)
    return out


def _normalise(node: str) -> str:
    return node if node.startswith("/") else "/" + node


def flatten(params: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    flat: dict[str, Any] = {}
    for key, val in params.items():
        name = f"{prefix}{key}"
        if isinstance(val, dict):
            flat.update(flatten(val, name + "."))
        else:
            flat[name] = val
    return flat


def node_params(params: dict[str, dict[str, Any]], fqn: str) -> dict[str, Any]:
    """Parameters that apply to node ``fqn`` (wildcards first, exact entries override)."""
    fqn = _normalise(fqn)
    merged: dict[str, Any] = {}
    for pattern, values in params.items():
        if pattern != fqn and matches(pattern, fqn):
            merged.update(values)
    merged.update(params.get(fqn, {}))
    return merged


def matches(pattern: str, fqn: str) -> bool:
    """Does node-name pattern ``pattern`` (rcl wildcards) match ``fqn``?"""
    # rcl semantics: '**' matches any number of tokens, '*' one token
    pat = pattern.replace("/**", "\0").replace("*", "[!/]*").replace("\0", "*")
    return fnmatch.fnmatchcase(fqn, pat)


def field_default(f: dataclasses.Field) -> Any:  # type: ignore[type-arg]
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    raise ConfigError(f"config field {f.name!r} has no default")


def set_field(cfg: Any, dotted: str, value: Any) -> None:
    """Set the (nested) config field ``a.b.c`` of a config dataclass to ``value``."""
    *path, last = dotted.split(".")
    for part in path:
        cfg = getattr(cfg, part)
    setattr(cfg, last, value)


def config_from_dict(cls: type[C], flat: dict[str, Any], prefix: str = "") -> C:
    """The offline twin of :func:`declare_config`: build ``cls`` from flat params-file values."""
    values: dict[str, Any] = {}
    hints = get_type_hints(cls)
    known = set()
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        name = f"{prefix}{f.name}"
        known.add(name)
        ftype = hints[f.name]
        if dataclasses.is_dataclass(ftype):
            values[f.name] = config_from_dict(ftype, flat, name + ".")  # type: ignore[arg-type]
        elif name in flat:
            default = field_default(f)
            val = flat[name]
            values[f.name] = tuple(val) if isinstance(default, tuple) else val
    try:
        return cls(**values)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{cls.__name__}: bad parameter: {exc}") from None

"""Scene files (``config/scenes/*.yaml``): schema, defaults and validation with clear errors.

A scene says who walks (subject), how (gait), on what (floor, sole), which sensors exist and which
effects run. Only the effects named in ``sensors`` and ``effects`` run (see
:mod:`shoe_floor_ros.sim.effects`). Every problem is reported as a :class:`SceneError` naming
the scene file and the key.

Schema (all keys optional except ``name``; units in the key names)::

    name: normal_dry_hard
    description: text
    seed: 1                          # every random draw derives from it
    feet: [left]                     # left and/or right
    steps: 2                         # stance phases per foot
    rate_hz: 100                     # sensor sample rate (SFI: all sensors at 100 Hz)
    start_stamp_ns: 1700000000000000000   # fixed epoch of the first sample (bit-identical bags)
    subject: {mass_kg: 80, speed_m_s: 1.3}
    gait: {kind: normal | delayed_slip | slip_and_stop | heel_slip (consistency checks)
           | contact_truth (independent truth, docs/validation.md), stance_s: auto, swing_s: auto}
    floor: {contaminant: dry | soap, mu_static: (Table 1), mu_dynamic: (Table 1)}
    sole: {thickness_m: 0.005, shore_a: 70}
    sensors: {ft: {}, psecr: {}, camera: {}}   # a sensor present = its effect runs
    effects:                          # list of names or {name: {params}}
      - pressure: {cell_size_m: 0.01}
      - friction: {}
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from shoe_floor_ros.core.friction.floors import TABLE_1_COF
from shoe_floor_ros.resources import scenes_dir
from shoe_floor_ros.topics import FEET

GAIT_KINDS = ("normal", "delayed_slip", "slip_and_stop", "heel_slip", "contact_truth")
SENSOR_EFFECTS = ("ft", "psecr", "camera")
DEFAULT_EPOCH_NS = 1_700_000_000_000_000_000


class SceneError(ValueError):
    """A scene is wrong; the message names the scene and the key."""


@dataclass(frozen=True)
class Subject:
    mass_kg: float = 80.0
    speed_m_s: float = 1.3


@dataclass(frozen=True)
class Gait:
    kind: str = "normal"
    stance_s: float | None = None      # None: from the walking speed (0.62 s at 1.3 m/s)
    swing_s: float | None = None       # None: 0.4 / 0.6 of the stance
    first_heel_strike_s: float = 0.1


@dataclass(frozen=True)
class Floor:
    contaminant: str = "dry"
    mu_static: float | None = None
    mu_dynamic: float | None = None

    @property
    def mu(self) -> tuple[float, float]:
        s, d = TABLE_1_COF[self.contaminant]
        return (s if self.mu_static is None else self.mu_static,
                d if self.mu_dynamic is None else self.mu_dynamic)


@dataclass(frozen=True)
class Sole:
    thickness_m: float = 0.005
    shore_a: float = 70.0


@dataclass(frozen=True)
class EffectDecl:
    name: str
    params: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Scene:
    name: str
    description: str = ""
    seed: int = 1
    feet: tuple[str, ...] = ("left",)
    steps: int = 2
    rate_hz: float = 100.0
    start_stamp_ns: int = DEFAULT_EPOCH_NS
    subject: Subject = Subject()
    gait: Gait = Gait()
    floor: Floor = Floor()
    sole: Sole = Sole()
    effects: tuple[EffectDecl, ...] = ()     # sensors first (ft, psecr, camera), then effects
    source: str = "<scene>"

    def effect(self, name: str) -> EffectDecl | None:
        for e in self.effects:
            if e.name == name:
                return e
        return None

    @property
    def effect_names(self) -> tuple[str, ...]:
        return tuple(e.name for e in self.effects)


def _check_keys(where: str, data: dict[str, Any], allowed: list[str]) -> None:
    for k in data:
        if k not in allowed:
            raise SceneError(f"{where}: unknown key {k!r} (known: {', '.join(allowed)})")


def _num(where: str, v: Any, *, positive: bool = True, allow_zero: bool = False) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise SceneError(f"{where}: must be a number, got {v!r}")
    f = float(v)
    if not math.isfinite(f):
        raise SceneError(f"{where}: must be finite, got {v!r}")
    if positive and (f < 0 or (f == 0 and not allow_zero)):
        raise SceneError(f"{where}: must be {'>= 0' if allow_zero else '> 0'}, got {v!r}")
    return f


def _section(src: str, data: dict[str, Any], key: str, cls: type) -> Any:
    raw = data.get(key) or {}
    where = f"{src}: {key}"
    if not isinstance(raw, dict):
        raise SceneError(f"{where}: must be a mapping, got {raw!r}")
    names = [f.name for f in dataclasses.fields(cls)]
    _check_keys(where, raw, names)
    vals: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if f.name not in raw or raw[f.name] is None:
            continue
        v = raw[f.name]
        if f.name in ("kind", "contaminant"):
            if not isinstance(v, str):
                raise SceneError(f"{where}.{f.name}: must be a string, got {v!r}")
            vals[f.name] = v
        else:
            vals[f.name] = _num(f"{where}.{f.name}", v, allow_zero=f.name == "first_heel_strike_s")
    return cls(**vals)


def _effects(src: str, key: str, raw: Any, sensors: bool) -> list[EffectDecl]:
    where = f"{src}: {key}"
    out: list[EffectDecl] = []
    if raw is None:
        return out
    if sensors:
        if not isinstance(raw, dict):
            raise SceneError(f"{where}: must map sensor names ({', '.join(SENSOR_EFFECTS)}) to "
                             f"their parameters, got {raw!r}")
        items = list(raw.items())
    else:
        if not isinstance(raw, list):
            raise SceneError(f"{where}: must be a list of effect names or {{name: params}}")
        items = []
        for e in raw:
            if isinstance(e, str):
                items.append((e, {}))
            elif isinstance(e, dict) and len(e) == 1:
                items.append(next(iter(e.items())))
            else:
                raise SceneError(f"{where}: entry {e!r} must be a name or a one-key mapping")
    for name, params in items:
        if params is True or params is None:
            params = {}
        if params is False:
            continue
        if not isinstance(params, dict):
            raise SceneError(f"{where}.{name}: parameters must be a mapping, got {params!r}")
        if sensors and name not in SENSOR_EFFECTS:
            raise SceneError(f"{where}: unknown sensor {name!r} (known: {', '.join(SENSOR_EFFECTS)})")
        if not sensors and name in SENSOR_EFFECTS:
            raise SceneError(f"{where}: {name!r} is a sensor: declare it under 'sensors'")
        out.append(EffectDecl(str(name), dict(params)))
    return out


def parse_scene(data: Any, source: str = "<scene>") -> Scene:
    """Validate a parsed YAML mapping into a :class:`Scene` (effect parameters are checked by
    the pipeline, which loads only the declared effects)."""
    from shoe_floor_ros.sim.effects import REGISTRY  # table only: imports no effect module

    if not isinstance(data, dict):
        raise SceneError(f"{source}: a scene is a mapping, got {type(data).__name__}")
    top = ["name", "description", "seed", "feet", "steps", "rate_hz", "start_stamp_ns", "subject",
           "gait", "floor", "sole", "sensors", "effects"]
    _check_keys(source, data, top)
    if "name" not in data or not isinstance(data["name"], str) or not data["name"]:
        raise SceneError(f"{source}: 'name' (a non-empty string) is required")
    seed = data.get("seed", 1)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SceneError(f"{source}: seed must be an integer >= 0, got {seed!r}")
    feet = data.get("feet", ["left"])
    if isinstance(feet, str):
        feet = [feet]
    if not isinstance(feet, list) or not feet or any(f not in FEET for f in feet) \
            or len(set(feet)) != len(feet):
        raise SceneError(f"{source}: feet must be a non-empty list of {FEET}, got {feet!r}")
    steps = data.get("steps", 2)
    if isinstance(steps, bool) or not isinstance(steps, int) or not 1 <= steps <= 1000:
        raise SceneError(f"{source}: steps must be an integer in 1..1000, got {steps!r}")
    rate = _num(f"{source}: rate_hz", data.get("rate_hz", 100.0))
    epoch = data.get("start_stamp_ns", DEFAULT_EPOCH_NS)
    if isinstance(epoch, bool) or not isinstance(epoch, int) or epoch < 0:
        raise SceneError(f"{source}: start_stamp_ns must be an integer >= 0, got {epoch!r}")
    subject = _section(source, data, "subject", Subject)
    gait = _section(source, data, "gait", Gait)
    if gait.kind not in GAIT_KINDS:
        raise SceneError(f"{source}: gait.kind {gait.kind!r} unknown (known: {', '.join(GAIT_KINDS)})")
    floor = _section(source, data, "floor", Floor)
    if floor.contaminant not in TABLE_1_COF:
        raise SceneError(f"{source}: floor.contaminant {floor.contaminant!r} unknown "
                         f"(known: {', '.join(TABLE_1_COF)})")
    ms, md = floor.mu
    if md > ms:
        raise SceneError(f"{source}: floor: mu_dynamic {md} > mu_static {ms}")
    sole = _section(source, data, "sole", Sole)
    if not 0 < sole.shore_a < 100:
        raise SceneError(f"{source}: sole.shore_a must be in (0, 100), got {sole.shore_a}")
    effects = (_effects(source, "sensors", data.get("sensors"), True)
               + _effects(source, "effects", data.get("effects"), False))
    seen: set[str] = set()
    for e in effects:
        if e.name not in REGISTRY:
            raise SceneError(f"{source}: effects: unknown effect {e.name!r} "
                             f"(known: {', '.join(sorted(REGISTRY))})")
        if e.name in seen:
            raise SceneError(f"{source}: effect {e.name!r} is declared twice")
        seen.add(e.name)
    return Scene(name=data["name"], description=str(data.get("description", "")), seed=seed,
                 feet=tuple(feet), steps=steps, rate_hz=rate, start_stamp_ns=epoch,
                 subject=subject, gait=gait, floor=floor, sole=sole, effects=tuple(effects),
                 source=source)


def resolve_scene_path(name_or_path: str | Path) -> Path:
    """A path, or a scene name looked up in ``config/scenes/<name>.yaml``."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    scenes = scenes_dir()
    cand = scenes / f"{name_or_path}.yaml"
    if cand.is_file():
        return cand
    known = sorted(q.stem for q in scenes.glob("*.yaml"))
    raise SceneError(f"scene {str(name_or_path)!r} not found (not a file; known scenes: "
                     f"{', '.join(known) or 'none'})")


def load_scene(name_or_path: str | Path) -> Scene:
    path = resolve_scene_path(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise SceneError(f"{path}: not valid YAML ({exc})") from None
    return parse_scene(data, str(path))

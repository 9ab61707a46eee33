"""Compose and run exactly the effects a scene declares.

Stages: the declared effects plus the base ``gait`` stage (always; it provides ``kinematics``).
Each stage declares the products it needs (required / optional) and provides; the pipeline orders
them by those dependencies (declaration order breaks ties) and fails, before anything runs, with a
message naming the effect and the missing input and which effects would provide it. Products are
per foot: ``products[foot][name]``; global products (camera) live under ``products["*"]``.
"""

from __future__ import annotations

import dataclasses
import time
import zlib
from dataclasses import dataclass, field
from types import ModuleType
from typing import Any

import numpy as np

from shoe_floor_ros.sim.effects import REGISTRY, load_effect, providers
from shoe_floor_ros.sim.gait import build_kinematics
from shoe_floor_ros.sim.scene import Scene, SceneError

GLOBAL = "*"


@dataclass
class SimContext:
    scene: Scene

    def rng(self, name: str, foot: str = "") -> np.random.Generator:
        """A generator seeded by the scene seed and a stable hash of ``name``/``foot``."""
        return np.random.default_rng([self.scene.seed, zlib.crc32(f"{name}/{foot}".encode())])


@dataclass
class Stage:
    name: str
    module: ModuleType | None      # None for the base gait stage
    params: Any
    required: tuple[str, ...]
    optional: tuple[str, ...]
    provides: tuple[str, ...]


@dataclass
class SimResult:
    scene: Scene
    products: dict[str, dict[str, Any]]
    order: list[str]
    timings_s: dict[str, float] = field(default_factory=dict)


def make_params(name: str, cls: type, raw: dict[str, Any], where: str) -> Any:
    """Build an effect's Params dataclass from scene values with clear errors."""
    names = [f.name for f in dataclasses.fields(cls)]
    for k in raw:
        if k not in names:
            raise SceneError(f"{where}: effect {name!r}: unknown parameter {k!r} "
                             f"(known: {', '.join(names)})")
    vals = {}
    for f in dataclasses.fields(cls):
        if f.name in raw:
            v = raw[f.name]
            if isinstance(v, list):
                v = tuple(v)
            vals[f.name] = v
    try:
        return cls(**vals)
    except (TypeError, ValueError) as exc:
        raise SceneError(f"{where}: effect {name!r}: {exc}") from None


def _gait_inputs(scene: Scene) -> tuple[str, ...]:
    return ("heel_dynamics",) if scene.gait.kind == "heel_slip" else ()


def build_stages(scene: Scene) -> list[Stage]:
    """The ordered stages of ``scene`` (imports only the declared effects' modules)."""
    stages = [Stage("gait", None, None, _gait_inputs(scene), (), ("kinematics",))]
    for decl in scene.effects:
        mod = load_effect(decl.name)
        params = make_params(decl.name, mod.Params, decl.params, scene.source)
        req, opt = mod.inputs(params)
        stages.append(Stage(decl.name, mod, params, tuple(req), tuple(opt),
                            REGISTRY[decl.name].provides))
    available = {p for s in stages for p in s.provides}
    for s in stages:
        for need in s.required:
            if need not in available:
                who = providers(need)
                hint = (f"declare {' or '.join(repr(w) for w in who)}" if who
                        else "no effect provides it")
                what = f"gait {scene.gait.kind!r}" if s.name == "gait" else f"effect {s.name!r}"
                raise SceneError(f"{scene.source}: {what} needs input {need!r}, which no declared "
                                 f"effect provides ({hint})")
    # topological order, stable in declaration order
    done: set[str] = set()
    order: list[Stage] = []
    pending = list(stages)
    while pending:
        for s in pending:
            deps = [d for d in s.required + s.optional if d in available]
            if all(d in done for d in deps):
                order.append(s)
                done.update(s.provides)
                pending.remove(s)
                break
        else:
            raise SceneError(f"{scene.source}: effects depend on each other in a cycle: "
                             f"{', '.join(s.name for s in pending)}")
    return order


def run_scene(scene: Scene) -> SimResult:
    """Run the declared pipeline; returns every product."""
    stages = build_stages(scene)
    ctx = SimContext(scene)
    products: dict[str, dict[str, Any]] = {f: {} for f in scene.feet}
    products[GLOBAL] = {}
    timings: dict[str, float] = {}
    for s in stages:
        t0 = time.perf_counter()
        if s.module is None:
            for f in scene.feet:
                products[f]["kinematics"] = build_kinematics(scene, f,
                                                             products[f].get("heel_dynamics"))
        else:
            s.module.run(ctx, s.params, products)
        timings[s.name] = time.perf_counter() - t0
    return SimResult(scene, products, [s.name for s in stages], timings)

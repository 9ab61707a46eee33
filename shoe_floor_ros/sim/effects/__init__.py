"""Effect registry: name -> module path and the products it provides.

This table imports no effect module. :func:`load_effect` imports an effect's module only when a
scene declares it, so an undeclared effect's code never runs (``test/test_sim_effects.py`` proves
it in a fresh interpreter). Each module defines ``NAME``, ``OUTPUTS``, a ``Params`` dataclass,
``inputs(params) -> (required, optional)`` and ``run(ctx, params, products)``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from types import ModuleType


@dataclass(frozen=True)
class EffectSpec:
    module: str
    provides: tuple[str, ...]
    summary: str


_P = "shoe_floor_ros.sim.effects."
REGISTRY: dict[str, EffectSpec] = {
    "heel_contact": EffectSpec(_P + "heel_contact", ("heel_dynamics",),
                               "MOS visco-elastic heel contact and heel-slip dynamics"),
    "wear": EffectSpec(_P + "wear", ("sole_wear",),
                       "WEAR Archard wear of the outsole after a sliding distance"),
    "pressure": EffectSpec(_P + "pressure", ("pressure",),
                           "true normal-load field (SFI Eq. 1-2 forward model)"),
    "contact_pressure": EffectSpec(_P + "contact_pressure", ("pressure",),
                                   "truth model's load / shear fields (gait contact_truth)"),
    "friction": EffectSpec(_P + "friction", ("friction",),
                           "true friction / slip field (SFI beam-spring solver)"),
    "ft": EffectSpec(_P + "ft", ("ft",), "forefoot / hindfoot 6-DOF F/T sensors and total wrench"),
    "psecr": EffectSpec(_P + "psecr", ("psecr",), "32-unit PSECR array sampled from the true field"),
    "camera": EffectSpec(_P + "camera", ("camera",), "floor camera frames (PNG, downscaled)"),
    "sensor_noise": EffectSpec(_P + "sensor_noise", ("sensor_noise",),
                               "Gaussian noise on the F/T and PSECR readings"),
    "packet_faults": EffectSpec(_P + "packet_faults", ("packet_faults",),
                                "dropped samples and dead / saturated PSECR units"),
}


def providers(product: str) -> list[str]:
    """Effects that provide ``product`` (for error messages)."""
    return sorted(n for n, s in REGISTRY.items() if product in s.provides)


def load_effect(name: str) -> ModuleType:
    """Import the effect's module (only ever called for declared effects)."""
    mod = importlib.import_module(REGISTRY[name].module)
    if getattr(mod, "NAME", None) != name:
        raise RuntimeError(f"effect module {mod.__name__} does not define NAME = {name!r}")
    return mod

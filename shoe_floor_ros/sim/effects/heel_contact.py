"""Effect ``heel_contact``: MOS visco-elastic heel contact and heel-slip dynamics.

Provides ``heel_dynamics`` (a :class:`~shoe_floor_ros.sim.heel_contact.HeelSlipResult` per foot),
which the ``heel_slip`` gait uses for the first ``duration_s`` of every stance. COF_A defaults to
the floor's dynamic COF and CMV_x to the subject's walking speed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from shoe_floor_ros.sim.heel_contact import HeelSlipParams, simulate_heel_slip

NAME = "heel_contact"
OUTPUTS = ("heel_dynamics",)


@dataclass(frozen=True)
class Params:
    cof_a: float | None = None            # None: the floor's mu_dynamic
    cm_velocity_m_s: float | None = None  # None: subject speed
    dt_s: float = 1.0e-4                  # integration step (bench knob)
    duration_s: float = 0.4
    lead_time_s: float = HeelSlipParams.lead_time_s
    heel_speed_ratio: float = HeelSlipParams.heel_speed_ratio

    def __post_init__(self) -> None:
        if not (self.dt_s > 0 and self.duration_s > 0):
            raise ValueError("dt_s and duration_s must be > 0")


def inputs(params: Params) -> tuple[tuple[str, ...], tuple[str, ...]]:
    return (), ()


def heel_params(ctx: Any, params: Params) -> HeelSlipParams:
    sc = ctx.scene
    return HeelSlipParams(
        cof_a=sc.floor.mu[1] if params.cof_a is None else float(params.cof_a),
        cm_velocity_m_s=(sc.subject.speed_m_s if params.cm_velocity_m_s is None
                         else float(params.cm_velocity_m_s)),
        body_mass_kg=sc.subject.mass_kg, dt_s=params.dt_s, duration_s=params.duration_s,
        lead_time_s=params.lead_time_s, heel_speed_ratio=params.heel_speed_ratio)


def run(ctx: Any, params: Params, products: dict[str, dict[str, Any]]) -> None:
    res = simulate_heel_slip(heel_params(ctx, params))
    for foot in ctx.scene.feet:
        products[foot]["heel_dynamics"] = res

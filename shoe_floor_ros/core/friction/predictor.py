"""Slip predictor of one foot: pressure field + total wrench (+ dot slip fraction) -> friction
state and alerts. The core of the ``slip_predictor`` node and of the offline ``slip`` stage.

SFI Sec. 3.2 (beam-spring network, Algorithm 1) and Sec. 4 (onset, termination, partial
slip). The friction demand is the horizontal part (F_x, F_y) of the total ground reaction on the
shoe; the contact frame B is taken as aligned with the shoe frame (its small heading is not in
the PressureField message).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

from shoe_floor_ros.core import checks
from shoe_floor_ros.core.friction.alerts import Alert, AlertConfig, Evidence, SlipAlertMachine
from shoe_floor_ros.core.friction.material import SoleMaterial, shore_a_to_youngs_pa
from shoe_floor_ros.core.friction.network import build_network
from shoe_floor_ros.core.friction.solver import (
    FrictionResult,
    FrictionSolverConfig,
    StatefulFrictionSolver,
    solve_ramp_frame,
    warm_up,
)
from shoe_floor_ros.core.interfaces import BadInputError, GridField
from shoe_floor_ros.core.rcof.rcof import UnloadingGate, rcof_gated  # gated RCOF (MODELS Sec. 4)


@dataclass
class SoleConfig:
    shore_a: float = 70.0              # SFI: hard sole PU 70A (soft: neoprene 30A)
    thickness_m: float = 0.005         # hard 5 mm (soft 10 mm)
    youngs_pa: float = 0.0             # > 0 overrides Gent's relation from shore_a

    def material(self) -> SoleMaterial:
        e = self.youngs_pa if self.youngs_pa > 0 else shore_a_to_youngs_pa(self.shore_a)
        return SoleMaterial(e, self.thickness_m)


@dataclass
class SlipPredictorConfig:
    #: safe to change while running (the live node's parameter services; :meth:`SlipPredictor.reconfigure`)
    LIVE_PARAMETERS: ClassVar[tuple[str, ...]] = (
        "mu_static", "mu_dynamic", "rcof_gate_n", "unloading_fraction",
        "alerts.partial_on_fraction", "alerts.partial_off_fraction",
        "alerts.termination_stick_fraction", "alerts.debounce_samples")

    foot: str = ""                     # "" = from the node namespace (core default "left")
    mode: str = "stateful"             # "stateful" (live) or "ramp" (SFI Algorithm 1 per frame)
    mu_static: float = 1.05            # available COF while sticking (SFI Table 1, dry)
    mu_dynamic: float = 0.75           # ... while sliding
    spring_scale: float = 1.0          # k_e / k_b
    beam_cell_size_m: float = 0.0      # 0: one beam per pressure-grid cell
    min_normal_force_n: float = 20.0   # below: no contact, the model is not run
    rcof_gate_n: float = 50.0
    unloading_fraction: float = 0.3    # no new warning / onset below this x stance peak F_z (0 = off)
    fused: bool = True                 # also run core.friction.fused on every wrench (SOURCE_FUSED)
    pair_tolerance_s: float = 0.006    # pressure field <-> wrench stamp matching
    sole: SoleConfig = field(default_factory=SoleConfig)
    solver: FrictionSolverConfig = field(default_factory=FrictionSolverConfig)
    alerts: AlertConfig = field(default_factory=AlertConfig)

    def __post_init__(self) -> None:
        if self.mode not in ("stateful", "ramp"):
            raise ValueError(f"mode must be stateful or ramp, got {self.mode!r}")
        checks.positive(self, "mu_static", "mu_dynamic")
        UnloadingGate(self.unloading_fraction)  # validates it


@dataclass
class Counters:
    frames: int = 0
    solved: int = 0
    no_contact: int = 0
    bad_input: int = 0
    unconverged: int = 0
    unpaired: int = 0
    last_error: str = ""


class SlipPredictor:
    """Stateful per-foot predictor (one instance per foot)."""

    def __init__(self, cfg: SlipPredictorConfig | None = None) -> None:
        self.cfg = cfg or SlipPredictorConfig()
        self.material = self.cfg.sole.material()
        self.solver = StatefulFrictionSolver(self.cfg.solver)
        self.machine = SlipAlertMachine(self.cfg.foot or "left", self.cfg.alerts, self.cfg.mu_static,
                                        self.cfg.mu_dynamic)
        self.counters = Counters()
        self.unloading = UnloadingGate(self.cfg.unloading_fraction)
        warm_up(self.cfg.solver.backend)

    def reconfigure(self) -> None:
        """Take up changed live fields of :attr:`cfg` (``LIVE_PARAMETERS``) from the next sample."""
        self.machine.cfg = self.cfg.alerts
        self.machine.mu_static, self.machine.mu_dynamic = self.cfg.mu_static, self.cfg.mu_dynamic
        self.unloading.fraction = self.cfg.unloading_fraction

    def _bad(self, msg: str) -> None:
        self.counters.bad_input += 1
        self.counters.last_error = msg

    def update(self, stamp_ns: int, pressure: GridField | None, fx_n: float, fy_n: float,
               fz_n: float, vision_slip_fraction: float | None = None
               ) -> tuple[FrictionResult | None, list[Alert]]:
        """One synchronised sample. Bad input is counted and dropped (returns ``(None, [])``)."""
        c = self.counters
        c.frames += 1
        if not (math.isfinite(fx_n) and math.isfinite(fy_n) and math.isfinite(fz_n)):
            self._bad("non-finite wrench")
            return None, []
        if vision_slip_fraction is not None and not math.isfinite(vision_slip_fraction):
            vision_slip_fraction = None
        rcof, rcof_ok = rcof_gated(fx_n, fy_n, fz_n, self.cfg.rcof_gate_n)
        res: FrictionResult | None = None
        if pressure is not None and fz_n >= self.cfg.min_normal_force_n and pressure.mask.any():
            try:
                net = build_network(pressure, self.material, self.cfg.spring_scale,
                                    self.cfg.beam_cell_size_m or None, self.cfg.solver.backend)
                if net.n_beams == 0 or net.total_normal_n <= 0.0:
                    raise BadInputError("pressure field carries no load")
                mu = self.machine.mu
                if self.cfg.mode == "ramp":
                    res = solve_ramp_frame(net, fx_n, fy_n, mu, self.cfg.solver)
                else:
                    res = self.solver.step(net, fx_n, fy_n, mu)
            except (BadInputError, ValueError) as exc:
                self._bad(str(exc))
                return None, []
            c.solved += 1
            if not res.converged:
                c.unconverged += 1
        elif fz_n < self.cfg.min_normal_force_n:
            c.no_contact += 1
            self.solver.reset()
            self.machine.reset()
            self.unloading.reset()
            return None, []
        unloading = self.unloading.update(fz_n)
        frac = None
        if res is not None:
            frac = (res.slip_load_fraction if self.cfg.alerts.fraction_basis == "load"
                    else res.slip_fraction)
        ev = Evidence(stamp_ns,
                      None if res is None else res.global_slip, frac,
                      rcof, rcof_ok, vision_slip_fraction,
                      fz_n >= self.cfg.rcof_gate_n and not unloading)
        return res, self.machine.update(ev)

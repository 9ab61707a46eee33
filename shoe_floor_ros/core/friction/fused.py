"""Fused slip detector from the total wrench: evidence that does not need the exact COF, an online
COF estimate from confirmed slides, margin and debounce (docs/validation.md).

Per foot, one sample at a time (``update(stamp_ns, fx, fy, fz)``, shoe frame, ground reaction):

- ``rcof``: RCOF = |F_t| / F_z (F_z >= ``gate_n``) at or above ``(1 - margin)`` x the current
  kinetic-COF estimate mu_hat (initially the configured mu_kinetic; ``margin_learned`` once
  mu_hat comes from a confirmed slide). The margin is what lets a floor whose true COF is below
  the configured one still be caught: a sliding foot sits at RCOF = mu_k, not above it;
- ``coulomb``: the Coulomb signature of a sliding contact, shear tracking mu F_z while F_z changes:
  over the last ``window`` samples the RCOF stays within ``flat_tol`` (relative) of its mean while
  F_z changes by >= ``fz_change_min`` (relative). A held foot's shear follows the walking demand,
  not the normal force;
  (in the first ``early_s`` of contact the slope may be up to ``+rise_tol``: a held foot's RCOF
  falls there, a sliding one on a lubricated floor rises with the slide speed) and bends from
  the chord by <= ``curv_tol`` (a peak of the demand is not a cone);
- ``drop``: the static -> kinetic break: the RCOF falls by >= ``drop_min`` (relative) in one
  sample from at least the margin below mu_hat (in early stance only while F_z still rises: a
  held foot's RCOF falls there anyway; later it rises towards push-off, so a fall is a break);
- onset: ``rcof`` and (``coulomb`` or ``drop``) on ``debounce`` consecutive samples, loaded (not
  unloading at toe-off, :class:`~shoe_floor_ros.core.rcof.rcof.UnloadingGate`), and passed by the
  logistic ``gate`` when one is set: p = sigmoid(w . features) >= ``gate_threshold`` over the
  candidate's :data:`FEATURES` (the window's shape and the stance's context: time since contact,
  F_z against the stance's peak, RCOF against the stance's earlier maximum). The weights are a
  small logistic regression fit on the tuning split's candidates (scipy, bench detection);
- termination: the foot re-sticks when the shear leaves the sliding cone: RCOF below
  ``(1 - term_drop)`` x the slide's own median RCOF (no configured COF needed) on
  ``term_debounce`` samples, or contact ends;
- partial slip warning: RCOF >= ``partial_ratio`` x mu_hat while held (re-armed below
  ``0.8 partial_ratio`` mu_hat);
- online COF: a slide confirmed by >= ``learn_min_samples`` samples with a flat RCOF updates
  mu_hat <- (1 - learn_rate) mu_hat + learn_rate median(RCOF of the slide).

Every knob is chosen on the tuning split of the truth population (``shoe-floor bench detection``).
Bad input (non-finite, out-of-order stamps) is counted and dropped; no alert carries a NaN.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

from shoe_floor_ros.core import checks
from shoe_floor_ros.core.friction.alerts import (
    ONSET,
    PARTIAL_SLIP,
    SOURCE_FUSED,
    TERMINATION,
    Alert,
)
from shoe_floor_ros.core.rcof.rcof import UnloadingGate

#: the evidence features of an onset candidate (the logistic gate's inputs): RCOF / mu_hat, the
#: window's relative RCOF slope and bend, relative F_z change and signed F_z slope, early stance,
#: time since contact [s], F_z / the stance's peak so far, RCOF / the stance's earlier max, the
#: coulomb and drop evidence, whether mu_hat was learned
FEATURES = ("r_mu", "slope", "bend", "fz_change", "fz_slope", "early", "t_contact_s",
            "fz_peak", "r_max", "coulomb", "drop", "learned")

#: the gate ``shoe-floor bench detection`` fit on the tuning split (2026-12-14, weights to 4 decimals)
TUNED_GATE = (-0.4286, -0.3304, 5.3467, 5.0493, -2.8657, 0.4458, -0.4589, -1.1252, 1.8103, 2.085,
              0.2624, -0.2624, 0.408)


@dataclass
class FusedConfig:
    """Defaults: chosen on the tuning split by ``shoe-floor bench detection`` (docs/validation.md)."""

    mu_static: float = 1.05            # configured (e.g. a tribometer reading)
    mu_kinetic: float = 0.75
    gate_n: float = 50.0
    margin: float = 0.15               # before any confirmed slide (mu_hat = configured)
    margin_learned: float = 0.1        # once mu_hat was learned from a confirmed slide
    use_coulomb: bool = True
    window: int = 4
    flat_tol: float = 0.02
    rise_tol: float = 0.3
    curv_tol: float = 0.1
    early_s: float = 0.25
    use_drop: bool = True
    drop_min: float = 0.1
    fz_change_min: float = 0.0
    debounce: int = 1
    term_drop: float = 0.1
    term_debounce: int = 2
    partial_ratio: float = 0.8
    learn: bool = True
    learn_rate: float = 0.7
    learn_min_samples: int = 4
    unloading_fraction: float = 0.3
    #: logistic gate over the candidate's evidence features (:data:`FEATURES`): bias first, then
    #: one weight per feature; () = off. Fit on the tuning split by ``shoe-floor bench detection``
    gate: tuple[float, ...] = TUNED_GATE
    gate_threshold: float = 0.7

    def __post_init__(self) -> None:
        checks.positive(self, "mu_static", "mu_kinetic", "gate_n", "partial_ratio")
        checks.fraction(self, "margin", "margin_learned", "flat_tol", "rise_tol", "curv_tol",
                        "fz_change_min", "term_drop", "drop_min", "early_s")
        if not (math.isfinite(self.learn_rate) and 0.0 < self.learn_rate <= 1.0):
            raise ValueError(f"learn_rate must be in (0, 1], got {self.learn_rate!r}")
        checks.count(self, "window", "debounce", "term_debounce", "learn_min_samples")
        UnloadingGate(self.unloading_fraction)
        self.gate = tuple(float(w) for w in self.gate)
        if self.gate and (len(self.gate) != len(FEATURES) + 1
                          or not all(math.isfinite(w) for w in self.gate)):
            raise ValueError(f"gate needs {len(FEATURES) + 1} finite weights (bias + {FEATURES}), "
                             f"got {len(self.gate)}")
        if not (math.isfinite(self.gate_threshold) and 0.0 < self.gate_threshold < 1.0):
            raise ValueError(f"gate_threshold must be in (0, 1), got {self.gate_threshold!r}")


@dataclass
class FusedCounters:
    samples: int = 0
    bad_input: int = 0
    learned: int = 0


@dataclass
class FusedSlipDetector:
    """Streaming fused detector of one foot (see the module docstring)."""

    foot: str = "left"
    cfg: FusedConfig = field(default_factory=FusedConfig)

    def __post_init__(self) -> None:
        self.mu_hat = self.cfg.mu_kinetic
        self.counters = FusedCounters()
        self.sequence = 0
        #: called with (stamp_ns, features) at every onset candidate (gate fitting)
        self.on_candidate: Callable[[int, list[float]], None] | None = None
        self._last_ns: int | None = None
        self._win: deque[tuple[float, float]] = deque(maxlen=max(2, self.cfg.window))
        self._unloading = UnloadingGate(self.cfg.unloading_fraction)
        self._reset_stance()

    def reconfigure(self, mu_static: float, mu_kinetic: float) -> None:
        """A new configured COF (a live floor change): the estimate restarts from it, since what
        was learned belongs to the previous floor."""
        cfg = dataclasses.replace(self.cfg, mu_static=mu_static, mu_kinetic=mu_kinetic)
        if (cfg.mu_static, cfg.mu_kinetic) != (self.cfg.mu_static, self.cfg.mu_kinetic):
            self.cfg = cfg
            self.mu_hat = cfg.mu_kinetic
            self.counters.learned = 0

    def _reset_stance(self) -> None:
        self.sliding = False
        self._partial = False
        self._run = 0
        self._run_first: tuple[int, float] | None = None
        self._term_run = 0
        self._term_first: tuple[int, float] | None = None
        self._slide_r: list[float] = []
        self._win.clear()
        self._unloading.reset()
        self._contact_ns: int | None = None
        self._fz_peak = 0.0
        self._r_max = 0.0

    def evidence(self, r: float, fz: float, early: bool) -> tuple[bool, bool, bool]:
        """(rcof, coulomb, drop) evidence of the current window (``r``, ``fz`` appended)."""
        c = self.cfg
        margin = c.margin_learned if self.counters.learned else c.margin
        e_r = r >= (1.0 - margin) * self.mu_hat
        if len(self._win) < max(2, c.window if c.use_coulomb else 2):
            return e_r, not c.use_coulomb, False
        rs = [w[0] for w in self._win]
        fs = [w[1] for w in self._win]
        # early stance: a held foot's RCOF falls anyway, so only a fall while loading counts
        e_d = (c.use_drop and rs[-2] >= (1.0 - margin) * self.mu_hat
               and rs[-2] - rs[-1] >= c.drop_min * rs[-2] and (not early or fs[-1] >= fs[-2]))
        if not c.use_coulomb:
            return e_r, True, e_d
        rs, fs = rs[-c.window:], fs[-c.window:]
        m = sum(rs) / len(rs)
        fm = sum(fs) / len(fs)
        if not (m > 0 and fm > 0 and (max(fs) - min(fs)) >= c.fz_change_min * fm):
            return e_r, False, e_d
        slope = (rs[-1] - rs[0]) / m
        n = len(rs)
        bend = max((abs(rs[i] - (rs[0] + (rs[-1] - rs[0]) * i / (n - 1))) for i in range(1, n - 1)),
                   default=0.0) / m
        if bend > c.curv_tol:          # a peak or a dip: the demand turning, not a cone
            return e_r, False, e_d
        # a held foot's RCOF falls after heel strike (the body passes over the foot) and rises
        # towards push-off; a sliding one stays at mu_k (rising with speed on a lubricated floor)
        e_c = (-c.flat_tol <= slope <= c.rise_tol) if early else abs(slope) <= c.flat_tol
        return e_r, e_c, e_d

    def features(self, r: float, fz: float, stamp_ns: int, early: bool, e_c: bool,
                 e_d: bool) -> list[float]:
        """The candidate's :data:`FEATURES` (``r``, ``fz`` already in the window)."""
        rs = [w[0] for w in self._win][-self.cfg.window:]
        fs = [w[1] for w in self._win][-self.cfg.window:]
        m = max(sum(rs) / len(rs), 1e-9)
        fm = max(sum(fs) / len(fs), 1e-9)
        n = len(rs)
        bend = max((abs(rs[i] - (rs[0] + (rs[-1] - rs[0]) * i / (n - 1))) for i in range(1, n - 1)),
                   default=0.0) / m
        t_c = (stamp_ns - (self._contact_ns or stamp_ns)) * 1e-9
        return [r / self.mu_hat, (rs[-1] - rs[0]) / m, bend, (max(fs) - min(fs)) / fm,
                (fs[-1] - fs[0]) / fm, float(early), t_c, fz / max(self._fz_peak, 1e-9),
                r / self._r_max if self._r_max > 0 else 1.0, float(e_c), float(e_d),
                float(self.counters.learned > 0)]

    def gate_p(self, x: list[float]) -> float:
        """Logistic gate probability of a candidate with features ``x``."""
        w = self.cfg.gate
        z = w[0] + sum(wi * xi for wi, xi in zip(w[1:], x, strict=True))
        return 1.0 / (1.0 + math.exp(-max(-50.0, min(50.0, z))))

    def _alert(self, kind: str, first: tuple[int, float], decided_ns: int, mask: int,
               slip_fraction: float) -> Alert:
        self.sequence += 1
        return Alert(kind, first[0], self.foot, SOURCE_FUSED, mask, first[1], True,
                     float(self.mu_hat), slip_fraction, 1.0, self.sequence, decided_ns)

    def _finish_slide(self) -> None:
        c = self.cfg
        rs = sorted(self._slide_r)
        if c.learn and len(rs) >= c.learn_min_samples:
            med = rs[len(rs) // 2]
            if med > 0 and math.isfinite(med):
                self.mu_hat = (1.0 - c.learn_rate) * self.mu_hat + c.learn_rate * med
                self.counters.learned += 1
        self._slide_r = []

    def update(self, stamp_ns: int, fx_n: float, fy_n: float, fz_n: float) -> list[Alert]:
        """One wrench sample; returns the alerts it completes (0 or 1)."""
        c = self.cfg
        if not (math.isfinite(fx_n) and math.isfinite(fy_n) and math.isfinite(fz_n)) or (
                self._last_ns is not None and stamp_ns <= self._last_ns):
            self.counters.bad_input += 1
            return []
        self._last_ns = stamp_ns
        self.counters.samples += 1
        out: list[Alert] = []
        if fz_n < c.gate_n:
            if self.sliding:
                out.append(self._alert(TERMINATION, (stamp_ns, 0.0), stamp_ns, SOURCE_FUSED, 0.0))
                self._finish_slide()
            self._reset_stance()
            return out
        r = math.hypot(fx_n, fy_n) / fz_n
        if self._contact_ns is None:
            self._contact_ns = stamp_ns
        early = stamp_ns - self._contact_ns < int(c.early_s * 1e9)
        self._win.append((r, fz_n))
        unloading = self._unloading.update(fz_n)
        if self.sliding:
            self._slide_r.append(r)
            rs = sorted(self._slide_r)
            ref = rs[len(rs) // 2]
            if r < (1.0 - c.term_drop) * ref:
                if self._term_run == 0:
                    self._term_first = (stamp_ns, r)
                self._term_run += 1
                if self._term_run >= c.term_debounce and self._term_first is not None:
                    self._slide_r = self._slide_r[:-self._term_run]
                    out.append(self._alert(TERMINATION, self._term_first, stamp_ns,
                                           SOURCE_FUSED, 0.0))
                    self._finish_slide()
                    self.sliding = False
                    self._term_run = 0
                    self._win.clear()
            else:
                self._term_run = 0
            return out
        e_r, e_c, e_d = self.evidence(r, fz_n, early)
        cand = e_r and (e_c or e_d) and not unloading
        if cand and (c.gate or self.on_candidate is not None):
            x = self.features(r, fz_n, stamp_ns, early, e_c, e_d)
            if self.on_candidate is not None:
                self.on_candidate(stamp_ns, x)
            if c.gate:
                cand = self.gate_p(x) >= c.gate_threshold
        self._fz_peak = max(self._fz_peak, fz_n)
        self._r_max = max(self._r_max, r)
        if cand:
            if self._run == 0:
                self._run_first = (stamp_ns, r)
            self._run += 1
            if self._run >= c.debounce and self._run_first is not None:
                out.append(self._alert(ONSET, self._run_first, stamp_ns, SOURCE_FUSED, 1.0))
                self.sliding = True
                self._slide_r = [w[0] for w in self._win]
                self._run = 0
                self._partial = False
                return out
        else:
            self._run = 0
        if not self._partial and not unloading and r >= c.partial_ratio * self.mu_hat:
            self._partial = True
            out.append(self._alert(PARTIAL_SLIP, (stamp_ns, r), stamp_ns, SOURCE_FUSED, 0.0))
        elif self._partial and r < 0.8 * c.partial_ratio * self.mu_hat:
            self._partial = False
        return out

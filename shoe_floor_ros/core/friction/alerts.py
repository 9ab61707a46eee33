"""Slip alerts: partial-slip warning, slip onset, slip termination (SFI Sec. 4, 5).

A small state machine per foot, fed one sample at a time with the evidence available for it:

- model (beam-spring network): global slip (|F_f| >= mu sum f_z), slip fraction, stick fraction;
- RCOF vs the available COF (static mu while sticking, dynamic mu while sliding);
- vision: the dot field's slip-area fraction, when a DotField is present.

States STICK -> PARTIAL -> SLIP -> (termination) -> STICK. Transitions:

- partial_slip: slip fraction >= ``partial_on_fraction`` while the patch holds (no global slip)
  and the normal force is above the RCOF gate (at contact and lift-off it means nothing);
  re-armed when it falls below ``partial_off_fraction`` (hysteresis);
- onset: global slip; while sliding the dynamic mu applies (the caller asks :attr:`sliding`);
- termination: the stick region re-forms: no global slip and stick fraction >=
  ``termination_stick_fraction`` (the model can predict termination, RCOF alone cannot:
  SFI Sec. 4.2).

Each transition needs its condition on ``debounce_samples`` consecutive samples. The alert
carries the stamp of the first sample of that run (the triggering sample: where the condition
began) and its evidence; the latency an assistive device sees (publish - trigger) therefore
includes the debounce wait. ``decision`` chooses which evidence decides: ``model`` (default;
falls back to the other sources when no model result exists for the sample), ``any`` or
``majority`` of the available sources. ``source`` is the deciding source, ``evidence_mask``
every source that agreed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from shoe_floor_ros.core.rcof.rcof import at_or_above

PARTIAL_SLIP = "partial_slip"
ONSET = "onset"
TERMINATION = "termination"

SOURCE_MODEL = 1
SOURCE_RCOF = 2
SOURCE_VISION = 4
SOURCE_FUSED = 8      # core.friction.fused: the fused wrench detector (its own emitter)
SOURCE_NAMES = {SOURCE_MODEL: "model", SOURCE_RCOF: "rcof", SOURCE_VISION: "vision",
                SOURCE_FUSED: "fused"}
_PRIORITY = (SOURCE_MODEL, SOURCE_VISION, SOURCE_RCOF)

STICK = "stick"
PARTIAL = "partial"
SLIP = "slip"


@dataclass
class AlertConfig:
    partial_on_fraction: float = 0.3        # slip fraction that raises the partial-slip warning
    partial_off_fraction: float = 0.15      # ... and re-arms it (hysteresis)
    termination_stick_fraction: float = 0.25
    debounce_samples: int = 2
    decision: str = "model"                 # "model", "any", "majority"
    vision_partial_fraction: float = 0.3    # dot slip-area fraction votes partial slip
    vision_onset_fraction: float = 0.9      # ... votes global slip
    vision_stick_fraction: float = 0.5      # ... below this votes termination
    rcof_partial_ratio: float = 0.8         # RCOF >= ratio * mu votes partial slip
    fraction_basis: str = "load"            # slip fraction by "load" (share of sum f_z) or "count"

    def __post_init__(self) -> None:
        if not (0.0 <= self.partial_off_fraction <= self.partial_on_fraction <= 1.0):
            raise ValueError("need 0 <= partial_off_fraction <= partial_on_fraction <= 1")
        if not (0.0 < self.termination_stick_fraction <= 1.0):
            raise ValueError("termination_stick_fraction must be in (0, 1]")
        if self.debounce_samples < 1:
            raise ValueError("debounce_samples must be >= 1")
        if self.fraction_basis not in ("load", "count"):
            raise ValueError(f"fraction_basis must be load or count, got {self.fraction_basis!r}")
        if self.decision not in ("model", "any", "majority"):
            raise ValueError(f"decision must be model, any or majority, got {self.decision!r}")


@dataclass
class Evidence:
    """What is known about one sample (None = source not available for it)."""

    stamp_ns: int
    global_slip: bool | None = None         # model
    slip_fraction: float | None = None      # model: slipping share (AlertConfig.fraction_basis)
    rcof: float = 0.0
    rcof_valid: bool = False
    vision_slip_fraction: float | None = None
    loaded: bool = True                     # above the load gate, not unloading: a new warning or
                                            # onset is meaningful


@dataclass
class Alert:
    type: str                               # PARTIAL_SLIP, ONSET, TERMINATION
    stamp_ns: int                           # triggering sample's stamp
    foot: str
    source: int                             # deciding source (SOURCE_*)
    evidence_mask: int                      # every agreeing source
    rcof: float
    rcof_valid: bool
    available_cof: float
    slip_fraction: float
    confidence: float
    sequence: int
    decided_ns: int = 0                     # stamp of the sample that completed the debounce

    @property
    def source_name(self) -> str:
        return SOURCE_NAMES.get(self.source, str(self.source))


@dataclass
class _Pending:
    kind: str
    count: int
    first: Evidence
    mask: int
    mu: float


def _finite01(v: float | None) -> float:
    if v is None or not math.isfinite(v):
        return 0.0
    return min(1.0, max(0.0, float(v)))


@dataclass
class SlipAlertMachine:
    """Hysteresis + debounce state machine of one foot (see the module docstring)."""

    foot: str
    cfg: AlertConfig = field(default_factory=AlertConfig)
    mu_static: float = 1.05
    mu_dynamic: float = 0.75
    state: str = STICK
    sequence: int = 0
    _pending: _Pending | None = None

    @property
    def sliding(self) -> bool:
        return self.state == SLIP

    @property
    def mu(self) -> float:
        """COF in force: dynamic while sliding, static otherwise."""
        return self.mu_dynamic if self.sliding else self.mu_static

    def reset(self) -> None:
        """Swing / loss of contact: back to STICK without an alert."""
        self.state = STICK
        self._pending = None

    def _votes(self, ev: Evidence, kind: str) -> tuple[int, int]:
        """(mask of sources voting for ``kind``, mask of sources available)."""
        c, mu = self.cfg, self.mu
        vote = avail = 0
        if ev.global_slip is not None:
            avail |= SOURCE_MODEL
            sf = _finite01(ev.slip_fraction)
            if kind == ONSET and ev.loaded and ev.global_slip:
                vote |= SOURCE_MODEL
            elif (kind == PARTIAL_SLIP and ev.loaded and not ev.global_slip
                  and sf >= c.partial_on_fraction):
                vote |= SOURCE_MODEL
            elif kind == "rearm" and not ev.global_slip and sf < c.partial_off_fraction:
                vote |= SOURCE_MODEL
            elif (kind == TERMINATION and not ev.global_slip
                  and 1.0 - sf >= c.termination_stick_fraction):
                vote |= SOURCE_MODEL
        if ev.rcof_valid and math.isfinite(ev.rcof):
            avail |= SOURCE_RCOF
            r = ev.rcof
            if ((kind == ONSET and ev.loaded and at_or_above(r, mu))
                    or (kind == PARTIAL_SLIP and ev.loaded and r >= c.rcof_partial_ratio * mu)
                    or (kind == "rearm" and r < c.rcof_partial_ratio * mu)
                    or (kind == TERMINATION and not at_or_above(r, mu))):
                vote |= SOURCE_RCOF
        if ev.vision_slip_fraction is not None and math.isfinite(ev.vision_slip_fraction):
            avail |= SOURCE_VISION
            v = ev.vision_slip_fraction
            if ((kind == ONSET and ev.loaded and v >= c.vision_onset_fraction)
                    or (kind == PARTIAL_SLIP and ev.loaded
                        and c.vision_partial_fraction <= v < c.vision_onset_fraction)
                    or (kind == "rearm" and v < c.vision_partial_fraction)
                    or (kind == TERMINATION and v < c.vision_stick_fraction)):
                vote |= SOURCE_VISION
        return vote, avail

    def _decides(self, vote: int, avail: int) -> bool:
        if avail == 0:
            return False
        d = self.cfg.decision
        if d == "model" and avail & SOURCE_MODEL:
            return bool(vote & SOURCE_MODEL)
        if d == "majority":
            return 2 * bin(vote).count("1") > bin(avail).count("1")
        return vote != 0                        # "any", or "model" without a model result

    def _debounced(self, kind: str, ev: Evidence, ok: bool, vote: int) -> _Pending | None:
        if not ok:
            if self._pending is not None and self._pending.kind == kind:
                self._pending = None
            return None
        if self._pending is None or self._pending.kind != kind:
            self._pending = _Pending(kind, 0, ev, 0, self.mu)
        p = self._pending
        p.count += 1
        p.mask |= vote
        if p.count >= self.cfg.debounce_samples:
            self._pending = None
            return p
        return None

    def _alert(self, p: _Pending, avail: int, decided_ns: int) -> Alert:
        mask = p.mask
        source = next((s for s in _PRIORITY if mask & s), SOURCE_MODEL)
        n_avail = max(1, bin(avail).count("1"))
        self.sequence += 1
        ev = p.first
        return Alert(p.kind, ev.stamp_ns, self.foot, source, mask,
                     float(ev.rcof) if ev.rcof_valid and math.isfinite(ev.rcof) else 0.0,
                     bool(ev.rcof_valid and math.isfinite(ev.rcof)), float(p.mu),
                     _finite01(ev.slip_fraction if ev.slip_fraction is not None
                               else ev.vision_slip_fraction),
                     min(1.0, bin(mask).count("1") / n_avail), self.sequence, decided_ns)

    def update(self, ev: Evidence) -> list[Alert]:
        """Feed one sample; returns the alerts it triggers (0 or 1)."""
        out: list[Alert] = []
        if self.state in (STICK, PARTIAL):
            vote, avail = self._votes(ev, ONSET)
            p = self._debounced(ONSET, ev, self._decides(vote, avail), vote)
            if p is not None:
                out.append(self._alert(p, avail, ev.stamp_ns))
                self.state = SLIP
                return out
            if self._pending is not None and self._pending.kind == ONSET:
                return out
            if self.state == STICK:
                vote, avail = self._votes(ev, PARTIAL_SLIP)
                p = self._debounced(PARTIAL_SLIP, ev, self._decides(vote, avail), vote)
                if p is not None:
                    out.append(self._alert(p, avail, ev.stamp_ns))
                    self.state = PARTIAL
            else:
                vote, avail = self._votes(ev, "rearm")
                p = self._debounced("rearm", ev, self._decides(vote, avail), vote)
                if p is not None:
                    self.state = STICK
        elif self.state == SLIP:
            vote, avail = self._votes(ev, TERMINATION)
            p = self._debounced(TERMINATION, ev, self._decides(vote, avail), vote)
            if p is not None:
                out.append(self._alert(p, avail, ev.stamp_ns))
                sf = _finite01(ev.slip_fraction)
                self.state = PARTIAL if sf >= self.cfg.partial_off_fraction else STICK
        return out

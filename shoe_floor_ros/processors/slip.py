"""Slip processor: pressure field + total wrench (+ dot slip fraction) -> friction field, alerts.

SFI Sec. 3.2 (beam-spring network) and Sec. 4 (alerts) through
:class:`~shoe_floor_ros.core.friction.predictor.SlipPredictor`. A pressure field is paired with
the total wrench of the same stamp (it was computed from it, :class:`StampPairer`); the newest
dot field's slip fraction is latched for samples near its stamp (:class:`VisionLatch`).
Outputs: ``friction/field`` (stamp = the input sample's) and ``slip/alerts`` (``trigger_stamp``
= triggering sample, ``header.stamp`` = publish time live, trigger time offline).

With ``fused`` (default), every total wrench also goes, unpaired and undecimated, through the
fused wrench detector (:class:`~shoe_floor_ros.core.friction.fused.FusedSlipDetector`,
docs/validation.md); its alerts go out on the same ``slip/alerts`` with ``source`` SOURCE_FUSED
(its own emitter and sequence). It uses the predictor's configured COF (``mu_static``,
``mu_dynamic``: live parameters, so ``shoe-floor floor set`` reaches it; a change restarts its
online COF estimate) and the tuned defaults of :class:`FusedConfig` for everything else.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.friction.alerts import Alert
from shoe_floor_ros.core.friction.fused import FusedConfig, FusedSlipDetector
from shoe_floor_ros.core.friction.fused_batch import detect_record
from shoe_floor_ros.core.friction.predictor import SlipPredictor, SlipPredictorConfig
from shoe_floor_ros.core.friction.solver import FrictionResult
from shoe_floor_ros.core.interfaces import GridField, GridSpec, Stamped, StampedWrench
from shoe_floor_ros.core.latency import LatencyStats
from shoe_floor_ros.core.pairing import StampPairer, VisionLatch
from shoe_floor_ros.core.timebase import format_stamp_s
from shoe_floor_ros.msgconv.friction import (
    build_friction_field,
    build_slip_alert,
    rclpy_friction_types,
    rosbags_friction_types,
)
from shoe_floor_ros.processors.base import Health, Output, Processor
from shoe_floor_ros.processors.values import (
    decode_dots,
    decode_pressure_field,
    decode_wrench,
)

FIELD, ALERTS = "friction/field", "slip/alerts"


@dataclass(frozen=True)
class FrictionFrame:
    """One solved (or unsolvable: ``result`` None) sample of the friction model."""

    stamp_ns: int
    result: FrictionResult | None
    grid: GridSpec | None
    solve_s: float


class SlipProcessor(Processor):
    node_name = "slip_predictor"
    diag_name = "slip"
    config_class = SlipPredictorConfig

    def __init__(self, cfg: SlipPredictorConfig, foot: str, live: bool = True,
                 fused_record: bool = False) -> None:
        super().__init__(cfg, foot, live)
        cfg.foot = foot
        self.cfg = cfg
        self.core = SlipPredictor(cfg)
        self.pairer: StampPairer[GridField | None] = StampPairer(int(cfg.pair_tolerance_s * 1e9))
        self.vision = VisionLatch()
        self.types = rclpy_friction_types() if live else rosbags_friction_types()
        self.frame = f"{foot}_contact"
        self.decoders = {"pressure/field": decode_pressure_field, "ft/total_wrench": decode_wrench,
                         "contact/dots": decode_dots}
        self.outputs = (FIELD, ALERTS)
        self.fused = (FusedSlipDetector(foot, FusedConfig(cfg.mu_static, cfg.mu_dynamic))
                      if cfg.fused else None)
        #: offline (``fused_record``): the fused detector's wrenches, run as one record at
        #: :meth:`flush` (:func:`~shoe_floor_ros.core.friction.fused_batch.detect_record`)
        self.fused_samples: list[tuple[int, float, float, float]] | None = (
            [] if fused_record and self.fused is not None else None)
        self._fused_pending: list[Alert] = []
        self.frames = 0
        self.alerts = 0
        self.fused_alerts = 0
        #: time in :meth:`step` (pairing, the fused detector on every wrench, the friction solve)
        #: and in the friction solve alone (``ms_per_frame`` / ``solve_ms_*`` on /diagnostics)
        self.compute_s = 0.0
        #: time in the fused detector (``fused_us_per_wrench``; run apart by :meth:`step_fused`, as
        #: the alert chain does, it is kept out of ``ms_per_frame``, which is per solved frame;
        #: offline the record's pass at :meth:`flush`)
        self.fused_s = 0.0
        self.solve_s = 0.0
        self.max_solve_s = 0.0
        #: publish time - sample stamp (live): friction field per sample, alert per decision
        self.latency, self.alert_latency = LatencyStats(), LatencyStats()

    def step(self, topic: str, value: Any, now_ns: int | None) -> list[Output]:
        t0 = time.perf_counter()
        try:
            return self._step(topic, value)
        finally:
            self.compute_s += time.perf_counter() - t0

    def step_fused(self, w: StampedWrench) -> list[Output]:
        """The total wrench's first half: the fused detector alone (no friction solve), so a
        caller can publish its alerts before :meth:`step_models` runs the beam model."""
        t0 = time.perf_counter()
        try:
            return self._fused(w)
        finally:
            self.fused_s += time.perf_counter() - t0

    def step_models(self, w: StampedWrench) -> list[Output]:
        """The total wrench's second half: paired with the pressure fields, the friction solves
        it completes. ``step("ft/total_wrench", w)`` = :meth:`step_fused` + this."""
        t0 = time.perf_counter()
        try:
            return self._solve_pairs(self.pairer.add_wrench(w))
        finally:
            self.compute_s += time.perf_counter() - t0

    def _step(self, topic: str, value: Any) -> list[Output]:
        if topic == "pressure/field":
            return self._solve_pairs(self.pairer.add_item(value.stamp_ns, value.value))
        if topic == "ft/total_wrench":
            t0 = time.perf_counter()
            fused = self._fused(value)
            self.fused_s += time.perf_counter() - t0
            return fused + self._solve_pairs(self.pairer.add_wrench(value))
        self.vision.add(value.stamp_ns, value.value)
        return []

    def _solve_pairs(self, pairs: list[tuple[int, GridField | None, StampedWrench]]) -> list[Output]:
        out: list[Output] = []
        for stamp, fld, w in pairs:
            out += self._solve(stamp, fld, w)
        return out

    def _fused(self, w: StampedWrench) -> list[Output]:
        """The fused detector's alerts of one total wrench (none when ``fused`` is off)."""
        if self.fused is None:
            return []
        if self.fused_samples is not None:
            self.fused_samples.append((w.stamp_ns, w.fx_n, w.fy_n, w.fz_n))
            return []
        alerts = self.fused.update(w.stamp_ns, w.fx_n, w.fy_n, w.fz_n)
        self.fused_alerts += len(alerts)
        return [(ALERTS, a) for a in alerts]

    def _solve(self, stamp: int, fld: GridField | None, w: StampedWrench) -> list[Output]:
        vis = self.vision.at(stamp)
        t0 = time.perf_counter()
        res, alerts = self.core.update(stamp, fld, w.fx_n, w.fy_n, w.fz_n, vis)
        dt = time.perf_counter() - t0
        self.solve_s += dt
        self.max_solve_s = max(self.max_solve_s, dt)
        self.frames += 1
        self.alerts += len(alerts)
        out: list[Output] = [(FIELD, FrictionFrame(stamp, res, None if fld is None else fld.grid,
                                                   dt))]
        return out + [(ALERTS, a) for a in alerts]

    def flush(self) -> list[Output]:
        """End of the record: with ``fused_record``, the fused detector's alerts of the whole
        record (what it gives sample by sample, in one compiled pass)."""
        alerts, self._fused_pending = self._fused_pending, []
        if self.fused_samples and self.fused is not None:
            cols = list(zip(*self.fused_samples, strict=True))
            self.fused_samples = []
            t0 = time.perf_counter()
            alerts += detect_record(self.fused, np.array(cols[0], dtype=np.int64),
                                    *(np.array(c, dtype=np.float64) for c in cols[1:]))
            self.fused_s += time.perf_counter() - t0
        self.fused_alerts += len(alerts)
        return [(ALERTS, a) for a in alerts]

    def reconfigure(self, changed: dict[str, tuple[Any, Any]]) -> None:
        self.core.reconfigure()
        if self.fused is not None:
            if self.fused_samples:
                # a floor change mid-record: the samples so far go through the streaming
                # detector (their alerts still at flush), which then takes the rest one by one;
                # a change before the first wrench leaves the one compiled pass at flush
                for w in self.fused_samples:
                    self._fused_pending += self.fused.update(*w)
                self.fused_samples = None
            self.fused.reconfigure(self.cfg.mu_static, self.cfg.mu_dynamic)

    def encode(self, topic: str, out: Any, now_ns: int | None) -> Any:
        if topic == FIELD:
            f: FrictionFrame = out
            msg = build_friction_field(self.types, f.result, f.stamp_ns, self.frame, f.grid)
            if now_ns is not None:
                self.latency.add(f.stamp_ns, time.time_ns())
            return msg
        a: Alert = out
        if now_ns is not None:
            self.alert_latency.add(a.decided_ns or a.stamp_ns, now_ns)
        return build_slip_alert(self.types, a, a.stamp_ns if now_ns is None else now_ns,
                                f"shoe_{self.foot}")

    def describe(self, topic: str, out: Any) -> str | None:
        if topic != ALERTS:
            return None
        a: Alert = out
        return (f"{self.foot} {a.type} source={a.source_name} seq={a.sequence} "
                f"trigger={format_stamp_s(a.stamp_ns)}")

    def health(self) -> Health:
        c = self.core.counters
        h = Health({k: getattr(c, k) for k in
                    ("frames", "solved", "no_contact", "bad_input", "unconverged")})
        h.values.update(unpaired_dropped=self.pairer.dropped, malformed=self.malformed.count,
                        alerts=self.alerts,
                        ms_per_frame=1e3 * self.compute_s / max(self.frames, 1),
                        solve_ms_mean=1e3 * self.solve_s / max(self.frames, 1),
                        solve_ms_max=1e3 * self.max_solve_s,
                        sliding=self.core.machine.sliding)
        h.values.update(self._fused_values())
        for k, v in self.latency.summary().items():
            h.values[f"field_{k}"] = v
        for k, v in self.alert_latency.summary().items():
            h.values[f"alert_{k}"] = v
        if c.bad_input or self.malformed.count or c.unconverged or self.pairer.dropped:
            h.warning = (f"{c.bad_input} bad input ({c.last_error}), {self.malformed.count} "
                         f"malformed, {c.unconverged} unconverged, "
                         f"{self.pairer.dropped} unpaired")
        return h

    def _fused_values(self) -> dict[str, Any]:
        if self.fused is None:
            return {}
        fc = self.fused.counters
        return {"fused_alerts": self.fused_alerts, "fused_sliding": self.fused.sliding,
                "fused_mu_hat": self.fused.mu_hat, "fused_learned": fc.learned,
                "fused_bad_input": fc.bad_input,
                "fused_us_per_wrench": 1e6 * self.fused_s / max(fc.samples, 1)}

    def fused_health(self) -> Health:
        """The health of what runs here when the friction model runs elsewhere (the alert
        chain's model process): the fused detector and the decoding of this node's inputs."""
        h = Health({"malformed": self.malformed.count, **self._fused_values()})
        if self.malformed.count:
            h.warning = f"{self.malformed.count} malformed"
        return h

    def banner(self) -> str:
        return (f"foot={self.foot} mode={self.cfg.mode} mu_static={self.cfg.mu_static:g} "
                f"mu_dynamic={self.cfg.mu_dynamic:g} ready")


__all__ = ["FrictionFrame", "SlipProcessor", "Stamped"]

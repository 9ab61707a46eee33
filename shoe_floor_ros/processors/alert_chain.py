"""The fused alert chain of one foot: the pressure, slip and RCOF processors composed
in one call per sample, values handed over in-process (no message built, no DDS hop).

The same processors the separate nodes run (:class:`PressureProcessor`, :class:`SlipProcessor`,
:class:`RcofProcessor`), fed as those nodes feed them; between pressure and slip the value the
slip processor's decoder would make of the PressureField is handed over directly
(:meth:`PressureProcessor.handoff`), as the offline stages do. So the alerts are the ones the
separate graph decides (tested on committed bags, ``test/test_alert_chain.py``). The synchroniser
resolves a frame inside the call that brings its last input: it never waits once the inputs are in.

``model_rate_hz`` decimates the pressure and friction models (every F/T sample still reaches RCOF):
PSECR frames are modelled on a grid of 1 / ``model_rate_hz`` (0 = every frame), e.g. 100 Hz models
under a 1 kHz stream; at an input rate at or below it, every frame.

Outputs are ``(relative topic, core value, processor)``: the caller publishes the alerts first
(:attr:`ChainOutput.alerts`), then the rest, encoding each with its processor.
Stage durations (``perf_counter_ns``) go into :attr:`AlertChainCore.stages`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, ContactPolygon, Stamped, StampedWrench
from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.core.pressure.stream import PressureStreamConfig
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.processors.base import Processor
from shoe_floor_ros.processors.pressure import PressureProcessor
from shoe_floor_ros.processors.rcof import RcofProcessor
from shoe_floor_ros.processors.slip import SlipProcessor

STAGES = ("pressure_compute", "handoff", "friction_compute", "rcof_compute", "fused_compute")
ALERT_TOPICS = ("slip/alerts", "rcof/alerts")
SENSOR_TOPICS = {"fore": "ft/forefoot/wrench", "hind": "ft/hindfoot/wrench"}
Item = tuple[str, Any, Processor]


@dataclass
class ChainConfig:
    pressure: PressureStreamConfig = field(default_factory=PressureStreamConfig)
    slip: SlipPredictorConfig = field(default_factory=SlipPredictorConfig)
    rcof: RcofMonitorConfig = field(default_factory=RcofMonitorConfig)
    model_rate_hz: float = 0.0     # pressure + friction decimated to this rate (0 = every frame)

    def __post_init__(self) -> None:
        if not self.model_rate_hz >= 0:
            raise ValueError(f"model_rate_hz must be >= 0, got {self.model_rate_hz}")


@dataclass
class ChainOutput:
    """What one input produced: alerts (slip, RCOF) and everything else, in order."""

    alerts: list[Item] = field(default_factory=list)
    rest: list[Item] = field(default_factory=list)

    def clear(self) -> None:
        self.alerts.clear()
        self.rest.clear()

    def add(self, items: list[tuple[str, Any]], proc: Processor) -> None:
        for topic, value in items:
            (self.alerts if topic in ALERT_TOPICS else self.rest).append((topic, value, proc))


class AlertChainCore:
    """One foot. Feed in arrival order; each call returns the (reused) :class:`ChainOutput`.
    ``live``: the processors encode rclpy messages (else rosbags ones)."""

    def __init__(self, cfg: ChainConfig, foot: str, live: bool = True) -> None:
        self.cfg = cfg
        self.pressure = PressureProcessor(cfg.pressure, foot, live)
        self.slip = SlipProcessor(cfg.slip, foot, live)
        self.rcof = RcofProcessor(cfg.rcof, foot, live)
        self.processors: tuple[Processor, ...] = (self.pressure, self.slip, self.rcof)
        self.stages = StageStats(STAGES)
        self.decimated = 0
        self._period_ns = round(1e9 / cfg.model_rate_hz) if cfg.model_rate_hz else 0
        self._next_due_ns: int | None = None
        self._prev_psecr_ns: int | None = None
        self._out = ChainOutput()

    # --- inputs ---------------------------------------------------------------------------------
    def add_total_alerts(self, w: StampedWrench, now_ns: int | None) -> ChainOutput:
        """What a total wrench decides without a model (cheap: publish it before
        :meth:`add_total_models`): RCOF and the fused slip detector (wrench only)."""
        out = self._begin()
        t0 = time.perf_counter_ns()
        out.add(self.rcof.step("ft/total_wrench", w, now_ns), self.rcof)
        self.stages.add_ns("rcof_compute", time.perf_counter_ns() - t0)
        t0 = time.perf_counter_ns()
        out.add(self.slip.step_fused(w), self.slip)
        self.stages.add_ns("fused_compute", time.perf_counter_ns() - t0)
        return out

    def add_total_models(self, w: StampedWrench, now_ns: int | None) -> ChainOutput:
        """The total wrench into the slip pairer (friction solves it completes) and the
        pressure synchroniser; its fused-detector half ran in :meth:`add_total_alerts`."""
        out = self._begin()
        t0 = time.perf_counter_ns()
        results = self.slip.step_models(w)
        if results:
            self.stages.add_ns("friction_compute", time.perf_counter_ns() - t0)
            out.add(results, self.slip)
        self._pressure("ft/total_wrench", w, now_ns)
        return out

    def add_sensor(self, stream: str, w: StampedWrench, now_ns: int | None) -> ChainOutput:
        """``fore`` / ``hind`` sensor wrench (sensor frame; its F_z is used)."""
        out = self._begin()
        self._pressure(SENSOR_TOPICS[stream], w, now_ns)
        return out

    def add_psecr(self, frame: Stamped[CalibratedPsecrFrame], now_ns: int | None) -> ChainOutput:
        out = self._begin()
        if self.psecr_due(frame.stamp_ns):
            self._pressure("psecr/readings", frame, now_ns)
        return out

    def psecr_due(self, stamp_ns: int) -> bool:
        """The decimation's verdict on a PSECR frame: modelled, or counted in ``decimated``
        (a reader handing its frames to a model process asks before it hands one over)."""
        if self._period_ns and not self._due(stamp_ns):
            self.decimated += 1
            return False
        return True

    def add_contour(self, polygon: Stamped[ContactPolygon], now_ns: int | None) -> ChainOutput:
        out = self._begin()
        self._pressure("contact/contour", polygon, now_ns)
        return out

    def add_dots(self, slip_fraction: Stamped[float | None], now_ns: int | None) -> ChainOutput:
        out = self._begin()
        self._out.add(self.slip.step("contact/dots", slip_fraction, now_ns), self.slip)
        return out

    def _due(self, stamp_ns: int) -> bool:
        """Decimation on a ``model_rate_hz`` grid: the next frame is due one period after the last
        modelled one, within half an input interval (and at most 10 % of the period) of jitter; a
        gap longer than a period restarts the grid at the next frame."""
        prev, self._prev_psecr_ns = self._prev_psecr_ns, stamp_ns
        due = self._next_due_ns
        if due is not None and prev is not None and prev < stamp_ns < due + self._period_ns:
            tol = min((stamp_ns - prev) // 2, self._period_ns // 10)
            if stamp_ns < due - tol:
                return False
            self._next_due_ns = due + self._period_ns
            return True
        self._next_due_ns = stamp_ns + self._period_ns
        return True

    # --- the chain ------------------------------------------------------------------------------
    def _begin(self) -> ChainOutput:
        self._out.clear()
        return self._out

    def _pressure(self, topic: str, value: Any, now_ns: int | None) -> None:
        t0 = time.perf_counter_ns()
        results = self.pressure.step(topic, value, now_ns)
        if not results:
            return
        self.stages.add_ns("pressure_compute", (time.perf_counter_ns() - t0) // len(results))
        self._out.add(results, self.pressure)
        for t, est in results:
            t1 = time.perf_counter_ns()
            handed = self.pressure.handoff(t, est)
            self.stages.add_ns("handoff", time.perf_counter_ns() - t1)
            self._friction(t, handed, now_ns)

    def _friction(self, topic: str, value: Any, now_ns: int | None) -> None:
        t0 = time.perf_counter_ns()
        results = self.slip.step(topic, value, now_ns)
        if results:
            self.stages.add_ns("friction_compute", time.perf_counter_ns() - t0)
            self._out.add(results, self.slip)

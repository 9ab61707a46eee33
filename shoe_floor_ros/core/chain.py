"""The fused alert chain of one foot (issue 13): F/T and PSECR samples -> pressure -> friction ->
slip alerts, and RCOF, in one call per sample with no message in between.

The same cores the separate nodes run (:class:`FootPressure`, :class:`SlipPredictor` with its
:class:`StampPairer`, :class:`RcofMonitor`), fed in the same way, so the alerts are the ones the
``ft_driver -> pressure_estimator -> slip_predictor`` / ``rcof_monitor`` graph decides (tested on
a committed bag, ``test/test_alert_chain.py``). What the fusion removes from the critical path:
the DDS hops, the executor wake-ups, and the PressureField message built by the estimator and
read back by the predictor (the estimate's field is handed over as it is,
:func:`~shoe_floor_ros.core.pressure.stream.published_field`). The synchroniser resolves a frame
inside the call that brings its last input: it never waits once the inputs are in.

``model_rate_hz`` decimates the pressure and friction models (every sample still reaches RCOF
and is published): PSECR frames are modelled on a grid of 1 / ``model_rate_hz`` (0 = every
frame), e.g. 100 Hz models under a 1 kHz stream; at an input rate at or below it, every frame.

Stage durations (``perf_counter_ns``) go into :attr:`AlertChainCore.stages`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from shoe_floor_ros.core.contour import ContactPolygon
from shoe_floor_ros.core.friction.alerts import Alert
from shoe_floor_ros.core.friction.predictor import (
    SlipPredictor,
    SlipPredictorConfig,
    StampPairer,
    VisionLatch,
)
from shoe_floor_ros.core.friction.solver import FrictionResult
from shoe_floor_ros.core.grid import GridField
from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.core.pressure.estimator import PressureEstimate, PsecrFrame
from shoe_floor_ros.core.pressure.stream import (
    FootPressure,
    PressureStreamConfig,
    Wrench3,
    published_field,
)
from shoe_floor_ros.core.rcof.monitor import MonitorOutput, RcofMonitor, RcofMonitorConfig

STAGES = ("pressure_compute", "handoff", "friction_compute", "rcof_compute")
Vec6 = tuple[float, float, float, float, float, float]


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
class FrictionStep:
    """One modelled sample: the pressure field handed on and the friction result."""

    stamp_ns: int
    field: GridField | None
    result: FrictionResult | None


@dataclass
class ChainOutput:
    """What one input produced. ``alerts`` first: the caller publishes them before the rest."""

    alerts: list[Alert] = field(default_factory=list)
    pressure: list[tuple[int, PressureEstimate]] = field(default_factory=list)
    friction: list[FrictionStep] = field(default_factory=list)
    rcof: MonitorOutput | None = None

    def clear(self) -> None:
        self.alerts.clear()
        self.pressure.clear()
        self.friction.clear()
        self.rcof = None


class AlertChainCore:
    """One foot. Feed in arrival order; each call returns the (reused) :class:`ChainOutput`."""

    def __init__(self, cfg: ChainConfig | None = None) -> None:
        self.cfg = cfg or ChainConfig()
        self.pressure = FootPressure(self.cfg.pressure)
        self.slip = SlipPredictor(self.cfg.slip)
        self.pairer = StampPairer(int(self.cfg.slip.pair_tolerance_s * 1e9))
        self.rcof = RcofMonitor(self.cfg.rcof)
        self.vision = VisionLatch()
        self.rcof_t0_ns: int | None = None
        self.stages = StageStats(STAGES)
        self.decimated = 0
        self._period_ns = round(1e9 / self.cfg.model_rate_hz) if self.cfg.model_rate_hz else 0
        self._next_due_ns: int | None = None
        self._prev_psecr_ns: int | None = None
        self._out = ChainOutput()

    def warm_up(self) -> None:
        """Compile the numba kernels now, not on the first live sample."""
        self.pressure.estimator.warm_up()

    # --- inputs ---------------------------------------------------------------------------------
    def add_total(self, stamp_ns: int, w: Vec6) -> ChainOutput:
        """Total wrench on the shoe (shoe frame): RCOF, the friction demand and F_z / COP."""
        rcof = self.add_total_rcof(stamp_ns, w)
        out = self.add_total_models(stamp_ns, w)
        out.rcof = rcof
        return out

    def add_total_rcof(self, stamp_ns: int, w: Vec6) -> MonitorOutput:
        """The RCOF part of :meth:`add_total` (cheap: the caller may publish it before the models
        run), then call :meth:`add_total_models` with the same sample."""
        t0 = time.perf_counter_ns()
        if self.rcof_t0_ns is None:
            self.rcof_t0_ns = stamp_ns
        res = self.rcof.update((stamp_ns - self.rcof_t0_ns) * 1e-9, w[0], w[1], w[2])
        self.stages.add_ns("rcof_compute", time.perf_counter_ns() - t0)
        return res

    def add_total_models(self, stamp_ns: int, w: Vec6) -> ChainOutput:
        """The pressure / friction part of :meth:`add_total`."""
        out = self._begin()
        self._friction(self.pairer.add_wrench(stamp_ns, w[0], w[1], w[2]))
        t0 = time.perf_counter_ns()
        self._pressure(self.pressure.add_wrench("total", stamp_ns, Wrench3(w[2], w[3], w[4])), t0)
        return out

    def add_sensor(self, stream: str, stamp_ns: int, w: Vec6) -> ChainOutput:
        """``fore`` / ``hind`` sensor wrench (sensor frame; its F_z is used)."""
        out = self._begin()
        t0 = time.perf_counter_ns()
        self._pressure(self.pressure.add_wrench(stream, stamp_ns, Wrench3(w[2], w[3], w[4])), t0)
        return out

    def add_psecr(self, stamp_ns: int, frame: PsecrFrame) -> ChainOutput:
        out = self._begin()
        if self._period_ns and not self._due(stamp_ns):
            self.decimated += 1
            return out
        t0 = time.perf_counter_ns()
        self._pressure(self.pressure.add_psecr(stamp_ns, frame), t0)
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

    def add_contour(self, stamp_ns: int, polygon: ContactPolygon) -> ChainOutput:
        out = self._begin()
        if self.cfg.pressure.use_vision_contour:
            t0 = time.perf_counter_ns()
            self._pressure(self.pressure.add_contour(stamp_ns, polygon), t0)
        return out

    def add_vision(self, stamp_ns: int, slip_fraction: float | None) -> None:
        self.vision.add(stamp_ns, slip_fraction)

    # --- the chain ------------------------------------------------------------------------------
    def _begin(self) -> ChainOutput:
        self._out.clear()
        return self._out

    def _pressure(self, results: list[tuple[int, PressureEstimate]], t_start: int) -> None:
        """``results`` of a FootPressure call started at ``t_start`` (perf_counter_ns)."""
        if results:
            self.stages.add_ns("pressure_compute", (time.perf_counter_ns() - t_start) // len(results))
        for stamp, est in results:
            t0 = time.perf_counter_ns()
            fld = published_field(est)
            self.stages.add_ns("handoff", time.perf_counter_ns() - t0)
            self._out.pressure.append((stamp, est))
            self._friction(self.pairer.add_field(stamp, fld))

    def _friction(self, pairs: list) -> None:  # type: ignore[type-arg]
        for stamp, fld, w in pairs:
            t0 = time.perf_counter_ns()
            res, alerts = self.slip.update(stamp, fld, w.fx_n, w.fy_n, w.fz_n, self.vision.at(stamp))
            self.stages.add_ns("friction_compute", time.perf_counter_ns() - t0)
            self._out.friction.append(FrictionStep(stamp, fld, res))
            self._out.alerts.extend(alerts)

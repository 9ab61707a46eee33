"""RCOF processor: total wrench -> gated RCOF, gait events, step summaries, RCOF alerts.

SFI Sec. 1, 4 through :class:`~shoe_floor_ros.core.rcof.monitor.RcofMonitor`. Per sample
``rcof/state`` (stamp = input stamp); ``gait/events`` (stamp = the interpolated threshold
crossing); ``gait/steps`` at each toe-off; ``rcof/alerts`` (SlipAlert TYPE_ONSET, SOURCE_RCOF)
when RCOF exceeds ``available_cof``. The monitor works on the header stamps [ns].
"""

from __future__ import annotations

import time
from typing import Any

from shoe_floor_ros.core.interfaces import Stamped, StampedWrench
from shoe_floor_ros.core.latency import LatencyStats
from shoe_floor_ros.core.rcof.gait_events import GaitEvent
from shoe_floor_ros.core.rcof.monitor import (
    MonitorOutput,
    RcofAlert,
    RcofMonitor,
    RcofMonitorConfig,
    RcofSample,
)
from shoe_floor_ros.core.rcof.steps import StepSummaryData
from shoe_floor_ros.msgconv.rcof import (
    build_gait_event,
    build_rcof_alert,
    build_rcof_state,
    build_step_summary,
    rclpy_rcof_types,
    rosbags_rcof_types,
)
from shoe_floor_ros.processors.base import Health, Output, Processor
from shoe_floor_ros.processors.values import decode_wrench

STATE, EVENTS, STEPS, ALERTS = "rcof/state", "gait/events", "gait/steps", "rcof/alerts"
WRENCH_QUEUE_DEPTH = 200   # samples (0.2 s at 1 kHz): a short stall delays, does not drop


class RcofProcessor(Processor):
    node_name = "rcof_monitor"
    diag_name = "rcof"
    config_class = RcofMonitorConfig

    def __init__(self, cfg: RcofMonitorConfig, foot: str, live: bool = True) -> None:
        super().__init__(cfg, foot, live)
        self.cfg = cfg
        self.monitor = RcofMonitor(cfg)
        self.types = rclpy_rcof_types() if live else rosbags_rcof_types()
        self.frame = f"shoe_{foot}"
        self.decoders = {"ft/total_wrench": decode_wrench}
        self.queue_depth = {"ft/total_wrench": WRENCH_QUEUE_DEPTH}
        self.outputs = (STATE, EVENTS, STEPS, ALERTS)
        self.latency = LatencyStats()    # rcof/state publish time - sample stamp (live)

    def step(self, topic: str, value: Any, now_ns: int | None) -> list[Output]:
        w: StampedWrench = value
        out = self.monitor.update(w.stamp_ns, w.fx_n, w.fy_n, w.fz_n)
        return self._outputs(out, w.stamp_ns)

    def flush(self) -> list[Output]:
        """End of the record: the monitor's pending outputs (a step cut by the end)."""
        return self._outputs(self.monitor.finish(), None)

    def _outputs(self, out: MonitorOutput, stamp_ns: int | None) -> list[Output]:
        res: list[Output] = []
        if out.sample is not None and stamp_ns is not None:
            res.append((STATE, Stamped(stamp_ns, out.sample)))
        res += [(EVENTS, ev) for ev in out.events]
        if out.step is not None:
            res.append((STEPS, out.step))
        if out.alert is not None:
            res.append((ALERTS, Stamped(out.alert.stamp_ns, out.alert)))
        return res

    def reconfigure(self, changed: dict[str, tuple[Any, Any]]) -> None:
        self.monitor.reconfigure()

    def encode(self, topic: str, out: Any, now_ns: int | None) -> Any:
        t, fr = self.types, self.frame
        if topic == STATE:
            s: Stamped[RcofSample] = out
            if now_ns is not None:
                self.latency.add(s.stamp_ns, time.time_ns())
            return build_rcof_state(t, s.stamp_ns, fr, s.value)
        if topic == EVENTS:
            ev: GaitEvent = out
            return build_gait_event(t, fr, self.foot, ev)
        if topic == STEPS:
            st: StepSummaryData = out
            return build_step_summary(t, fr, self.foot, st)
        a: Stamped[RcofAlert] = out
        return build_rcof_alert(t, a.stamp_ns if now_ns is None else now_ns, a.stamp_ns, fr,
                                self.foot, a.value)

    def describe(self, topic: str, out: Any) -> str | None:
        if topic != STEPS:
            return None
        s: StepSummaryData = out
        c = self.monitor.counts
        return (f"{self.foot} step {s.step_index} stance {s.stance_duration_s:.3f} s "
                f"peak_rcof_wa {s.peak_rcof_weight_acceptance:.3f} peak_rcof "
                f"{s.peak_rcof_stance:.3f} partial {int(s.partial)} samples {c['samples']} "
                f"gaps {c['gaps']}")

    def health(self) -> Health:
        c = self.monitor.counts
        h = Health({**c, "malformed": self.malformed.count, "gate_n": self.monitor.gate_n,
                    "expected_stance_s": self.monitor.stance.expected_stance_s})
        for k, ms in self.latency.summary().items():
            h.values[f"state_{k}"] = ms
        bad = c["dropped_nonfinite"] + c["dropped_time"] + c["saturated"] + self.malformed.count
        if bad:
            h.warning = f"{bad} bad samples (non-finite, out of order, saturated or malformed)"
        return h

    def banner(self) -> str:
        return (f"foot={self.foot} gate_n={self.monitor.gate_n:g} "
                f"available_cof={self.cfg.available_cof:g} ready")

"""rcof_monitor: gated RCOF, heel strike / toe-off, stance %, step summaries and RCOF alerts.

Thin rclpy adapter over :class:`shoe_floor_ros.core.rcof.monitor.RcofMonitor` (seed 000 Sec. 1, 4).
Subscribes ``ft/total_wrench`` (WrenchStamped, shoe frame, force on the shoe, F_z up) in its foot
namespace; publishes per sample ``rcof/state`` (stamp = input stamp), ``gait/events`` (stamp = the
interpolated threshold crossing), ``gait/steps`` at each toe-off, and ``rcof/alerts`` (SlipAlert,
TYPE_ONSET, SOURCE_RCOF, alert QoS) when RCOF exceeds ``available_cof``. Parameters:
:class:`~shoe_floor_ros.core.rcof.monitor.RcofMonitorConfig` (defaults in docs/rcof.md). The foot is
the last namespace token (``/left`` -> ``left``) unless ``foot`` is set.
"""

from __future__ import annotations

import time
from types import SimpleNamespace

from builtin_interfaces.msg import Time
from geometry_msgs.msg import WrenchStamped
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import QoSProfile
from shoe_floor_msgs.msg import GaitEvent, RcofState, SlipAlert, StepSummary
from std_msgs.msg import Header

from shoe_floor_ros.core.latency import LatencyStats
from shoe_floor_ros.core.rcof.monitor import MonitorOutput, RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.msgconv.rcof import (
    build_gait_event,
    build_rcof_alert,
    build_rcof_state,
    build_step_summary,
)
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns
from shoe_floor_ros.ros.diagnostics import WARN, Diagnostics, Status
from shoe_floor_ros.ros.floor import FloorPublisher
from shoe_floor_ros.ros.malformed import DECODE_ERRORS, MalformedInput
from shoe_floor_ros.ros.params import READ_ONLY_TEXT, declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node

WRENCH_QUEUE_DEPTH = 200   # samples (0.2 s at 1 kHz)
TYPES = SimpleNamespace(RcofState=RcofState, GaitEvent=GaitEvent, StepSummary=StepSummary,
                        SlipAlert=SlipAlert, Header=Header, Time=Time)


class RcofMonitorNode(Node):
    def __init__(self, node_name: str = "rcof_monitor", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        foot_param = self.declare_parameter("foot", "", ParameterDescriptor(
            read_only=True, description=READ_ONLY_TEXT)).value
        ns_foot = self.get_namespace().strip("/").split("/")[-1]
        self.foot = str(foot_param or ns_foot or "left")
        self.frame = f"shoe_{self.foot}"
        self.cfg = declare_config(self, RcofMonitorConfig, on_change=self._reconfigure)
        self.monitor = RcofMonitor(self.cfg)
        self.floor = FloorPublisher(self, "rcof_monitor", self.cfg)
        self.t0_ns: int | None = None
        self.bad = MalformedInput(self.get_logger())
        self.pub_state = self.create_publisher(RcofState, "rcof/state", for_topic("rcof/state"))
        self.pub_events = self.create_publisher(GaitEvent, "gait/events", for_topic("gait/events"))
        self.pub_steps = self.create_publisher(StepSummary, "gait/steps", for_topic("gait/steps"))
        self.pub_alerts = self.create_publisher(SlipAlert, "rcof/alerts", for_topic("rcof/alerts"))
        # contract QoS (best effort, volatile) with a deeper local queue: a short stall of this
        # process then delays samples instead of dropping them (depth does not affect matching)
        qos = for_topic("ft/total_wrench")
        qos = QoSProfile(history=qos.history, depth=WRENCH_QUEUE_DEPTH, reliability=qos.reliability,
                         durability=qos.durability)
        self.sub = self.create_subscription(WrenchStamped, "ft/total_wrench", self._on_wrench, qos)
        self._matched = {p.topic_name: 0 for p in self._pubs()}
        self._match_timer = self.create_timer(0.1, self._report_matches)
        self.latency = LatencyStats()
        self.diag = Diagnostics(self, hardware_id=f"shoe_{self.foot}")
        self.diag.add("rcof", self._diagnose)
        print(f"[rcof_monitor] {self.get_fully_qualified_name()} foot={self.foot} "
              f"gate_n={self.monitor.gate_n:g} available_cof={self.cfg.available_cof:g} ready", flush=True)

    def _reconfigure(self, changed: dict) -> None:
        self.monitor.reconfigure()
        self.floor.changed(changed)

    def _pubs(self) -> list:
        return [self.pub_state, self.pub_events, self.pub_steps, self.pub_alerts]

    def _report_matches(self) -> None:
        """Log when the number of matched subscribers of an output changes (tools wait on it)."""
        for p in self._pubs():
            n = p.get_subscription_count()
            if n != self._matched[p.topic_name]:
                self._matched[p.topic_name] = n
                print(f"[rcof_monitor] {p.topic_name} matched {n} subscriber(s)", flush=True)

    def _on_wrench(self, msg: WrenchStamped) -> None:
        try:
            stamp_ns = wrench_stamp_ns(msg)
            fx, fy, fz = wrench_force(msg)
        except DECODE_ERRORS as exc:
            self.bad.drop("ft/total_wrench", exc)
            return
        if self.t0_ns is None:
            self.t0_ns = stamp_ns
        out = self.monitor.update((stamp_ns - self.t0_ns) * 1e-9, fx, fy, fz)
        self._publish(out, stamp_ns)

    def _publish(self, out: MonitorOutput, stamp_ns: int) -> None:
        t0, fr = self.t0_ns or 0, self.frame
        if out.sample is not None:
            self.pub_state.publish(build_rcof_state(TYPES, stamp_ns, fr, out.sample))
            self.latency.add(stamp_ns, time.time_ns())
        for ev in out.events:
            self.pub_events.publish(build_gait_event(TYPES, t0, fr, self.foot, ev))
        if out.step is not None:
            self.pub_steps.publish(build_step_summary(TYPES, t0, fr, self.foot, out.step))
            s, c = out.step, self.monitor.counts
            print(f"[rcof_monitor] {self.foot} step {s.step_index} stance {s.stance_duration_s:.3f} s "
                  f"peak_rcof_wa {s.peak_rcof_weight_acceptance:.3f} peak_rcof {s.peak_rcof_stance:.3f} "
                  f"partial {int(s.partial)} samples {c['samples']} gaps {c['gaps']}", flush=True)
        if out.alert is not None:
            now_ns = self.get_clock().now().nanoseconds
            self.pub_alerts.publish(build_rcof_alert(TYPES, now_ns, stamp_ns, fr, self.foot, out.alert))

    def _diagnose(self, st: Status) -> None:
        c = self.monitor.counts
        for k, v in c.items():
            st.set(k, v)
        st.set("malformed", self.bad.count)
        st.set("gate_n", self.monitor.gate_n)
        st.set("expected_stance_s", self.monitor.stance.expected_stance_s)
        for k, ms in self.latency.summary().items():  # rcof/state publish time - sample stamp
            st.set(f"state_{k}", ms)
        bad = c["dropped_nonfinite"] + c["dropped_time"] + c["saturated"] + self.bad.count
        if bad:
            st.worst(WARN, f"{bad} bad samples (non-finite, out of order, saturated or malformed)")


NODE_CLASS = RcofMonitorNode


def main() -> int:
    return run_node(RcofMonitorNode)


if __name__ == "__main__":
    raise SystemExit(main())

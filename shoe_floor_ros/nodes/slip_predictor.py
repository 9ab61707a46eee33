"""slip_predictor: beam-spring friction field and slip alerts per foot (seed 000 Sec. 3.2, 4).

Thin rclpy adapter over :class:`shoe_floor_ros.core.friction.predictor.SlipPredictor`. Subscribes
in its foot namespace: ``pressure/field`` (PressureField, Pa, contact frame), ``ft/total_wrench``
(WrenchStamped, shoe frame, force on the shoe: friction demand = (F_x, F_y), RCOF from F_z) and,
optionally, ``contact/dots`` (DotField: its slip-area fraction is vision evidence). A pressure
field is paired with the wrench of the same stamp (it was computed from it). Publishes
``friction/field`` (FrictionField, stamp = the input sample's) and ``slip/alerts`` (SlipAlert on
the alert QoS: reliable, transient local, depth 1000; ``trigger_stamp`` = triggering sample,
``header.stamp`` = publish time). Bad input is counted, dropped, reported on ``/diagnostics``.
Parameters: :class:`~shoe_floor_ros.core.friction.predictor.SlipPredictorConfig` (``sole.*``,
``solver.*``, ``alerts.*``); docs/friction.md.
"""

from __future__ import annotations

import time

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from shoe_floor_msgs.msg import DotField, FrictionField, PressureField, SlipAlert

from shoe_floor_ros.core.friction.predictor import (
    SlipPredictor,
    SlipPredictorConfig,
    StampPairer,
    VisionLatch,
)
from shoe_floor_ros.core.grid import GridField
from shoe_floor_ros.core.latency import LatencyStats
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.friction import (
    build_friction_field,
    build_slip_alert,
    rclpy_friction_types,
    vision_slip_fraction,
)
from shoe_floor_ros.msgconv.pressure import field_from_msg
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns
from shoe_floor_ros.ros.diagnostics import WARN, Diagnostics, Status
from shoe_floor_ros.ros.floor import FloorPublisher
from shoe_floor_ros.ros.malformed import DECODE_ERRORS, MalformedInput
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node


class SlipPredictorNode(Node):
    def __init__(self, node_name: str = "slip_predictor", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, SlipPredictorConfig, on_change=self._reconfigure)
        ns_foot = self.get_namespace().strip("/").split("/")[-1]
        self.cfg.foot = str(self.cfg.foot or ns_foot or "left")
        self.foot = self.cfg.foot
        self.core = SlipPredictor(self.cfg)
        self.floor = FloorPublisher(self, "slip_predictor", self.cfg)
        self.pairer = StampPairer(int(self.cfg.pair_tolerance_s * 1e9))
        self.types = rclpy_friction_types()
        self.bad = MalformedInput(self.get_logger())
        self.frames = 0
        self.alerts = 0
        self.compute_s = 0.0
        self.max_compute_s = 0.0
        self.vision = VisionLatch()
        self.pub_field = self.create_publisher(FrictionField, "friction/field",
                                               for_topic("friction/field"))
        self.pub_alert = self.create_publisher(SlipAlert, "slip/alerts", for_topic("slip/alerts"))
        self.subs = [
            self.create_subscription(PressureField, "pressure/field", self._on_pressure,
                                     for_topic("pressure/field")),
            self.create_subscription(WrenchStamped, "ft/total_wrench", self._on_wrench,
                                     for_topic("ft/total_wrench")),
            self.create_subscription(DotField, "contact/dots", self._on_dots,
                                     for_topic("contact/dots")),
        ]
        self.latency, self.alert_latency = LatencyStats(), LatencyStats()
        self.diag = Diagnostics(self, hardware_id=f"shoe_{self.foot}")
        self.diag.add("slip", self._diagnose)
        print(f"[slip_predictor] {self.get_fully_qualified_name()} foot={self.foot} "
              f"mode={self.cfg.mode} mu_static={self.cfg.mu_static:g} "
              f"mu_dynamic={self.cfg.mu_dynamic:g} ready", flush=True)

    def _reconfigure(self, changed: dict) -> None:
        self.core.reconfigure()
        self.floor.changed(changed)

    def _on_pressure(self, msg: PressureField) -> None:
        try:
            stamp = stamp_to_ns(msg.header.stamp)
            fld: GridField | None = field_from_msg(msg) if msg.valid else None
        except DECODE_ERRORS as exc:
            self.bad.drop("pressure/field", exc)
            return
        self._run(self.pairer.add_field(stamp, fld))

    def _on_wrench(self, msg: WrenchStamped) -> None:
        try:
            stamp = wrench_stamp_ns(msg)
            fx, fy, fz = wrench_force(msg)
        except DECODE_ERRORS as exc:
            self.bad.drop("ft/total_wrench", exc)
            return
        self._run(self.pairer.add_wrench(stamp, fx, fy, fz))

    def _on_dots(self, msg: DotField) -> None:
        try:
            self.vision.add(stamp_to_ns(msg.header.stamp), vision_slip_fraction(msg))
        except DECODE_ERRORS as exc:
            self.bad.drop("contact/dots", exc)

    def _run(self, pairs: list) -> None:
        for stamp, fld, w in pairs:
            vis = self.vision.at(stamp)
            t0 = time.perf_counter()
            res, alerts = self.core.update(stamp, fld, w.fx_n, w.fy_n, w.fz_n, vis)
            msg = build_friction_field(self.types, res, stamp, f"{self.foot}_contact",
                                       None if fld is None else fld.grid)
            dt = time.perf_counter() - t0
            self.compute_s += dt
            self.max_compute_s = max(self.max_compute_s, dt)
            self.frames += 1
            self.pub_field.publish(msg)
            self.latency.add(stamp, time.time_ns())
            for a in alerts:
                now = self.get_clock().now().nanoseconds
                self.pub_alert.publish(build_slip_alert(self.types, a, now, f"shoe_{self.foot}"))
                self.alert_latency.add(a.decided_ns or a.stamp_ns, now)
                self.alerts += 1
                print(f"[slip_predictor] {self.foot} {a.type} source={a.source_name} "
                      f"seq={a.sequence} trigger={a.stamp_ns / 1e9:.6f}", flush=True)

    def _diagnose(self, st: Status) -> None:
        c = self.core.counters
        for k in ("frames", "solved", "no_contact", "bad_input", "unconverged"):
            st.set(k, getattr(c, k))
        st.set("unpaired_dropped", self.pairer.dropped)
        st.set("malformed", self.bad.count)
        st.set("alerts", self.alerts)
        st.set("ms_per_frame", 1e3 * self.compute_s / max(self.frames, 1))
        st.set("max_ms_per_frame", 1e3 * self.max_compute_s)
        st.set("sliding", self.core.machine.sliding)
        # publish time - sample stamp: friction field (every sample) and alerts (trigger stamp)
        for k, v in self.latency.summary().items():
            st.set(f"field_{k}", v)
        for k, v in self.alert_latency.summary().items():
            st.set(f"alert_{k}", v)
        if c.bad_input or self.bad.count or c.unconverged or self.pairer.dropped:
            st.worst(WARN, f"{c.bad_input} bad input ({c.last_error}), {self.bad.count} "
                           f"malformed, {c.unconverged} unconverged, "
                           f"{self.pairer.dropped} unpaired")


NODE_CLASS = SlipPredictorNode


def main() -> int:
    return run_node(SlipPredictorNode)


if __name__ == "__main__":
    raise SystemExit(main())

"""pressure_estimator: normal-load distribution f_n(x, y) per PSECR sample (seed 000 Sec. 3.1).

Thin rclpy adapter over :class:`shoe_floor_ros.core.pressure.stream.FootPressure`. Subscribes in
its foot namespace: ``psecr/readings`` (PsecrReadings, layout carried per frame),
``ft/total_wrench`` (shoe frame, force on the shoe, F_z > 0 in contact: F_z and the COP),
``ft/forefoot/wrench`` and ``ft/hindfoot/wrench`` (their F_z give s_T and s_H) and, optionally,
``contact/contour``. Inputs are matched by header stamp within ``sync.window_s``
(policy: :mod:`shoe_floor_ros.core.pressure.sync`, docs/pressure.md); one ``pressure/field``
(PressureField, frame ``<foot>_contact``, stamp = the PSECR stamp) is published per matched
PSECR frame. Without a vision contour the configured sole outline clipped by the stance phase is
used (``contour_source`` = STANCE_MODEL). Bad frames are published with ``valid = false``,
``FLAG_BAD_INPUT`` and zeros; malformed messages are counted and dropped. Parameters:
:class:`~shoe_floor_ros.core.pressure.stream.PressureStreamConfig` (``estimator.*``, ``sync.*``,
``outline.*``, ``stance.*``).
"""

from __future__ import annotations

import functools
import time
from collections.abc import Callable

from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from shoe_floor_msgs.msg import ContactContour, PressureField, PsecrReadings

from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.core.pressure.estimator import PressureEstimate
from shoe_floor_ros.core.pressure.stream import FootPressure, PressureStreamConfig, Wrench3
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.pressure import (
    build_pressure_field,
    polygon_from_contour,
    psecr_from_msg,
    rclpy_pressure_types,
)
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns, wrench_torque
from shoe_floor_ros.ros.diagnostics import WARN, Diagnostics, Status
from shoe_floor_ros.ros.malformed import DECODE_ERRORS, MalformedInput
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node

WRENCH_TOPICS = {"total": "ft/total_wrench", "fore": "ft/forefoot/wrench",
                 "hind": "ft/hindfoot/wrench"}
# per-stage timing (issue 13, reported on /diagnostics as stage_<name>_*): DDS hop = take time -
# the writer's source timestamp; sync_wait = output time - this PSECR frame's take time
STAGES = ("dds_hop_psecr", "dds_hop_total_wrench", "conversion_in", "sync_wait",
          "pressure_compute", "conversion_out", "publish")


class PressureEstimatorNode(Node):
    def __init__(self, node_name: str = "pressure_estimator", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        foot_param = self.declare_parameter("foot", "").value
        ns_foot = self.get_namespace().strip("/").split("/")[-1]
        self.foot = str(foot_param or ns_foot or "left")
        self.frame = f"{self.foot}_contact"
        self.cfg = declare_config(self, PressureStreamConfig)
        self.core = FootPressure(self.cfg)
        self.core.estimator.warm_up()        # no first-frame compile stall on live data
        self.types = rclpy_pressure_types()
        self.bad = MalformedInput(self.get_logger())
        self.compute_s = 0.0
        self.frames = 0
        self.stages = StageStats(STAGES)
        self._taken: dict[int, int] = {}     # PSECR stamp -> take time (ns) while it waits
        self.pub = self.create_publisher(PressureField, "pressure/field", for_topic("pressure/field"))
        self.subs = [
            self.create_subscription(PsecrReadings, "psecr/readings", self._on_psecr,  # type: ignore[arg-type]
                                     for_topic("psecr/readings")),
            self.create_subscription(ContactContour, "contact/contour", self._on_contour,
                                     for_topic("contact/contour")),
        ]
        for stream, name in WRENCH_TOPICS.items():
            # a two-argument callback: rclpy passes the message info (source timestamp) too
            self.subs.append(self.create_subscription(
                WrenchStamped, name, functools.partial(self._on_wrench, stream), for_topic(name)))
        self.diag = Diagnostics(self, hardware_id=f"shoe_{self.foot}")
        self.diag.add("pressure", self._diagnose)
        print(f"[pressure_estimator] {self.get_fully_qualified_name()} foot={self.foot} "
              f"cell_size_m={self.cfg.estimator.cell_size_m:g} "
              f"legendre_order={self.cfg.estimator.legendre_order} ready", flush=True)

    def _on_psecr(self, msg: PsecrReadings, info: dict) -> None:
        now = time.time_ns()
        self.stages.add_ns("dds_hop_psecr", now - info["source_timestamp"])
        try:
            stamp = stamp_to_ns(msg.header.stamp)
            frame = psecr_from_msg(msg)
        except DECODE_ERRORS as exc:
            self.bad.drop("psecr/readings", exc)
            return
        self.stages.add_ns("conversion_in", time.time_ns() - now)
        self._taken[stamp] = now
        if len(self._taken) > 4 * self.cfg.sync.max_pending:  # given up frames: forget the oldest
            del self._taken[next(iter(self._taken))]
        self._feed(lambda: self.core.add_psecr(stamp, frame))

    def _on_wrench(self, stream: str, msg: WrenchStamped, info: dict) -> None:
        if stream == "total":
            self.stages.add_ns("dds_hop_total_wrench", time.time_ns() - info["source_timestamp"])
        try:
            stamp = wrench_stamp_ns(msg)
            _, _, fz = wrench_force(msg)
            mx, my, _ = wrench_torque(msg)
        except DECODE_ERRORS as exc:
            self.bad.drop(WRENCH_TOPICS[stream], exc)
            return
        self._feed(lambda: self.core.add_wrench(stream, stamp, Wrench3(fz, mx, my)))

    def _on_contour(self, msg: ContactContour) -> None:
        try:
            stamp = stamp_to_ns(msg.header.stamp)
            poly = polygon_from_contour(msg)
        except DECODE_ERRORS as exc:
            self.bad.drop("contact/contour", exc)
            return
        self._feed(lambda: self.core.add_contour(stamp, poly))

    def _feed(self, step: Callable[[], list[tuple[int, PressureEstimate]]]) -> None:
        start = time.time_ns()   # the inputs of a frame matched now are all in
        t0 = time.perf_counter_ns()
        results = step()
        if not results:
            return
        t1 = time.perf_counter_ns()
        self.compute_s += (t1 - t0) * 1e-9
        self.frames += len(results)
        for stamp, _ in results:
            taken = self._taken.pop(stamp, None)
            if taken is not None:
                self.stages.add_ns("sync_wait", start - taken)
        self.stages.add_ns("pressure_compute", (t1 - t0) // len(results))
        msgs = [build_pressure_field(self.types, est, stamp, self.frame) for stamp, est in results]
        t2 = time.perf_counter_ns()
        self.stages.add_ns("conversion_out", (t2 - t1) // len(results))
        for msg in msgs:
            self.pub.publish(msg)
        self.stages.add_ns("publish", (time.perf_counter_ns() - t2) // len(results))

    def _diagnose(self, st: Status) -> None:
        c = self.core.counters()
        for k, v in c.items():
            st.set(k, v)
        st.set("malformed", self.bad.count)
        st.set("ms_per_frame", 1e3 * self.compute_s / max(self.frames, 1))
        for k, v in self.stages.summary().items():
            st.set(k, v)
        if c["bad_frames"] or self.bad.count or c["unmatched"] or c["late"] or c["overflow"]:
            st.worst(WARN, f"{c['bad_frames']} bad frames, {self.bad.count} malformed, "
                           f"{c['unmatched']} unmatched, {c['late']} late, "
                           f"{c['overflow']} overflowed")


NODE_CLASS = PressureEstimatorNode


def main() -> int:
    return run_node(PressureEstimatorNode)


if __name__ == "__main__":
    raise SystemExit(main())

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
        self.pub = self.create_publisher(PressureField, "pressure/field", for_topic("pressure/field"))
        self.subs = [
            self.create_subscription(PsecrReadings, "psecr/readings", self._on_psecr,
                                     for_topic("psecr/readings")),
            self.create_subscription(ContactContour, "contact/contour", self._on_contour,
                                     for_topic("contact/contour")),
        ]
        for stream, name in WRENCH_TOPICS.items():
            self.subs.append(self.create_subscription(
                WrenchStamped, name, functools.partial(self._on_wrench, stream), for_topic(name)))
        self.diag = Diagnostics(self, hardware_id=f"shoe_{self.foot}")
        self.diag.add("pressure", self._diagnose)
        print(f"[pressure_estimator] {self.get_fully_qualified_name()} foot={self.foot} "
              f"cell_size_m={self.cfg.estimator.cell_size_m:g} "
              f"legendre_order={self.cfg.estimator.legendre_order} ready", flush=True)

    def _on_psecr(self, msg: PsecrReadings) -> None:
        try:
            stamp = stamp_to_ns(msg.header.stamp)
            frame = psecr_from_msg(msg)
        except DECODE_ERRORS as exc:
            self.bad.drop("psecr/readings", exc)
            return
        self._feed(lambda: self.core.add_psecr(stamp, frame))

    def _on_wrench(self, stream: str, msg: WrenchStamped) -> None:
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
        t0 = time.perf_counter()
        results = step()
        msgs = [build_pressure_field(self.types, est, stamp, self.frame) for stamp, est in results]
        if results:
            self.compute_s += time.perf_counter() - t0
            self.frames += len(results)
        for msg in msgs:
            self.pub.publish(msg)

    def _diagnose(self, st: Status) -> None:
        c = self.core.counters()
        for k, v in c.items():
            st.set(k, v)
        st.set("malformed", self.bad.count)
        st.set("ms_per_frame", 1e3 * self.compute_s / max(self.frames, 1))
        if c["bad_frames"] or self.bad.count or c["unmatched"] or c["late"] or c["overflow"]:
            st.worst(WARN, f"{c['bad_frames']} bad frames, {self.bad.count} malformed, "
                           f"{c['unmatched']} unmatched, {c['late']} late, "
                           f"{c['overflow']} overflowed")


NODE_CLASS = PressureEstimatorNode


def main() -> int:
    return run_node(PressureEstimatorNode)


if __name__ == "__main__":
    raise SystemExit(main())

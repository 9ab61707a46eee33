"""ft_driver: both 6-DOF F/T sensors of one foot over UDP (ATI Net F/T RDT or the shoe protocol).

Publishes, per datagram (none skipped: the socket is drained at every wake-up), ``ft/<sensor>/wrench``
(WrenchStamped, sensor frame) and ``ft/<sensor>/sample`` (FtSample with receive time, device time,
sequence, status), and per trigger ``ft/total_wrench`` (shoe_<foot> frame, see
core/ft/pairing.py for the pairing rule). Tare: ``ft/tare`` (std_srvs/Trigger), averaging
``tare_samples`` samples, never automatic. A dedicated reader thread blocks in ``select`` on the
sockets, decodes and publishes (rclpy publishers are thread-safe), watches for stale streams
(ERROR on /diagnostics at once, within ``stale_timeout_s`` + 10 ms) and, for RDT, sends the start
request to each box and re-sends it while the stream is stale. Parameters: FtDriverConfig.
"""

from __future__ import annotations

import functools
import gc
import selectors
import threading
import time
from collections import deque

import numpy as np
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from shoe_floor_msgs.msg import FtSample
from std_srvs.srv import Trigger

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.core.ft import rdt_protocol
from shoe_floor_ros.core.ft.driver import FtDriverConfig, FtDriverCore, FtReading, FtTotal
from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.core.timebase import ns_to_sec_nsec
from shoe_floor_ros.io.udp import Datagram, UdpEndpoint
from shoe_floor_ros.ros.diagnostics import ERROR, WARN, Diagnostics, Status
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.realtime import set_thread_realtime
from shoe_floor_ros.ros.runner import run_node

POLL_S = 0.01


def _fill_stamp(stamp: object, ns: int) -> None:
    stamp.sec, stamp.nanosec = ns_to_sec_nsec(ns)  # type: ignore[attr-defined]


def _fill_wrench(w: object, v: tuple[float, ...]) -> None:
    f, t = w.force, w.torque  # type: ignore[attr-defined]
    f.x, f.y, f.z, t.x, t.y, t.z = v


class FtTopics:
    """The driver's outputs in a node's namespace: ``ft/<sensor>/wrench``, ``ft/<sensor>/sample``
    and ``ft/total_wrench``. One message object per topic, refilled: publish() serialises at
    once, and not allocating per datagram keeps the garbage collector (and its pauses) out of
    the hot path. Used by ft_driver and by the fused alert_chain."""

    def __init__(self, node: Node, sensors: tuple[str, ...], foot: str) -> None:
        self.pub_wrench = {s: node.create_publisher(WrenchStamped, f"ft/{s}/wrench",
                                                    for_topic(f"ft/{s}/wrench")) for s in sensors}
        self.pub_sample = {s: node.create_publisher(FtSample, f"ft/{s}/sample",
                                                    for_topic(f"ft/{s}/sample")) for s in sensors}
        self.pub_total = node.create_publisher(WrenchStamped, "ft/total_wrench",
                                               for_topic("ft/total_wrench"))
        self._msg_wrench = {s: WrenchStamped() for s in sensors}
        self._msg_sample = {s: FtSample() for s in sensors}
        for s in sensors:
            self._msg_wrench[s].header.frame_id = self._msg_sample[s].header.frame_id = f"{foot}_{s}_ft"
        self._msg_total = WrenchStamped()
        self._msg_total.header.frame_id = f"shoe_{foot}"

    def publish(self, r: FtReading) -> None:
        w, s = self._msg_wrench[r.sensor], self._msg_sample[r.sensor]
        _fill_stamp(w.header.stamp, r.stamp_ns)
        _fill_wrench(w.wrench, r.wrench)
        self.pub_wrench[r.sensor].publish(w)
        _fill_stamp(s.header.stamp, r.stamp_ns)
        _fill_stamp(s.receive_stamp, r.receive_ns)
        s.device_time_s = r.device_time_s
        s.sequence = r.sequence
        s.status = r.status
        _fill_wrench(s.wrench, r.wrench)
        self.pub_sample[r.sensor].publish(s)

    def publish_total(self, total: FtTotal) -> None:
        m = self._msg_total
        _fill_stamp(m.header.stamp, total.stamp_ns)
        _fill_wrench(m.wrench, total.wrench)
        self.pub_total.publish(m)


class FtDriver(Node):
    def __init__(self, node_name: str = "ft_driver", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, FtDriverConfig)
        try:
            self.core = FtDriverCore(self.cfg)
        except ValueError as exc:  # calibration / pose validation
            raise ConfigError(f"node {self.get_fully_qualified_name()}: {exc}") from None
        foot = self.cfg.foot
        self.topics = FtTopics(self, tuple(self.core.sensors), foot)
        self._lock = threading.Lock()
        self._tare_event = threading.Event()
        self._tare_pending = False
        self.srv_tare = self.create_service(Trigger, "ft/tare", self._on_tare)
        # transports: shoe = one socket for both sensors; rdt = one socket per Net F/T box
        self.endpoints: list[tuple[UdpEndpoint, str | None]] = []
        if self.cfg.protocol == "shoe":
            self.endpoints.append((UdpEndpoint(self.cfg.bind_host, self.cfg.listen_port,
                                               self.cfg.allowed_sources, max_datagram_bytes=512), None))
        else:
            for i, s in enumerate(self.core.sensors):
                port = self.cfg.listen_port + i if self.cfg.listen_port else 0
                self.endpoints.append((UdpEndpoint(self.cfg.bind_host, port, self.cfg.allowed_sources,
                                                   max_datagram_bytes=512), s))
        self._latency_ns: dict[str, deque[int]] = {s: deque(maxlen=2000) for s in self.core.sensors}
        # arrival of the datagram completing a trigger -> ft/total_wrench published
        self.stages = StageStats(("decode_publish",))
        self._alive = dict.fromkeys(self.core.sensors, False)
        self._last_start_ns = dict.fromkeys(self.core.sensors, 0)
        self._rate_prev = {s: (time.monotonic(), 0) for s in self.core.sensors}
        self._rate_hz = dict.fromkeys(self.core.sensors, 0.0)
        self.diag = Diagnostics(self, self.cfg.diagnostics_period_s, hardware_id=f"{foot} F/T")
        for s in self.core.sensors:
            self.diag.add(f"ft {s}", functools.partial(self._diag_sensor, s))
        self.diag.add("ft transport", self._diag_transport)
        # latency: move everything allocated so far out of the collector's reach, so a full
        # (generation 2) collection no longer stalls the reader thread for ~10 ms
        gc.collect()
        gc.freeze()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="ft_reader", daemon=True)
        self._thread.start()
        for ep, only in self.endpoints:
            print(f"[ft_driver] {self.get_fully_qualified_name()} protocol={self.cfg.protocol} "
                  f"listening on {ep.address[0]}:{ep.port}" + (f" for {only}" if only else ""),
                  flush=True)

    # --- reader thread ------------------------------------------------------------------------
    def _run(self) -> None:
        set_thread_realtime(self.cfg.reader_rt_priority, (), self.get_logger())
        sel = selectors.DefaultSelector()
        for ep, s in self.endpoints:
            sel.register(ep.fileno(), selectors.EVENT_READ, (ep, s))
        while not self._stop.is_set():
            for key, _ in sel.select(POLL_S):
                ep, s = key.data
                for dg in ep.read_all():
                    self._handle(dg, s)
            self._housekeeping(time.time_ns())
        sel.close()

    def _handle(self, dg: Datagram, sensor: str | None) -> None:
        with self._lock:
            reading, total = self.core.process(dg.data, dg.receive_ns, sensor)
            tare_finished = self._tare_pending and self.core.tare_done()
        if tare_finished:
            self._tare_event.set()
        if reading is None:
            return
        self.topics.publish(reading)
        if total is not None:
            self.topics.publish_total(total)
            self.stages.add_ns("decode_publish", time.time_ns() - dg.receive_ns)
        self._latency_ns[reading.sensor].append(time.time_ns() - dg.receive_ns)

    def _housekeeping(self, now_ns: int) -> None:
        changed = False
        for s in self.core.sensors:
            alive = not self.core.stale(s, now_ns)
            if alive != self._alive[s]:
                self._alive[s] = alive
                changed = True
                if alive:
                    self.get_logger().info(f"{s} stream live", throttle_duration_sec=1.0)
                elif self.core.sensors[s].last_receive_ns is not None:
                    self.get_logger().warning(f"{s} stream stopped", throttle_duration_sec=1.0)
            if (self.cfg.protocol == "rdt" and not alive
                    and now_ns - self._last_start_ns[s] > max(self.cfg.keepalive_s, 0.05) * 1e9):
                with self._lock:
                    if self.core.sensors[s].last_receive_ns is not None:
                        self.core.start_requested(s)
                self._send_rdt(s, rdt_protocol.CMD_START)
                self._last_start_ns[s] = now_ns
        if changed:
            self.diag.publish()

    def _send_rdt(self, sensor: str, command: int) -> None:
        sc = self.cfg.sensor(sensor)
        for ep, s in self.endpoints:
            if s == sensor:
                ep.send(rdt_protocol.encode_request(command, 0), (sc.device_host, sc.device_port))

    # --- tare service -------------------------------------------------------------------------
    def _on_tare(self, request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        n = self.cfg.tare_samples
        self._tare_event.clear()
        with self._lock:
            self.core.start_tare(n)
            self._tare_pending = True
        ok = self._tare_event.wait(self.cfg.tare_timeout_s)
        with self._lock:
            self._tare_pending = False
            if not ok:
                self.core.cancel_tare()
            biases = {s: st.tare.bias for s, st in self.core.sensors.items()}
        response.success = ok
        if ok:
            response.message = f"tared over {n} samples: " + "; ".join(
                f"{s} bias F=({b[0]:.3f},{b[1]:.3f},{b[2]:.3f}) N T=({b[3]:.4f},{b[4]:.4f},{b[5]:.4f}) N m"
                for s, b in biases.items())
        else:
            response.message = (f"tare failed: fewer than {n} samples from every sensor within "
                                f"{self.cfg.tare_timeout_s} s; previous bias kept")
        self.get_logger().info(response.message)
        return response

    # --- diagnostics --------------------------------------------------------------------------
    def _diag_sensor(self, s: str, st: Status) -> None:
        now = time.monotonic()
        ss = self.core.sensors[s]
        t_prev, n_prev = self._rate_prev[s]
        if now - t_prev >= 0.2:
            self._rate_hz[s] = (ss.published - n_prev) / (now - t_prev)
            self._rate_prev[s] = (now, ss.published)
        lat = np.array(self._latency_ns[s], dtype=float) * 1e-6
        tr = ss.seq
        st.set("rate_hz", float(self._rate_hz[s]))
        st.set("published", ss.published)
        st.set("lost", tr.lost)
        st.set("duplicates", tr.duplicates)
        st.set("late", tr.late)
        st.set("restarts", tr.restarts)
        st.set("rollovers", tr.rollovers)
        st.set("status_errors", ss.status_errors)
        st.set("saturated_samples", ss.saturated)
        st.set("clock_offset_s", float(ss.clock.offset_s))
        st.set("clock_drift_ppm", float(ss.clock.drift_ppm))
        st.set("clock_resets", ss.clock.resets)
        st.set("latency_ms_p50", float(np.median(lat)) if lat.size else 0.0)
        st.set("latency_ms_p99", float(np.percentile(lat, 99)) if lat.size else 0.0)
        age = None if ss.last_receive_ns is None else (time.time_ns() - ss.last_receive_ns) * 1e-9
        st.set("last_sample_age_s", float(age) if age is not None else -1.0)
        if self.core.stale(s, time.time_ns()):
            st.worst(ERROR, "no data yet" if age is None
                     else f"stream stopped: no data for {age * 1e3:.0f} ms")
        elif ss.last is not None and ss.last.status:
            st.worst(WARN, f"device status 0x{ss.last.status:08x}")
        else:
            st.message = f"streaming at {self._rate_hz[s]:.0f} Hz"

    def _diag_transport(self, st: Status) -> None:
        for reason, n in sorted(self.core.malformed.items()):
            st.set(f"malformed_{reason}", n)
        st.set("malformed_total", sum(self.core.malformed.values()))
        for key in ("rejected_source", "oversized", "socket_error", "datagrams"):
            st.set(key, sum(ep.counters[key] for ep, _ in self.endpoints))
        st.set("pairs", self.core.pairer.paired)
        st.set("unpaired", self.core.pairer.unpaired)
        for s, ss in self.core.sensors.items():
            st.set(f"{s}_bias", " ".join(f"{b:.4g}" for b in ss.tare.bias))
        for k, v in self.stages.summary().items():
            st.set(k, v)
        st.message = f"{self.cfg.protocol} protocol, pairing by {self.cfg.pairing}"

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        if self.cfg.protocol == "rdt":
            for s in self.core.sensors:
                self._send_rdt(s, rdt_protocol.CMD_STOP)
        for ep, _ in self.endpoints:
            ep.close()


NODE_CLASS = FtDriver


def main() -> int:
    return run_node(FtDriver)


if __name__ == "__main__":
    raise SystemExit(main())

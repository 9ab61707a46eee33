"""psecr_reader: the 32-unit PSECR sole array over UDP -> ``psecr/readings`` (PsecrReadings).

Every frame is published (the socket is drained at each wake-up by a reader thread blocking in
``select``). Per unit: calibrated force [N] (0 where flagged), raw value, STATUS_* flags
(saturated, dead), position in ``shoe_<foot>`` and transverse section (SFI Sec. 3.1).
``header.stamp`` = frame time on the host clock (device clock mapped online), ``receive_stamp`` =
arrival. /diagnostics: rate, lost, malformed counts, clock offset, saturated / dead units; ERROR at
once when the stream stops. The transport is :class:`shoe_floor_ros.io.udp.DatagramSource`; a
serial reader implementing it drops in. Parameters: PsecrReaderConfig.
"""

from __future__ import annotations

import array
import gc
import selectors
import threading
import time

from rclpy.node import Node
from shoe_floor_msgs.msg import PsecrReadings

from shoe_floor_ros.config import ConfigError
from shoe_floor_ros.core.latency import StageStats
from shoe_floor_ros.core.psecr import protocol
from shoe_floor_ros.core.psecr.reader import PsecrOutput, PsecrReaderConfig, PsecrReaderCore
from shoe_floor_ros.core.timebase import ns_to_sec_nsec
from shoe_floor_ros.io.udp import UdpEndpoint
from shoe_floor_ros.ros.diagnostics import ERROR, WARN, Diagnostics, Status
from shoe_floor_ros.ros.params import declare_config
from shoe_floor_ros.ros.qos import for_topic
from shoe_floor_ros.ros.runner import run_node

POLL_S = 0.01


class PsecrTopic:
    """``psecr/readings`` of a node (the layout arrays built once). Used by psecr_reader and by
    the fused alert_chain."""

    def __init__(self, node: Node, core: PsecrReaderCore, foot: str) -> None:
        lay = core.layout
        self._x = array.array("d", lay.x_m)
        self._y = array.array("d", lay.y_m)
        self._sec = array.array("H", lay.section_index)
        self.frame_id = f"shoe_{foot}"
        self.pub = node.create_publisher(PsecrReadings, "psecr/readings", for_topic("psecr/readings"))

    def publish(self, o: PsecrOutput) -> None:
        m = PsecrReadings()
        m.header.stamp.sec, m.header.stamp.nanosec = ns_to_sec_nsec(o.stamp_ns)
        m.header.frame_id = self.frame_id
        m.receive_stamp.sec, m.receive_stamp.nanosec = ns_to_sec_nsec(o.receive_ns)
        m.sequence = o.sequence
        m.force_n = array.array("d", o.force_n.tolist())
        m.raw = array.array("d", o.raw.tolist())
        m.status = array.array("B", o.status.tolist())
        m.unit_x_m = self._x
        m.unit_y_m = self._y
        m.section_index = self._sec
        self.pub.publish(m)


class PsecrReader(Node):
    def __init__(self, node_name: str = "psecr_reader", namespace: str = "") -> None:
        super().__init__(node_name, namespace=namespace)
        self.cfg = declare_config(self, PsecrReaderConfig)
        try:
            self.core = PsecrReaderCore(self.cfg)
        except (ValueError, OSError, KeyError) as exc:  # calibration curve, layout file
            raise ConfigError(f"node {self.get_fully_qualified_name()}: {exc}") from None
        self.topic = PsecrTopic(self, self.core, self.cfg.foot)
        self.endpoint = UdpEndpoint(self.cfg.bind_host, self.cfg.listen_port, self.cfg.allowed_sources,
                                    max_datagram_bytes=protocol.frame_size(self.cfg.n_units) + 64)
        self._alive = False
        self.stages = StageStats(("decode_publish",))   # datagram arrival -> published
        self._rate = (time.monotonic(), 0, 0.0)
        self.diag = Diagnostics(self, self.cfg.diagnostics_period_s, hardware_id=f"{self.cfg.foot} PSECR")
        self.diag.add("psecr", self._diag)
        # latency: move everything allocated so far out of the collector's reach, so a full
        # (generation 2) collection no longer stalls the reader thread for ~10 ms
        gc.collect()
        gc.freeze()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="psecr_reader", daemon=True)
        self._thread.start()
        print(f"[psecr_reader] {self.get_fully_qualified_name()} listening on "
              f"{self.endpoint.address[0]}:{self.endpoint.port}", flush=True)

    def _run(self) -> None:
        sel = selectors.DefaultSelector()
        sel.register(self.endpoint.fileno(), selectors.EVENT_READ)
        while not self._stop.is_set():
            if sel.select(POLL_S):
                for dg in self.endpoint.read_all():
                    out = self.core.process(dg.data, dg.receive_ns)
                    if out is not None:
                        self.topic.publish(out)
                        self.stages.add_ns("decode_publish", time.time_ns() - dg.receive_ns)
            alive = not self.core.stale(time.time_ns())
            if alive != self._alive:
                self._alive = alive
                self.diag.publish()
        sel.close()

    def _diag(self, st: Status) -> None:
        c = self.core
        now = time.monotonic()
        t_prev, n_prev, rate = self._rate
        if now - t_prev >= 0.2:
            rate = (c.published - n_prev) / (now - t_prev)
            self._rate = (now, c.published, rate)
        sat, dead = c.unit_counts()
        st.set("rate_hz", float(rate))
        st.set("published", c.published)
        st.set("lost", c.seq.lost)
        st.set("duplicates", c.seq.duplicates)
        st.set("late", c.seq.late)
        st.set("restarts", c.seq.restarts)
        for reason, n in sorted(c.malformed.items()):
            st.set(f"malformed_{reason}", n)
        st.set("malformed_total", sum(c.malformed.values()))
        for key in ("rejected_source", "oversized"):
            st.set(key, self.endpoint.counters[key])
        st.set("clock_offset_s", float(c.clock.offset_s))
        st.set("clock_drift_ppm", float(c.clock.drift_ppm))
        st.set("saturated_units", sat)
        st.set("dead_units", dead)
        st.set("saturated_frames", c.saturated_frames)
        for k, v in self.stages.summary().items():
            st.set(k, v)
        if c.stale(time.time_ns()):
            age = None if c.last_receive_ns is None else (time.time_ns() - c.last_receive_ns) * 1e-9
            st.worst(ERROR, "no data yet" if age is None
                     else f"stream stopped: no data for {age * 1e3:.0f} ms")
        elif dead:
            st.worst(WARN, f"{dead} dead unit(s)")
        elif sat:
            st.worst(WARN, f"{sat} saturated unit(s)")
        else:
            st.message = f"streaming at {rate:.0f} Hz"

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2.0)
        self.endpoint.close()


NODE_CLASS = PsecrReader


def main() -> int:
    return run_node(PsecrReader)


if __name__ == "__main__":
    raise SystemExit(main())

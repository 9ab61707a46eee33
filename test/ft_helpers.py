"""Helpers for the driver tests: an in-process rclpy collector on its own context (spun by a thread),
driver start-up in a child process, and a raw UDP sender on loopback."""

from __future__ import annotations

import re
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

DEEP_BEST_EFFORT = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000,
                              reliability=ReliabilityPolicy.BEST_EFFORT)
# Stale-stream tests run with the periodic diagnostics 30 s apart, so an ERROR/OK within this bound
# can only come from the watchdog's on-change report; the 100 ms target itself is a benchmark figure
# (`shoe-floor bench stale`).
STALE_REPORT_BOUND_NS = 1_000_000_000
DIAG_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000, reliability=ReliabilityPolicy.RELIABLE)


class Collector:
    """Subscribes to topics and /diagnostics, storing (host receive ns, message) in order."""

    def __init__(self, topics: dict[str, type]) -> None:
        self.ctx = Context()
        rclpy.init(context=self.ctx, args=[sys.argv[0]])
        self.node = rclpy.create_node("test_collector", context=self.ctx)
        self.msgs: dict[str, list] = {t: [] for t in topics}
        self.diags: list[tuple[int, object]] = []  # (publish ns, DiagnosticStatus)
        self._cv = threading.Condition()
        self.subs = {t: self.node.create_subscription(cls, t, self._cb(t), DEEP_BEST_EFFORT)
                     for t, cls in topics.items()}
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, DIAG_QOS)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        while self.ctx.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:  # noqa: BLE001 - shutdown races
                break

    def _cb(self, topic: str) -> Callable[[object], None]:
        def f(msg: object) -> None:
            with self._cv:
                self.msgs[topic].append(msg)
                self._cv.notify_all()
        return f

    def _on_diag(self, arr: DiagnosticArray) -> None:
        t = arr.header.stamp.sec * 1_000_000_000 + arr.header.stamp.nanosec  # publish time
        with self._cv:
            for st in arr.status:
                self.diags.append((t, st))
            self._cv.notify_all()

    def wait(self, pred: Callable[[], bool], timeout_s: float = 10.0, what: str = "condition") -> None:
        deadline = time.monotonic() + timeout_s
        with self._cv:
            while not pred():
                left = deadline - time.monotonic()
                if left <= 0:
                    raise AssertionError(f"timed out waiting for {what}")
                self._cv.wait(min(left, 0.05))

    def wait_matched(self, timeout_s: float = 10.0) -> None:
        deadline = time.monotonic() + timeout_s
        while not all(s.get_publisher_count() > 0 for s in self.subs.values()):
            if time.monotonic() > deadline:
                raise AssertionError("publishers not discovered")
            time.sleep(0.01)

    def diag_values(self, name_part: str) -> dict[str, str] | None:
        with self._cv:
            for _, st in reversed(self.diags):
                if name_part in st.name:
                    return {kv.key: kv.value for kv in st.values}
        return None

    def diag_levels(self, name_part: str) -> list[tuple[int, int]]:
        with self._cv:
            return [(t, st.level[0] if isinstance(st.level, bytes) else int(st.level))
                    for t, st in self.diags if name_part in st.name]

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.ctx)
        self._thread.join(2.0)


def freeze_until_error(proc: Any, collector: Collector, name_part: str) -> int:
    """Stop the device process (SIGSTOP) until the driver reports ERROR on ``name_part``, then
    resume it (SIGCONT); returns the ERROR report's stamp. The stale-stream tests run with the
    periodic diagnostics far away (``STALE_REPORT_BOUND_NS``), so this is the watchdog's report."""
    proc.send_signal(signal.SIGSTOP)
    t_stop = time.time_ns()
    try:
        collector.wait(lambda: any(lv == 2 and t > t_stop for t, lv in collector.diag_levels(name_part)),
                       what=f"ERROR on {name_part} after the stream stopped")
    finally:
        proc.send_signal(signal.SIGCONT)
    return min(t for t, lv in collector.diag_levels(name_part) if lv == 2 and t > t_stop)


def node_cmd(module: str, namespace: str, *params: str) -> list[str]:
    args = [sys.executable, "-m", f"shoe_floor_ros.nodes.{module}", "--ros-args", "-r", f"__ns:={namespace}"]
    for p in params:
        args += ["-p", p]
    return args


def listening_ports(proc, count: int = 1, text: str = "listening on") -> list[int]:
    lines = proc.wait_for(text, count=count, timeout_s=20.0)
    return [int(re.search(r"127\.0\.0\.1:(\d+)", ln).group(1)) for ln in lines]


class Sender:
    """A UDP socket on loopback (``host`` may be another 127/8 address: a foreign source)."""

    def __init__(self, host: str = "127.0.0.1") -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind((host, 0))

    def send(self, data: bytes, port: int) -> None:
        self.sock.sendto(data, ("127.0.0.1", port))

    def close(self) -> None:
        self.sock.close()


def pace(t0_ns: int, k: int, period_ns: int) -> None:
    """Sleep until trigger ``k`` of a device clock started at ``t0_ns`` (host perf counter)."""
    left = (t0_ns + k * period_ns - time.perf_counter_ns()) * 1e-9
    if left > 0:
        time.sleep(left)


def prime(collector: Collector, topics: list[str], send_trigger: Callable[[int], None], period_ns: int,
          t0_perf_ns: int, timeout_s: float = 10.0) -> int:
    """Send triggers 0, 1, ... until every topic has delivered one message: DDS discovery is then
    complete on both sides (a publisher drops messages until it has matched the subscriber).
    Returns the next trigger index; the collector is cleared."""
    k = 0
    deadline = time.monotonic() + timeout_s
    while not all(collector.msgs[t] for t in topics):
        if time.monotonic() > deadline:
            raise AssertionError(f"nothing received on {topics}")
        pace(t0_perf_ns, k, period_ns)
        send_trigger(k)
        k += 1
    # quiescence: the primers still in flight have landed when nothing new arrives for 100 ms
    seen = -1
    while seen != sum(len(v) for v in collector.msgs.values()):
        seen = sum(len(v) for v in collector.msgs.values())
        time.sleep(0.1)
    with collector._cv:
        for t in collector.msgs:
            collector.msgs[t].clear()
    return k


def free_udp_port() -> int:
    """A port free now on 127.0.0.1 (for a device that must be configured before it starts)."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])

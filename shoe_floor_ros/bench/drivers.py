"""``shoe-floor bench drivers``: datagram sent -> WrenchStamped received in another process.

Three processes on one isolated DDS domain (loopback): a device sender (shoe protocol, both F/T
sensors, paced at the rate), the real ft_driver node, and this process subscribing to
``ft/hindfoot/wrench`` and ``ft/forefoot/wrench``. The sender records the host time of every
``sendto``; the wrench carries the trigger index (raw torque z channel), so each
received message is matched to its datagram: latency = receive time here - send time there, loss =
datagrams never delivered. DDS discovery is completed by a priming stream before the measured one.
Baselines in the same run: the same sender to a plain UDP socket in this process (no driver, no
DDS), and a plain rclpy WrenchStamped publisher process to this process (DDS, no driver): the
driver's share of the latency is its excess over the latter.
The receiving process runs with its cyclic garbage collector paused during the measurement (its
own GC pauses are a consumer's, not the driver's); the driver runs exactly as configured.
Target: zero loss, p99 <= 1 ms at 1 kHz x 2 sensors. Last stdout line: JSON.
"""

from __future__ import annotations

import argparse
import gc
import json
import multiprocessing as mp
import os
import random
import socket
import sys
import time
from typing import Any

import numpy as np

from shoe_floor_ros.bench._node_process import NodeProcess, private_node
from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.ros.livegraph import free_udp_port

SENSORS = ("hindfoot", "forefoot")
CPT = 1000.0  # torque z = trigger index / 1000 N m: identifies the datagram, well inside the range check


def _sender(port: int, rate_hz: float, n: int, send_ns: Any, go: Any, done: Any, k_start: Any) -> None:
    """Child process: prime until ``go``, then send ``n`` triggers (2 datagrams each), recording times."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    period = round(1e9 / rate_hz)
    t0 = time.perf_counter_ns()
    k = 0
    first = None
    buf = np.frombuffer(send_ns.get_obj(), dtype=np.int64).reshape(2, n)
    while True:
        due = t0 + k * period
        while (left := due - time.perf_counter_ns()) > 0:
            if left > 200_000:
                time.sleep((left - 100_000) * 1e-9)
        if first is None and go.is_set():
            first = k
            k_start.value = k
        for j in range(2):
            data = shoe.encode(shoe.ShoeFtPacket(j, k, k * period, (0.0, 0.0, 1000.0, 0.0, 0.0, float(k))))
            t_send = time.time_ns()  # before: on loopback the receivers may run before sendto returns
            sock.sendto(data, ("127.0.0.1", port))
            if first is not None:
                buf[j, k - first] = t_send
        k += 1
        if first is not None and k - first >= n:
            break
        if first is None and k * period > 30e9:
            break
    done.set()


def _dds_publisher(rate_hz: float, n: int, env: dict[str, str]) -> None:
    """Child process for the DDS baseline: WrenchStamped on two topics, header stamp = publish
    time, torque z = index (-1 while priming), after the subscriber has matched."""
    os.environ.update(env)
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import qos_profile_sensor_data

    rclpy.init(args=[sys.argv[0]])
    node = rclpy.create_node("bench_dds_publisher")
    pubs = [node.create_publisher(WrenchStamped, f"/bench_dds/{s}", qos_profile_sensor_data) for s in SENSORS]
    deadline = time.monotonic() + 30
    while not all(p.get_subscription_count() for p in pubs) and time.monotonic() < deadline:
        time.sleep(0.01)
    msg = WrenchStamped()
    period = round(1e9 / rate_hz)
    n_prime = int(0.5 * rate_hz)
    t0 = time.perf_counter_ns()
    for k in range(n_prime + n):
        while (left := t0 + k * period - time.perf_counter_ns()) > 0:
            if left > 200_000:
                time.sleep((left - 100_000) * 1e-9)
        msg.wrench.torque.z = float(k - n_prime) if k >= n_prime else -1.0
        for p in pubs:
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
            p.publish(msg)
    time.sleep(0.5)
    node.destroy_node()
    rclpy.try_shutdown()


def _dds_baseline(rate_hz: float, duration_s: float, env: dict[str, str]) -> np.ndarray:
    """Plain rclpy WrenchStamped publisher process -> this process, two topics, no driver."""
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    n = int(rate_hz * duration_s)
    lat: list[float] = []

    def cb(msg: WrenchStamped) -> None:
        t = time.time_ns()
        if msg.wrench.torque.z >= 0:
            lat.append((t - msg.header.stamp.sec * 1_000_000_000 - msg.header.stamp.nanosec) * 1e-6)

    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000, reliability=ReliabilityPolicy.BEST_EFFORT)
    with private_node("bench_dds_baseline") as (node, ex):
        for s in SENSORS:
            node.create_subscription(WrenchStamped, f"/bench_dds/{s}", cb, qos)
        proc = mp.get_context("spawn").Process(target=_dds_publisher, args=(rate_hz, n, env))
        proc.start()
        gc.collect()
        gc.freeze()
        gc.disable()
        try:
            deadline = time.monotonic() + duration_s + 30
            while proc.is_alive() and len(lat) < 2 * n and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.05)
        finally:
            gc.enable()
            proc.join(5)
    return np.asarray(lat)


def _stats(lat_ms: np.ndarray) -> tuple[float, float, float]:
    if lat_ms.size == 0:
        return float("nan"), float("nan"), float("nan")
    return float(np.median(lat_ms)), float(np.percentile(lat_ms, 99)), float(lat_ms.max())


def _udp_baseline(rate_hz: float, n: int) -> np.ndarray:
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    ctx = mp.get_context("spawn")
    send = ctx.Array("q", 2 * n)
    go, done, k0 = ctx.Event(), ctx.Event(), ctx.Value("q", -1)
    go.set()
    p = ctx.Process(target=_sender, args=(rx.getsockname()[1], rate_hz, n, send, go, done, k0))
    p.start()
    rx.settimeout(10.0)
    recv = np.zeros((2, n), np.int64)
    got = 0
    while got < 2 * n:
        try:
            d = rx.recv(64)
        except TimeoutError:
            break
        t = time.time_ns()
        pkt = shoe.decode(d)
        i = pkt.sequence - max(k0.value, 0)
        if 0 <= i < n:
            recv[pkt.sensor_id, i] = t
            got += 1
    p.join(5)
    rx.close()
    s = np.frombuffer(memoryview(send.get_obj()), dtype=np.int64).reshape(2, n)
    ok = recv > 0
    return (recv[ok] - s[ok]) * 1e-6


def _run_rate(rate_hz: float, duration_s: float, env: dict[str, str], rt_priority: int) -> dict[str, Any]:
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    n = int(rate_hz * duration_s)
    port = free_udp_port()
    drv = NodeProcess("ft_driver", {
        "listen_port": port, "hindfoot.counts_per_torque": CPT, "forefoot.counts_per_torque": CPT,
        "hindfoot.rate_hz": rate_hz, "forefoot.rate_hz": rate_hz, "reader_rt_priority": rt_priority},
        env)
    with drv, private_node("bench_drivers") as (node, ex):
        recv = np.zeros((2, n), np.int64)
        counts = [0, 0]
        k0 = mp.get_context("spawn").Value("q", -1)
        primed = [False]

        def cb(j: int):
            def f(msg: WrenchStamped) -> None:
                t = time.time_ns()
                primed[0] = True
                i = round(msg.wrench.torque.z * CPT) - k0.value
                if k0.value >= 0 and 0 <= i < n:
                    recv[j, i] = t
                    counts[j] += 1
            return f

        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10000,
                         reliability=ReliabilityPolicy.BEST_EFFORT)
        subs = [node.create_subscription(WrenchStamped, f"/bench/ft/{s}/wrench", cb(j), qos)
                for j, s in enumerate(SENSORS)]
        inside: dict[str, dict[str, str]] = {}

        def on_diag(arr: DiagnosticArray) -> None:
            for st in arr.status:
                for sensor in SENSORS:
                    if st.name.endswith(f"ft {sensor}"):
                        inside[sensor] = {kv.key: kv.value for kv in st.values}

        node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 100)
        mctx = mp.get_context("spawn")
        send = mctx.Array("q", 2 * n)
        go, done = mctx.Event(), mctx.Event()
        proc = mctx.Process(target=_sender, args=(port, rate_hz, n, send, go, done, k0))
        try:
            deadline = time.monotonic() + 30
            while not all(s.get_publisher_count() for s in subs) and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.02)
            proc.start()
            while not primed[0] and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.02)
            # priming arrived: discovery is complete both ways; let in-flight primers land, then measure
            t_quiet = time.monotonic() + 0.2
            while time.monotonic() < t_quiet:
                ex.spin_once(timeout_sec=0.01)
            # the receiver is a consumer like any node: keep its own garbage-collector pauses (tens of
            # ms with rclpy loaded) out of the driver's figures
            gc.collect()
            gc.freeze()
            gc.disable()
            go.set()
            t_end = time.monotonic() + duration_s + 20
            while time.monotonic() < t_end and not (done.is_set() and sum(counts) >= 2 * n):
                ex.spin_once(timeout_sec=0.05)
                if done.is_set() and t_end > time.monotonic() + 1.0:
                    t_end = time.monotonic() + 1.0  # drain for at most 1 s after the last datagram
            t_diag = time.monotonic() + 1.5  # one more diagnostics period: the driver's own figures
            while time.monotonic() < t_diag:
                ex.spin_once(timeout_sec=0.05)
        finally:
            gc.enable()
            proc.join(5)
    sent = np.frombuffer(memoryview(send.get_obj()), dtype=np.int64).reshape(2, n)
    ok = (recv > 0) & (sent > 0)
    lat = (recv[ok] - sent[ok]) * 1e-6
    if os.environ.get("BENCH_DUMP"):
        np.save(f"{os.environ['BENCH_DUMP']}_{int(rate_hz)}.npy", (recv - sent) * 1e-6)
    med, p99, mx = _stats(lat)
    per = {s: _stats((recv[j][ok[j]] - sent[j][ok[j]]) * 1e-6) for j, s in enumerate(SENSORS)}
    return {"rate_hz": rate_hz, "sent": int(2 * n), "received": int(ok.sum()),
            "loss": float(1 - ok.sum() / (2 * n)), "median_ms": med, "p99_ms": p99, "max_ms": mx,
            "per_sensor": per,
            "inside_p50_ms": max(float(inside.get(x, {}).get("latency_ms_p50", "nan")) for x in SENSORS),
            "inside_p99_ms": max(float(inside.get(x, {}).get("latency_ms_p99", "nan")) for x in SENSORS)}


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench drivers") -> int:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    p.add_argument("--duration-100hz-s", type=float, default=10.0)
    p.add_argument("--duration-1khz-s", type=float, default=8.0)
    p.add_argument("--baseline-s", type=float, default=2.0,
                   help="length of each baseline at 1 kHz (plain UDP; plain rclpy pub/sub)")
    p.add_argument("--rt-priority", type=int, default=10,
                   help="driver reader_rt_priority (SCHED_FIFO; 0 = normal scheduling)")
    args = p.parse_args(argv)
    env = {**os.environ, "ROS_DOMAIN_ID": os.environ.get("ROS_DOMAIN_ID") or str(random.randint(120, 200)),
           "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "PYTHONUNBUFFERED": "1"}
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    t_start = time.monotonic()
    base = _udp_baseline(1000.0, int(1000 * args.baseline_s))
    b_med, b_p99, _ = _stats(base)
    dds = _dds_baseline(1000.0, args.baseline_s, env)
    d_med, d_p99, _ = _stats(dds)
    runs = [_run_rate(100.0, args.duration_100hz_s, env, args.rt_priority),
            _run_rate(1000.0, args.duration_1khz_s, env, args.rt_priority)]
    print(f"{prog}: sent -> WrenchStamped received in another process, 2 sensors, shoe protocol")
    print(f"{'rate':>8} {'datagrams':>10} {'received':>9} {'loss':>8} {'median ms':>10} {'p99 ms':>8} "
          f"{'max ms':>8} {'p99 vs UDP':>11}")
    for r in runs:
        print(f"{r['rate_hz']:>6.0f}Hz {r['sent']:>10d} {r['received']:>9d} {r['loss']:>8.4f} "
              f"{r['median_ms']:>10.3f} {r['p99_ms']:>8.3f} {r['max_ms']:>8.2f} "
              f"{r['p99_ms'] / b_p99:>10.1f}x")
        for s, (m, q, x) in r["per_sensor"].items():
            print(f"{'':>8} {s:>10}: median {m:.3f} ms, p99 {q:.3f} ms, max {x:.2f} ms")
        print(f"{'':>8} inside the driver (kernel arrival -> published, last 2000 per sensor, "
              f"/diagnostics): median {r['inside_p50_ms']:.3f} ms, p99 {r['inside_p99_ms']:.3f} ms")
    print(f"baseline (plain UDP to this process, 1 kHz x 2, no driver, no DDS): median {b_med:.3f} ms, "
          f"p99 {b_p99:.3f} ms over {base.size} datagrams")
    print(f"baseline (plain rclpy WrenchStamped publisher process -> this process, 1 kHz x 2 topics, "
          f"no driver): median {d_med:.3f} ms, p99 {d_p99:.3f} ms over {dds.size} messages, "
          f"loss {1 - dds.size / (2 * int(1000 * args.baseline_s)):.4f}")
    print(f"driver p99 / DDS-only p99 at 1 kHz: {runs[1]['p99_ms'] / d_p99:.2f}")
    ok = runs[1]["loss"] == 0 and runs[1]["p99_ms"] <= 1.0
    print(f"target (zero loss, p99 <= 1 ms at 1 kHz x 2): {'met' if ok else 'NOT met'}; "
          f"reader thread SCHED_FIFO {args.rt_priority}; wall time {time.monotonic() - t_start:.1f} s; "
          f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    r100, r1k = runs
    print(json.dumps({
        "p99_ms_1khz": round(r1k["p99_ms"], 4), "loss_1khz": r1k["loss"],
        "p99_ms_100hz": round(r100["p99_ms"], 4), "loss_100hz": r100["loss"],
        "median_ms_1khz": round(r1k["median_ms"], 4), "median_ms_100hz": round(r100["median_ms"], 4),
        "max_ms_1khz": round(r1k["max_ms"], 3), "datagrams_1khz": r1k["sent"],
        "datagrams_100hz": r100["sent"], "udp_baseline_p99_ms_1khz": round(b_p99, 4),
        "p99_ratio_vs_udp_1khz": round(r1k["p99_ms"] / b_p99, 2),
        "driver_internal_p99_ms_1khz": r1k["inside_p99_ms"],
        "driver_internal_p99_ms_100hz": r100["inside_p99_ms"],
        "dds_baseline_p99_ms_1khz": round(d_p99, 4), "dds_baseline_median_ms_1khz": round(d_med, 4),
        "p99_ratio_vs_dds_1khz": round(r1k["p99_ms"] / d_p99, 2), "target_met": ok,
        "load_average": round(os.getloadavg()[0], 2)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

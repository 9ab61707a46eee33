"""ft_driver as a real process on a real DDS graph, driven over real UDP sockets on loopback:
shoe protocol values / stamps / gaps / total wrench, an ATI RDT box (start request, sequence
rollover, status word, stop on exit), the RDT emulator end to end with a silence (ERROR within
100 ms, recovery), and the tare service."""

from __future__ import annotations

import socket
import threading
import time
from pathlib import Path

import pytest
from ft_helpers import (
    STALE_REPORT_BOUND_NS,
    Collector,
    Sender,
    free_udp_port,
    freeze_until_error,
    listening_ports,
    node_cmd,
    pace,
    prime,
)
from geometry_msgs.msg import WrenchStamped
from shoe_floor_msgs.msg import FtSample
from std_srvs.srv import Trigger

from shoe_floor_ros.core.ft import rdt_protocol as rdt
from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.core.timebase import stamp_to_ns

CPF = 1_000_000.0  # default counts per force / torque
TOPICS = {
    "/left/ft/hindfoot/sample": FtSample, "/left/ft/forefoot/sample": FtSample,
    "/left/ft/hindfoot/wrench": WrenchStamped, "/left/ft/forefoot/wrench": WrenchStamped,
    "/left/ft/total_wrench": WrenchStamped,
}


@pytest.fixture
def make_collector():
    made: list[Collector] = []

    def make(topics: dict[str, type] = TOPICS) -> Collector:
        made.append(Collector(topics))
        return made[-1]
    yield make
    for c in made:
        c.close()


@pytest.fixture
def collector(make_collector) -> Collector:
    return make_collector()


def _raw(fx: float, fz: float, tx: float = 0.0) -> tuple[float, ...]:
    return (fx * CPF, 0.0, fz * CPF, tx * CPF, 0.0, 0.0)


def test_shoe_protocol_values_stamps_gaps_and_total(spawn, collector: Collector) -> None:
    drv = spawn(*node_cmd("ft_driver", "/left", "listen_port:=0"))
    (port,) = listening_ports(drv)
    collector.wait_matched()
    tx = Sender()
    period = 5_000_000
    t0_perf, t0_host = time.perf_counter_ns(), time.time_ns()
    lost_fore = set()

    def trigger(k: int) -> None:
        tx.send(shoe.encode(shoe.ShoeFtPacket(shoe.SENSOR_HINDFOOT, k, k * period, _raw(-30.0, 300.0))), port)
        if k not in lost_fore:
            tx.send(shoe.encode(shoe.ShoeFtPacket(shoe.SENSOR_FOREFOOT, k, k * period, _raw(10.0, 100.0))),
                    port)

    k0 = prime(collector, list(TOPICS), trigger, period, t0_perf)
    n = 60
    lost_fore.add(k0 + 20)
    for k in range(k0, k0 + n):
        pace(t0_perf, k, period)
        trigger(k)
    m = collector.msgs

    def ours(topic: str) -> list:  # a primer delayed by a VM stall may land after prime() cleared
        return [s for s in m[topic] if s.sequence >= k0]

    def since_first(topic: str) -> list:
        first = min((stamp_to_ns(s.header.stamp) for s in ours("/left/ft/hindfoot/sample")), default=0)
        return [w for w in m[topic] if stamp_to_ns(w.header.stamp) >= first - period // 2]

    collector.wait(lambda: len(ours("/left/ft/hindfoot/sample")) == n
                   and len(ours("/left/ft/forefoot/sample")) == n - 1
                   and len(since_first("/left/ft/total_wrench")) == n - 1, what="every datagram published")
    hind, fore = ours("/left/ft/hindfoot/sample"), ours("/left/ft/forefoot/sample")
    assert [s.sequence for s in hind] == list(range(k0, k0 + n))
    assert [s.sequence for s in fore] == [k for k in range(k0, k0 + n) if k not in lost_fore]
    assert all(s.header.frame_id == "left_hindfoot_ft" for s in hind)
    assert hind[-1].wrench.force.z == pytest.approx(300.0) and hind[-1].wrench.force.x == pytest.approx(-30.0)
    assert fore[-1].wrench.force.z == pytest.approx(100.0)
    assert [stamp_to_ns(w.header.stamp) for w in since_first("/left/ft/hindfoot/wrench")] == [
        stamp_to_ns(s.header.stamp) for s in hind]
    # header.stamp = device time mapped to the host clock: close to the true send schedule, and never
    # later than the receive time; device_time_s is the raw device clock
    for k, s in enumerate(hind, start=k0):
        stamp, recv = stamp_to_ns(s.header.stamp), stamp_to_ns(s.receive_stamp)
        assert stamp <= recv
        assert s.device_time_s == pytest.approx(k * period * 1e-9)
        assert abs(stamp - (t0_host + k * period)) < 2_000_000, k
    tot = m["/left/ft/total_wrench"][-1]
    assert tot.header.frame_id == "shoe_left"
    assert tot.wrench.force.z == pytest.approx(400.0) and tot.wrench.force.x == pytest.approx(-20.0)
    # hindfoot at (0.05, 0, 0.017), forefoot at (0.19, 0, 0.012) in shoe_left
    assert tot.wrench.torque.y == pytest.approx(-(0.05 * 300 + 0.19 * 100) + 0.017 * -30 + 0.012 * 10)
    collector.wait(lambda: (collector.diag_values("ft forefoot") or {}).get("lost") == "1",
                   what="forefoot lost=1 on /diagnostics")
    assert collector.diag_values("ft transport")["unpaired"] == "1"
    tx.close()


def test_rdt_box_start_rollover_status_and_stop(spawn, collector: Collector) -> None:
    box = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    box.bind(("127.0.0.1", 0))
    box.settimeout(20.0)
    drv = spawn(*node_cmd("ft_driver", "/left", "protocol:=rdt", "listen_port:=0", "forefoot.enabled:=false",
                          f"hindfoot.device_port:={box.getsockname()[1]}", "hindfoot.rate_hz:=200.0"))
    req, driver_addr = box.recvfrom(64)
    assert req == rdt.encode_request(rdt.CMD_START, 0)
    assert rdt.decode_request(req) == (rdt.CMD_START, 0)
    base = 2**32 - 3000
    t0 = time.perf_counter_ns()

    def record(k: int, seq: int, status: int = 0) -> None:
        box.sendto(rdt.encode_record(rdt.RdtRecord(seq, 1000 + k, status, (0, 0, 250_000_000, 0, 0, 0))),
                   driver_addr)

    k0 = prime(collector, ["/left/ft/hindfoot/sample"], lambda k: record(k, base + k), 5_000_000, t0)
    start = 2**32 - 5
    seqs = [(start + i) % 2**32 for i in range(12) if i != 7]  # one lost, across the rollover
    lost = start - (base + k0 - 1) - 1 + 1
    for i, seq in enumerate(seqs):
        pace(t0, k0 + i, 5_000_000)
        record(k0 + i, seq, 0x8001 if i == 3 else 0)
    m = collector.msgs["/left/ft/hindfoot/sample"]
    collector.wait(lambda: len(m) == len(seqs), what="all RDT records")
    assert [s.sequence for s in m] == seqs
    assert [s.status for s in m][3] == 0x8001
    assert m[-1].wrench.force.z == pytest.approx(250.0)
    collector.wait(lambda: (collector.diag_values("ft hindfoot") or {}).get("lost") == str(lost),
                   what=f"lost={lost}")
    d = collector.diag_values("ft hindfoot")
    assert d["rollovers"] == "1" and d["status_errors"] == "1"
    collector.wait(lambda: len(collector.msgs["/left/ft/total_wrench"]) == len(seqs),
                   what="one sensor: total = it")
    drv.stop()
    reqs = []
    while True:  # start requests repeat while the stream is stale; the last one is the stop
        data, _ = box.recvfrom(64)
        reqs.append(rdt.decode_request(data)[0])
        if reqs[-1] == rdt.CMD_STOP:
            break
    box.close()


def test_rdt_emulator_two_boxes_stream_stop_error_within_100ms_and_recovery(
        spawn, shoe_floor, make_collector, tmp_path: Path) -> None:
    collector = make_collector({t: TOPICS[t] for t in ("/left/ft/hindfoot/sample", "/left/ft/total_wrench")})
    csv = tmp_path / "const.csv"
    cols = ["t_s"] + [f"{s}_{c}" for s in ("hindfoot", "forefoot")
                      for c in ("fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm")]
    csv.write_text(",".join(cols) + "\n0,-5,0,300,0,0,0,5,0,100,0,0,0\n1,-5,0,300,0,0,0,5,0,100,0,0,0\n")
    hp, fp = free_udp_port(), free_udp_port()
    drv = spawn(*node_cmd("ft_driver", "/left", "protocol:=rdt", "listen_port:=0", "pairing:=stamp",
                          "keepalive_s:=0.1", "diagnostics_period_s:=30.0",
                          "hindfoot.rate_hz:=200.0", "forefoot.rate_hz:=200.0",
                          f"hindfoot.device_port:={hp}", f"forefoot.device_port:={fp}"))
    listening_ports(drv, 2)
    # the boxes come up after the driver: it keeps requesting the stream until they answer
    emu = spawn(*shoe_floor, "emulate", "ft", "--protocol", "rdt", "--port-hindfoot", str(hp),
                "--port-forefoot", str(fp), "--rate-hz", "200", "--source", f"csv:{csv}")
    emu.wait_for("rdt hindfoot: start from")
    emu.wait_for("rdt forefoot: start from")
    tot = collector.msgs["/left/ft/total_wrench"]
    collector.wait(lambda: len(tot) > 20, what="total wrench")
    assert tot[-1].wrench.force.z == pytest.approx(400.0, abs=1e-3)
    assert tot[-1].wrench.force.x == pytest.approx(0.0, abs=1e-3)
    hind = collector.msgs["/left/ft/hindfoot/sample"]
    # the stream stops: the boxes freeze (SIGSTOP) until the driver has reported it, then resume
    t_err = freeze_until_error(emu.p, collector, "ft hindfoot")
    n_before = len(hind)
    collector.wait(lambda: len(hind) > n_before + 20, what="the stream resumed")
    recv = [stamp_to_ns(s.receive_stamp) for s in list(hind)]
    last_before = max(r for r in recv if r < t_err)
    first_after = min(r for r in recv if r > t_err)
    # the periodic report is 30 s away: an ERROR this soon was published by the watchdog itself. The
    # 100 ms target is a timing figure, measured by `shoe-floor bench stale` (many stops,
    # percentiles); here a VM stall must not fail the behaviour.
    assert t_err - last_before < STALE_REPORT_BOUND_NS, (t_err - last_before) / 1e6
    collector.wait(lambda: any(lv == 0 and t > first_after for t, lv in collector.diag_levels("ft hindfoot")),
                   what="recovery to OK")
    t_ok = min(t for t, lv in collector.diag_levels("ft hindfoot") if lv == 0 and t > first_after)
    assert t_ok - first_after < STALE_REPORT_BOUND_NS, (t_ok - first_after) / 1e6
    drv.stop()
    emu.wait_for("rdt hindfoot: stop from")
    emu.wait_for("rdt forefoot: stop from")


def test_tare_service_is_explicit_and_averages(spawn, collector: Collector) -> None:
    drv = spawn(*node_cmd("ft_driver", "/left", "listen_port:=0", "tare_samples:=20"))
    (port,) = listening_ports(drv)
    collector.wait_matched()
    stop = threading.Event()

    def stream() -> None:
        tx, t0, k = Sender(), time.perf_counter_ns(), 0
        while not stop.is_set():
            pace(t0, k, 5_000_000)
            for sid in (shoe.SENSOR_HINDFOOT, shoe.SENSOR_FOREFOOT):
                tx.send(shoe.encode(shoe.ShoeFtPacket(sid, k, k * 5_000_000, _raw(2.0, 15.0 + sid, 0.3))),
                        port)
            k += 1
        tx.close()

    th = threading.Thread(target=stream, daemon=True)
    th.start()
    try:
        w = collector.msgs["/left/ft/forefoot/wrench"]
        collector.wait(lambda: len(w) > 10, what="streaming")
        assert w[-1].wrench.force.z == pytest.approx(16.0)  # no automatic tare
        cli = collector.node.create_client(Trigger, "/left/ft/tare")
        assert cli.wait_for_service(timeout_sec=10.0)
        fut = cli.call_async(Trigger.Request())
        collector.wait(fut.done, timeout_s=10.0, what="tare response")
        res = fut.result()
        assert res.success, res.message
        assert "forefoot bias F=(2.000,0.000,16.000)" in res.message
        # samples published before the bias took effect may still be queued: judge the ones
        # sampled after the response (host-clock stamps), not merely the next ones to arrive
        t_resp = time.time_ns() + 20_000_000
        tot = collector.msgs["/left/ft/total_wrench"]

        def stamp(m) -> int:  # type: ignore[no-untyped-def]
            return m.header.stamp.sec * 10**9 + m.header.stamp.nanosec

        collector.wait(lambda: w and tot and stamp(w[-1]) > t_resp and stamp(tot[-1]) > t_resp,
                       what="samples after tare")
        assert abs(w[-1].wrench.force.z) < 1e-9 and abs(w[-1].wrench.torque.x) < 1e-9
        assert abs(tot[-1].wrench.force.z) < 1e-9
    finally:
        stop.set()
        th.join(2.0)


def test_bad_calibration_exits_with_a_clear_error(spawn) -> None:
    drv = spawn(*node_cmd("ft_driver", "/left", "listen_port:=0", "hindfoot.calibration_matrix:=[1.0, 2.0]"))
    assert drv.wait() == 2
    assert "calibration matrix needs 36 finite values" in drv.output

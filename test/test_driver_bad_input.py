"""Bad input over real sockets into real driver processes: truncated, oversized, wrong header,
wrong version, bad checksum, NaN/Inf, unknown sensor, duplicates, out-of-order, a source outside
the allow-list, all as a flood at 100x the nominal datagram rate. Each is counted (exactly) and
dropped, the node survives, and every valid datagram is published, none lost."""

from __future__ import annotations

import math
import random
import struct
import time
import zlib

import pytest
from ft_helpers import Collector, Sender, listening_ports, node_cmd, pace, prime
from shoe_floor_msgs.msg import FtSample, PsecrReadings

from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.core.psecr import protocol as psecr

N = 40                      # valid triggers (2 datagrams each) at 100 Hz
PERIOD = 10_000_000
FLOOD_PER_TRIGGER = 200     # 200 bad datagrams per 2 valid ones = 100x the nominal rate


def _pkt(sid: int, k: int, ch: tuple[float, ...] = (0.0, 0.0, 100e6, 0.0, 0.0, 0.0)) -> bytes:
    return shoe.encode(shoe.ShoeFtPacket(sid, k, k * PERIOD, ch))


def _with_crc(body: bytes) -> bytes:
    return body + struct.pack("<I", zlib.crc32(body))


def _nan_packet(k: int, value: float) -> bytes:
    body = struct.pack("<2sBBIQ6fI", b"SF", 1, 0, k, k * PERIOD, 0.0, value, 0.0, 0.0, 0.0, 0.0, 0)
    return _with_crc(body)


def _bad_kinds(k: int, rng: random.Random) -> list[tuple[str, bytes]]:
    good = _pkt(0, k)
    return [
        ("size", good[:-1]),
        ("size", bytes(rng.randrange(256) for _ in range(rng.choice([1, 8, 36, 47, 49, 100, 511])))),
        ("header", _with_crc(b"XX" + good[2:44])),
        ("version", _with_crc(good[:2] + b"\x07" + good[3:44])),
        ("checksum", good[:44] + struct.pack("<I", zlib.crc32(good[:44]) ^ 0xDEAD)),
        ("nonfinite", _nan_packet(k, math.nan)),
        ("nonfinite", _nan_packet(k, math.inf)),
        ("unknown_sensor", _pkt(7, k)),
        ("oversized", good + bytes(600)),
        ("foreign", _pkt(0, k + 5000)),  # a valid-looking packet from 127.0.0.2: not allowed
    ]


def test_ft_driver_bad_input_flood(spawn) -> None:
    c = Collector({"/left/ft/hindfoot/sample": FtSample, "/left/ft/forefoot/sample": FtSample})
    try:
        drv = spawn(*node_cmd("ft_driver", "/left", "listen_port:=0", "allowed_sources:=['127.0.0.1']"))
        (port,) = listening_ports(drv)
        c.wait_matched()
        tx, foreign = Sender("127.0.0.1"), Sender("127.0.0.2")
        t0 = time.perf_counter_ns()

        def trigger(k: int) -> None:
            tx.send(_pkt(0, k), port)
            tx.send(_pkt(1, k), port)

        k0 = prime(c, list(c.msgs), trigger, PERIOD, t0)
        rng = random.Random(7)
        sent: dict[str, int] = {}
        held = None
        for i in range(N):
            k = k0 + i
            pace(t0, k, PERIOD)
            tx.send(_pkt(0, k), port)
            if i == 10:
                held = _pkt(1, k)          # forefoot k is held back ...
            else:
                tx.send(_pkt(1, k), port)
                if held is not None:
                    tx.send(held, port)    # ... and arrives after k + 1: out of order
                    held = None
            if i == 5:
                tx.send(_pkt(0, k), port)  # duplicate
            kinds = _bad_kinds(k, rng)
            for j in range(FLOOD_PER_TRIGGER):
                reason, data = kinds[j % len(kinds)]
                (foreign if reason == "foreign" else tx).send(data, port)
                sent[reason] = sent.get(reason, 0) + 1
        trigger(k0 + N)  # one more valid trigger after the flood
        hind, fore = c.msgs["/left/ft/hindfoot/sample"], c.msgs["/left/ft/forefoot/sample"]
        c.wait(lambda: len(hind) >= N + 1 and len(fore) >= N, timeout_s=20.0, what="all valid samples")
        assert [s.sequence for s in hind] == list(range(k0, k0 + N + 1))
        assert [s.sequence for s in fore] == [k for k in range(k0, k0 + N + 1) if k != k0 + 10]
        assert all(s.wrench.force.z == pytest.approx(100.0) for s in hind + fore)

        want = {f"malformed_{r}": str(n) for r, n in sent.items() if r not in ("oversized", "foreign")}
        want["oversized"] = str(sent["oversized"])
        want["rejected_source"] = str(sent["foreign"])

        def counted() -> bool:
            d = c.diag_values("ft transport") or {}
            return all(d.get(key) == v for key, v in want.items())
        c.wait(counted, timeout_s=10.0, what=f"counters {want}")
        h, f = c.diag_values("ft hindfoot"), c.diag_values("ft forefoot")
        assert (h["lost"], h["duplicates"], h["late"]) == ("0", "1", "0")
        assert (f["lost"], f["duplicates"], f["late"]) == ("0", "0", "1")
        assert drv.p.poll() is None, "driver died"
        tx.close()
        foreign.close()
    finally:
        c.close()


def test_psecr_reader_bad_input(spawn) -> None:
    c = Collector({"/left/psecr/readings": PsecrReadings})
    try:
        rd = spawn(*node_cmd("psecr_reader", "/left", "listen_port:=0"))
        (port,) = listening_ports(rd)
        c.wait_matched()
        tx, foreign = Sender("127.0.0.1"), Sender("127.0.0.2")
        raw = tuple([1500] * 32)
        t0 = time.perf_counter_ns()

        def frame(k: int) -> bytes:
            return psecr.encode(psecr.PsecrPacket(k, k * PERIOD, raw))

        k0 = prime(c, list(c.msgs), lambda k: tx.send(frame(k), port), PERIOD, t0)
        n_bad = 0
        for i in range(20):
            k = k0 + i
            pace(t0, k, PERIOD)
            tx.send(frame(k), port)
            good = frame(k)
            for bad in (good[:-3], good[:-4] + b"\0\0\0\0", b"ZZ" + good[2:],
                        psecr.encode(psecr.PsecrPacket(k, 0, raw[:16])), frame(k)):
                tx.send(bad, port)
                n_bad += 1
            foreign.send(frame(k + 100), port)
        msgs = c.msgs["/left/psecr/readings"]
        c.wait(lambda: len(msgs) >= 20, what="valid frames")
        assert [m.sequence for m in msgs] == list(range(k0, k0 + 20))
        assert all(math.isfinite(f) for m in msgs for f in m.force_n)

        def counted() -> bool:
            d = c.diag_values("psecr") or {}
            return (d.get("malformed_size") == "40" and d.get("malformed_checksum") == "20"
                    and d.get("malformed_header") == "20" and d.get("duplicates") == "20"
                    and d.get("rejected_source") == "20" and d.get("lost") == "0")
        c.wait(counted, what="PSECR counters")
        assert n_bad == 100 and rd.p.poll() is None
        tx.close()
        foreign.close()
    finally:
        c.close()

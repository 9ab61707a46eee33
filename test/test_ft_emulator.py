"""The device emulators on their own, over real loopback sockets: the ATI box protocol (waits for
the request, streams ``count`` records to the requester, honours stop and bias), seeded faults,
and streaming a real MCAP bag back as counts that calibrate to the recorded wrenches."""

from __future__ import annotations

import itertools
import socket
import time
from pathlib import Path

import numpy as np
import pytest
from ft_helpers import free_udp_port, listening_ports

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.core.ft import rdt_protocol as rdt
from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.core.ft.calibration import FtCalibration
from shoe_floor_ros.core.psecr import protocol as psecr
from shoe_floor_ros.core.psecr.calibration import PsecrCalibration
from shoe_floor_ros.core.stream.errors import ProtocolError


def _drain(sock: socket.socket, quiet_s: float = 0.2, timeout_s: float = 20.0) -> list[bytes]:
    """Datagrams until none arrive for ``quiet_s`` after the first one."""
    out: list[bytes] = []
    deadline = time.monotonic() + timeout_s
    sock.settimeout(timeout_s)
    while time.monotonic() < deadline:
        try:
            out.append(sock.recv(2048))
        except TimeoutError:
            break
        sock.settimeout(quiet_s)
    return out


def _const_csv(path: Path) -> Path:
    cols = ["t_s"] + [f"{s}_{c}" for s in ("hindfoot", "forefoot")
                      for c in ("fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm")]
    path.write_text(",".join(cols) + "\n0,1,0,300,0,0.5,0,0,0,100,0,0,0\n1,1,0,300,0,0.5,0,0,0,100,0,0,0\n")
    return path


def test_rdt_box_waits_streams_count_stops_and_biases(spawn, shoe_floor, tmp_path: Path) -> None:
    emu = spawn(*shoe_floor, "emulate", "ft", "--protocol", "rdt", "--port-hindfoot", "0",
                "--port-forefoot", "0", "--rate-hz", "500",
                "--source", f"csv:{_const_csv(tmp_path / 'c.csv')}")
    hp, _ = listening_ports(emu, 2, "box listening on")
    host = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    host.bind(("127.0.0.1", 0))
    host.settimeout(0.2)
    with pytest.raises(TimeoutError):
        host.recv(64)  # nothing is streamed before a request
    host.sendto(rdt.encode_request(rdt.CMD_START, 5), ("127.0.0.1", hp))
    recs = [rdt.decode_record(d) for d in _drain(host)]
    assert len(recs) == 5  # exactly the requested count
    assert [r.rdt_sequence for r in recs] == list(range(recs[0].rdt_sequence, recs[0].rdt_sequence + 5))
    assert recs[0].counts == (1_000_000, 0, 300_000_000, 0, 500_000, 0)  # N and N m * 1e6 counts
    host.sendto(rdt.encode_request(rdt.CMD_BIAS), ("127.0.0.1", hp))
    host.sendto(rdt.encode_request(rdt.CMD_START, 0), ("127.0.0.1", hp))
    host.settimeout(10.0)
    first = rdt.decode_record(host.recv(64))
    assert first.rdt_sequence == recs[-1].rdt_sequence + 1  # continues across requests
    assert first.counts == (0, 0, 0, 0, 0, 0)  # biased
    host.sendto(rdt.encode_request(rdt.CMD_STOP), ("127.0.0.1", hp))
    emu.wait_for("rdt hindfoot: stop from")
    _drain(host, quiet_s=0.2, timeout_s=0.2)  # what was in flight
    host.settimeout(0.2)
    with pytest.raises(TimeoutError):
        host.recv(64)  # stopped
    host.close()


def test_shoe_emulator_seeded_faults(spawn, shoe_floor) -> None:
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 22)
    port = rx.getsockname()[1]
    args = ["emulate", "ft", "--dest-port", str(port), "--rate-hz", "1000", "--count", "300",
            "--loss", "0.05", "--duplicate", "0.05", "--reorder", "0.05", "--corrupt", "0.05", "--seed", "3"]
    emu = spawn(*shoe_floor, *args)
    data = _drain(rx)
    assert emu.wait() == 0
    summary = emu.wait_for("done:")[0]
    ok, corrupt = [], set()
    for d in data:
        try:
            ok.append(shoe.decode(d))
        except ProtocolError:
            corrupt.add(d)  # a duplicated corrupt datagram is the same bytes
    seqs = {s: [p.sequence for p in ok if p.sensor_id == s] for s in (0, 1)}
    dup = sum(len(v) - len(set(v)) for v in seqs.values())
    reordered = sum(sum(1 for a, b in itertools.pairwise(v) if b < a) for v in seqs.values())
    missing = sum(300 - len(set(v)) for v in seqs.values())
    assert f"corrupted {len(corrupt)}," in summary
    assert dup > 5 and reordered > 5 and missing > 15 and len(corrupt) > 15
    # same seed, same faults
    emu2 = spawn(*shoe_floor, *args)
    data2 = _drain(rx)
    assert emu2.wait() == 0
    assert sorted(data2) == sorted(data)
    rx.close()


def _wrench_bag(path: Path, n: int = 50) -> np.ndarray:
    ts = typestore()
    T = ts.types
    t0 = 1_700_000_000_000_000_000
    vals = np.zeros((n, 2, 6))
    with BagWriter(path) as w:
        for i in range(n):
            t = t0 + i * 10_000_000
            stamp = T["builtin_interfaces/msg/Time"](sec=t // 10**9, nanosec=t % 10**9)
            for j, s in enumerate(("hindfoot", "forefoot")):
                v = np.array([i, -i, 10 * i + j, 0.01 * i, 0.02, -0.03 * j])
                vals[i, j] = v
                msg = T["geometry_msgs/msg/WrenchStamped"](
                    header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=f"left_{s}_ft"),
                    wrench=T["geometry_msgs/msg/Wrench"](
                        force=T["geometry_msgs/msg/Vector3"](x=v[0], y=v[1], z=v[2]),
                        torque=T["geometry_msgs/msg/Vector3"](x=v[3], y=v[4], z=v[5])))
                w.write(f"/left/ft/{s}/wrench", "geometry_msgs/msg/WrenchStamped", t, msg)
            raw = np.full(32, 100.0 + 30 * i)
            pm = T["shoe_floor_msgs/msg/PsecrReadings"](
                header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="shoe_left"), receive_stamp=stamp,
                sequence=i, force_n=np.zeros(32), raw=raw, status=np.zeros(32, np.uint8),
                unit_x_m=np.zeros(32), unit_y_m=np.zeros(32), section_index=np.zeros(32, np.uint16))
            w.write("/left/psecr/readings", "shoe_floor_msgs/msg/PsecrReadings", t, pm)
    return vals


def test_emulators_stream_a_bag(spawn, shoe_floor, tmp_path: Path) -> None:
    bag = tmp_path / "bag"
    vals = _wrench_bag(bag)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    port = rx.getsockname()[1]
    emu = spawn(*shoe_floor, "emulate", "ft", "--source", f"bag:{bag}", "--dest-port", str(port),
                "--rate-hz", "100", "--no-loop")
    pkts = [shoe.decode(d) for d in _drain(rx)]
    assert emu.wait() == 0
    cal = FtCalibration()
    got = {(p.sensor_id, p.sequence): cal.apply(p.channels) for p in pkts}
    assert len(got) == 2 * len(vals)
    for i in range(len(vals)):
        assert np.allclose(got[(0, i)], vals[i, 0], atol=1e-4)  # float32 on the wire
        assert np.allclose(got[(1, i)], vals[i, 1], atol=1e-4)

    pport = free_udp_port()
    rx2 = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx2.bind(("127.0.0.1", pport))
    emu2 = spawn(*shoe_floor, "emulate", "psecr", "--source", f"bag:{bag}", "--dest-port", str(pport),
                 "--no-loop")
    frames = [psecr.decode(d) for d in _drain(rx2)]
    assert emu2.wait() == 0
    assert [f.raw[0] for f in frames] == [100 + 30 * i for i in range(len(vals))]  # raw as recorded
    assert PsecrCalibration().apply(np.array(frames[-1].raw, float))[0][0] > 0
    rx.close()
    rx2.close()

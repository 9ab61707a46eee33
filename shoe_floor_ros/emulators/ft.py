"""``shoe-floor emulate ft``: F/T devices streaming UDP on loopback.

``--protocol shoe``: the shoe's wireless module; every trigger sends one datagram per sensor
(docs/protocols.md) to ``--dest-port`` with the shared trigger sequence and a device clock that
starts at 0 (optionally drifting, ``--clock-drift-ppm``).
``--protocol rdt``: one ATI Net F/T box per sensor, each on its own UDP port (``--port-hindfoot``,
``--port-forefoot``, 0 = ephemeral, printed). A box waits for the 8-byte RDT request, streams 36-byte
records to the requester (``count`` samples, 0 = forever), stops on command 0x0000, biases on
0x0042. rdt_sequence counts records sent (it continues across start requests); ft_sequence counts
internal samples.
The wrench series (sensor frame) is turned into raw channels with the inverse of the driver's
calibration (``--params-file``). Faults (seeded): loss, duplicates, reorder, corruption (shoe: a
flipped bit, caught by the CRC; RDT has no checksum: a truncated record), silence.
"""

from __future__ import annotations

import argparse
import functools
import selectors
import socket
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from shoe_floor_ros.core.ft import rdt_protocol, shoe_protocol
from shoe_floor_ros.core.ft.calibration import FtCalibration
from shoe_floor_ros.core.ft.driver import SENSORS, FtDriverConfig
from shoe_floor_ros.emulators import _series, _stream


def _send_to(sock: socket.socket, dest: tuple[str, int], data: bytes) -> int:
    return sock.sendto(data, dest)


def _load_series(args: argparse.Namespace, cfg: FtDriverConfig) -> _series.Series:
    src = args.source
    if src == "synthetic":
        return _series.synthetic_gait(foot=args.foot, cfg=cfg)[0]
    kind, _, path = src.partition(":")
    if kind == "csv":
        return _series.load_csv(path, "ft")
    if kind == "bag":
        return _series.load_bag(path, "ft", args.foot)
    raise SystemExit(f"error: --source {src!r}: use synthetic, csv:PATH or bag:PATH")


def _calibrations(cfg: FtDriverConfig) -> dict[str, FtCalibration]:
    return {s: FtCalibration(tuple(cfg.sensor(s).calibration_matrix), cfg.sensor(s).counts_per_force,
                             cfg.sensor(s).counts_per_torque) for s in SENSORS}


@dataclass
class _Box:
    """One emulated ATI Net F/T."""

    name: str
    sock: socket.socket
    dest: tuple[str, int] | None = None
    remaining: int = 0  # records left; -1 = forever
    rdt_sequence: int = 0
    ft_sequence: int = 0
    bias: np.ndarray = field(default_factory=lambda: np.zeros(6))
    last_counts: np.ndarray = field(default_factory=lambda: np.zeros(6))
    requests: int = 0
    bad_requests: int = 0

    def handle(self) -> None:
        while True:
            try:
                data, addr = self.sock.recvfrom(64)
            except (BlockingIOError, InterruptedError):
                return
            except OSError:
                continue
            try:
                cmd, count = rdt_protocol.decode_request(data)
            except ValueError:
                self.bad_requests += 1
                continue
            self.requests += 1
            if cmd == rdt_protocol.CMD_START:
                if self.dest is None or self.remaining == 0:
                    print(f"[emulate ft] rdt {self.name}: start from {addr[0]}:{addr[1]}", flush=True)
                self.dest, self.remaining = addr, (count if count > 0 else -1)
            elif cmd == rdt_protocol.CMD_STOP:
                print(f"[emulate ft] rdt {self.name}: stop from {addr[0]}:{addr[1]}", flush=True)
                self.remaining = 0
            elif cmd == rdt_protocol.CMD_BIAS:
                self.bias = self.last_counts.copy()


def main(argv: list[str] | None = None, prog: str = "shoe-floor emulate ft") -> int:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    p.add_argument("--protocol", choices=["shoe", "rdt"], default="shoe")
    p.add_argument("--host", default="127.0.0.1", help="loopback address to use")
    p.add_argument("--dest-port", type=int, default=None,
                   help="shoe: the driver's listen_port (default: from --params-file, else 50100)")
    p.add_argument("--port-hindfoot", type=int, default=None,
                   help="rdt: box port (default: hindfoot.device_port of the driver config, 0 = ephemeral)")
    p.add_argument("--port-forefoot", type=int, default=None,
                   help="rdt: box port (default: forefoot.device_port of the driver config)")
    p.add_argument("--clock-drift-ppm", type=float, default=0.0, help="shoe: device clock error")
    p.add_argument("--status", type=lambda s: int(s, 0), default=0, help="status word to send")
    _stream.add_common(p)
    args = p.parse_args(argv)
    _stream.check_args(args)
    cfg = _stream.driver_config(args, FtDriverConfig, "ft_driver")
    if args.dest_port is None:
        args.dest_port = cfg.listen_port
    if args.port_hindfoot is None:
        args.port_hindfoot = cfg.hindfoot.device_port
    if args.port_forefoot is None:
        args.port_forefoot = cfg.forefoot.device_port
    series = _load_series(args, cfg)
    cals = _calibrations(cfg)
    sensors = [s for s in SENSORS if s in series.values]
    loop = not args.no_loop
    faults = _stream.Faults(args, _stream.flip_byte if args.protocol == "shoe" else _stream.truncate)
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    boxes: dict[str, _Box] = {}
    sel = selectors.DefaultSelector()
    if args.protocol == "rdt":
        for s in sensors:
            sk = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
            sk.bind((args.host, args.port_hindfoot if s == "hindfoot" else args.port_forefoot))
            sk.setblocking(False)
            boxes[s] = _Box(s, sk)
            sel.register(sk, selectors.EVENT_READ, boxes[s])
            print(f"[emulate ft] rdt {s} box listening on {args.host}:{sk.getsockname()[1]}", flush=True)
    else:
        print(f"[emulate ft] shoe protocol -> {args.host}:{args.dest_port} at {args.rate_hz:g} Hz "
              f"({', '.join(sensors)})", flush=True)

    def poll(timeout_s: float) -> None:
        if not boxes:
            time.sleep(timeout_s)
            return
        for key, _ in sel.select(timeout_s):
            key.data.handle()

    pacer = _stream.Pacer(args.rate_hz)
    triggers = 0
    drift = 1.0 + args.clock_drift_ppm * 1e-6
    try:
        while True:
            k = pacer.wait_next(poll)
            if args.count is not None and k >= args.count:
                break
            t_wall = k / args.rate_hz
            if args.duration_s is not None and t_wall >= args.duration_s:
                break
            t = _stream.series_time(k, args.rate_hz, series.duration_s, loop)
            if t is None:
                break
            triggers += 1
            for s in sensors:
                raw = cals[s].invert(series.at(t, s))
                if args.protocol == "shoe":
                    dev_ns = round(k * pacer.period_ns * drift)
                    pkt = shoe_protocol.ShoeFtPacket(cfg.sensor(s).sensor_id, k, dev_ns,
                                                     tuple(float(v) for v in raw), args.status)  # type: ignore[arg-type]
                    faults.send(s, shoe_protocol.encode(pkt), pacer.elapsed_s(),
                                lambda d: out.sendto(d, (args.host, args.dest_port)))
                else:
                    box = boxes[s]
                    counts = np.round(raw)
                    box.last_counts = counts
                    box.ft_sequence += 1
                    if box.remaining == 0 or box.dest is None:
                        continue
                    box.rdt_sequence += 1
                    if box.remaining > 0:
                        box.remaining -= 1
                    rec = rdt_protocol.RdtRecord(box.rdt_sequence, box.ft_sequence, args.status,
                                                 tuple(int(c) for c in counts - box.bias))  # type: ignore[arg-type]
                    dest = box.dest
                    faults.send(s, rdt_protocol.encode_record(rec), pacer.elapsed_s(),
                                functools.partial(_send_to, out, dest))
    except KeyboardInterrupt:
        pass
    c = faults.counts
    print(f"[emulate ft] done: {triggers} triggers, sent {c.sent} datagrams (dropped {c.dropped}, "
          f"duplicated {c.duplicated}, reordered {c.reordered}, corrupted {c.corrupted}, "
          f"silenced {c.silenced})", flush=True)
    sys.stdout.flush()
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

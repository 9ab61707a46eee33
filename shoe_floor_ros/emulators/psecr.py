"""``shoe-floor emulate psecr``: the 32-unit PSECR sole array streaming frames (docs/protocols.md)
over UDP on loopback to ``--dest-port`` (the psecr_reader's listen_port).

Unit forces from the series (synthetic gait, CSV or bag) become raw ADC values through the inverse
of the reader's calibration (``--params-file``); a bag's raw values are streamed as recorded.
``--dead-units`` and ``--saturate-units`` force units to an open circuit (raw 0) or the ADC rail
(4095). Faults (seeded): loss, duplicates, reorder, corruption (a flipped bit: the CRC catches it),
silence.
"""

from __future__ import annotations

import argparse
import socket
import sys

import numpy as np

from shoe_floor_ros.core.psecr import protocol
from shoe_floor_ros.core.psecr.reader import PsecrReaderConfig
from shoe_floor_ros.emulators import _series, _stream


def main(argv: list[str] | None = None, prog: str = "shoe-floor emulate psecr") -> int:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    p.add_argument("--host", default="127.0.0.1", help="loopback address to use")
    p.add_argument("--dest-port", type=int, default=None,
                   help="the reader's listen_port (default: from --params-file, else 50200)")
    p.add_argument("--dead-units", type=int, nargs="*", default=[], help="units reading 0 (open)")
    p.add_argument("--saturate-units", type=int, nargs="*", default=[], help="units at the ADC rail")
    _stream.add_common(p)
    args = p.parse_args(argv)
    _stream.check_args(args)
    cfg = _stream.driver_config(args, PsecrReaderConfig, "psecr_reader")
    if args.dest_port is None:
        args.dest_port = cfg.listen_port
    cal = cfg.calibration()
    src = args.source
    if src == "synthetic":
        series = _series.synthetic_gait(foot=args.foot)[1]
    elif src.startswith("csv:"):
        series = _series.load_csv(src[4:], "psecr", cfg.n_units)
    elif src.startswith("bag:"):
        series = _series.load_bag(src[4:], "psecr", args.foot)
    else:
        raise SystemExit(f"error: --source {src!r}: use synthetic, csv:PATH or bag:PATH")
    key = "raw" if series.is_raw else "force_n"
    faults = _stream.Faults(args, _stream.flip_byte)
    out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    dest = (args.host, args.dest_port)
    print(f"[emulate psecr] {cfg.n_units} units -> {dest[0]}:{dest[1]} at {args.rate_hz:g} Hz", flush=True)
    pacer = _stream.Pacer(args.rate_hz)
    triggers = 0
    try:
        while True:
            k = pacer.wait_next()
            if args.count is not None and k >= args.count:
                break
            t_wall = k / args.rate_hz
            if args.duration_s is not None and t_wall >= args.duration_s:
                break
            t = _stream.series_time(k, args.rate_hz, series.duration_s, not args.no_loop)
            if t is None:
                break
            triggers += 1
            v = series.at(t, key)
            raw = np.asarray(v, float) if series.is_raw else cal.invert(v)
            raw = np.clip(np.round(raw), 0, 4095)
            raw[[u for u in args.dead_units if 0 <= u < raw.size]] = 0
            raw[[u for u in args.saturate_units if 0 <= u < raw.size]] = 4095
            frame = protocol.PsecrPacket(k, k * pacer.period_ns, tuple(int(r) for r in raw))
            faults.send(0, protocol.encode(frame), pacer.elapsed_s(), lambda d: out.sendto(d, dest))
    except KeyboardInterrupt:
        pass
    c = faults.counts
    print(f"[emulate psecr] done: {triggers} triggers, sent {c.sent} frames (dropped {c.dropped}, "
          f"duplicated {c.duplicated}, reordered {c.reordered}, corrupted {c.corrupted}, "
          f"silenced {c.silenced})", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

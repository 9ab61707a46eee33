"""Shared parts of the device emulators: arguments, a paced trigger clock, seeded faults."""

from __future__ import annotations

import argparse
import random
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from shoe_floor_ros.config import config_from_dict, load_params_file, node_params

C = TypeVar("C")


def add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--foot", default="left", choices=["left", "right"])
    p.add_argument("--source", default="synthetic",
                   help="'synthetic' (built-in gait), 'csv:PATH' or 'bag:PATH' (default synthetic)")
    p.add_argument("--rate-hz", type=float, default=100.0, help="trigger rate, 100..1000 Hz")
    p.add_argument("--duration-s", type=float, default=None, help="stop after this long")
    p.add_argument("--count", type=int, default=None, help="stop after this many triggers")
    p.add_argument("--no-loop", action="store_true", help="stop at the end of the series")
    p.add_argument("--params-file", default=None,
                   help="ROS 2 params file with the driver's calibration (e.g. config/graph.yaml)")
    p.add_argument("--node", default=None, help="driver node in the params file (default /<foot>/<driver>)")
    p.add_argument("--seed", type=int, default=0, help="seed of every fault")
    p.add_argument("--loss", type=float, default=0.0, help="probability a datagram is dropped")
    p.add_argument("--duplicate", type=float, default=0.0, help="probability a datagram is sent twice")
    p.add_argument("--reorder", type=float, default=0.0,
                   help="probability a datagram is held back and sent after the next one")
    p.add_argument("--corrupt", type=float, default=0.0, help="probability a datagram is corrupted")
    p.add_argument("--silence", action="append", default=[], metavar="START_S:LENGTH_S",
                   help="send nothing from START_S for LENGTH_S (repeatable)")


def driver_config(args: argparse.Namespace, cls: type[C], node_type: str) -> C:
    if not args.params_file:
        return cls(foot=args.foot)  # type: ignore[call-arg]
    fqn = args.node or f"/{args.foot}/{node_type}"
    flat = node_params(load_params_file(args.params_file), fqn)
    flat.setdefault("foot", args.foot)
    return config_from_dict(cls, flat)


def check_args(args: Any) -> None:
    """Arguments every emulator shares: a sane rate, and loopback only (never another address)."""
    if not 1.0 <= args.rate_hz <= 5000.0:
        raise SystemExit(f"error: --rate-hz {args.rate_hz} outside 1..5000 Hz")
    if not args.host.startswith("127."):
        raise SystemExit("error: the emulators stream on loopback (127.0.0.0/8) only")


def parse_silences(items: list[str]) -> list[tuple[float, float]]:
    out = []
    for it in items:
        try:
            a, b = it.split(":")
            out.append((float(a), float(b)))
        except ValueError:
            raise SystemExit(f"error: --silence {it!r} is not START_S:LENGTH_S") from None
    return out


@dataclass
class FaultCounts:
    sent: int = 0
    dropped: int = 0
    duplicated: int = 0
    reordered: int = 0
    corrupted: int = 0
    silenced: int = 0


class Faults:
    """Seeded fault injection in front of a ``send(bytes)`` callable (one per destination)."""

    def __init__(self, args: argparse.Namespace, corrupt_fn: Callable[[bytes, random.Random], bytes]) -> None:
        self.rng = random.Random(args.seed)
        self.p_loss, self.p_dup = args.loss, args.duplicate
        self.p_reorder, self.p_corrupt = args.reorder, args.corrupt
        self.silences = parse_silences(args.silence)
        self.corrupt_fn = corrupt_fn
        self.counts = FaultCounts()
        self._held: dict[Any, bytes] = {}

    def silent(self, t_s: float) -> bool:
        return any(a <= t_s < a + b for a, b in self.silences)

    def send(self, key: Any, data: bytes, t_s: float, send: Callable[[bytes], object]) -> None:
        c = self.counts
        if self.silent(t_s):
            c.silenced += 1
            return
        r = self.rng.random
        if r() < self.p_loss:
            c.dropped += 1
            return
        if r() < self.p_corrupt:
            data = self.corrupt_fn(data, self.rng)
            c.corrupted += 1
        held = self._held.pop(key, None)
        if held is None and r() < self.p_reorder:
            self._held[key] = data
            c.reordered += 1
            return
        send(data)
        c.sent += 1
        if held is not None:
            send(held)
            c.sent += 1
        if r() < self.p_dup:
            send(data)
            c.duplicated += 1


def flip_byte(data: bytes, rng: random.Random) -> bytes:
    b = bytearray(data)
    i = rng.randrange(len(b))
    b[i] ^= 1 << rng.randrange(8)
    return bytes(b)


def truncate(data: bytes, rng: random.Random) -> bytes:
    return data[: rng.randrange(len(data))]


class Pacer:
    """Trigger k is due at start + k / rate; ``wait`` sleeps until then (never drifts).

    The shoe triggers all its sensors together (SFI Sec. 2). Emulators in separate processes
    share that trigger by starting on the same host-clock grid: the start is the next multiple of
    100 ms (``CLOCK_REALTIME``) at least ``lead_s`` ahead, so for every rate whose period divides
    100 ms (100 Hz, 200 Hz, 500 Hz, 1 kHz, ...) an F/T and a PSECR emulator send their triggers at
    the same instants however far apart they were started.
    """

    def __init__(self, rate_hz: float, lead_s: float = 0.2) -> None:
        self.period_ns = round(1e9 / rate_hz)
        now_wall, now_perf = time.time_ns(), time.perf_counter_ns()
        grid = 100_000_000  # 10 Hz grid: a multiple of every integer rate's period down to 10 Hz
        start_wall = -(-(now_wall + round(lead_s * 1e9)) // grid) * grid
        self.start_ns = now_perf + (start_wall - now_wall)
        self.k = 0

    def elapsed_s(self) -> float:
        """Wall time since the start (silences are in wall time, so a stalled process cannot
        shorten them by catching up)."""
        return (time.perf_counter_ns() - self.start_ns) * 1e-9

    def wait_next(self, timeout_hook: Callable[[float], None] | None = None) -> int:
        due = self.start_ns + self.k * self.period_ns
        while True:
            left = (due - time.perf_counter_ns()) * 1e-9
            if left <= 0:
                break
            if timeout_hook is not None:
                timeout_hook(left)
            else:
                time.sleep(left)
        k = self.k
        self.k += 1
        return k


def series_time(k: int, rate_hz: float, duration_s: float, loop: bool) -> float | None:
    t = k / rate_hz
    if duration_s <= 0:
        return 0.0
    if t > duration_s:
        if not loop:
            return None
        t = t % duration_s
    return t

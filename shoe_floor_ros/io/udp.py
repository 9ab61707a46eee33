"""Non-blocking UDP endpoint behind a transport interface a serial reader could implement.

:class:`DatagramSource` is what the drivers need: a file descriptor to wait on (``select``/
``poll``) and ``read_all()`` that drains every datagram queued *now* without blocking, each with its
host arrival time. A serial reader would implement it over a tty fd, cutting frames out of the
byte stream by the protocol's magic and length. :class:`UdpEndpoint` implements it for UDP:
sources outside the allow-list and datagrams larger than ``max_datagram_bytes`` are counted and
dropped here; decoding is the protocol's job. Arrival time is the kernel's receive timestamp
(``SO_TIMESTAMPNS``, host ``CLOCK_REALTIME``) when available, else the time of the read.
"""

from __future__ import annotations

import socket
import struct
import sys
import time
from collections import Counter
from dataclasses import dataclass
from typing import Protocol

SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35 if sys.platform.startswith("linux") else None)
_TS = struct.Struct("@qq")


@dataclass(frozen=True)
class Datagram:
    data: bytes
    source: tuple[str, int]
    receive_ns: int  # host clock (CLOCK_REALTIME, ns since the epoch) at arrival


class DatagramSource(Protocol):
    counters: Counter[str]

    def fileno(self) -> int: ...

    def read_all(self) -> list[Datagram]: ...

    def send(self, data: bytes, address: tuple[str, int]) -> None: ...

    def close(self) -> None: ...


def parse_allow_list(entries: tuple[str, ...] | list[str]) -> tuple[set[str], set[tuple[str, int]], bool]:
    """``"127.0.0.1"`` allows a host, ``"127.0.0.1:50000"`` one host:port, ``"*"`` anything."""
    hosts: set[str] = set()
    pairs: set[tuple[str, int]] = set()
    allow_all = False
    for e in entries:
        e = str(e).strip()
        if not e:
            continue
        if e == "*":
            allow_all = True
        elif ":" in e:
            h, p = e.rsplit(":", 1)
            pairs.add((h, int(p)))
        else:
            hosts.add(e)
    return hosts, pairs, allow_all


class UdpEndpoint:
    """A bound, non-blocking UDP socket. ``port=0`` binds an ephemeral port (see :attr:`port`)."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0,
                 allowed_sources: tuple[str, ...] | list[str] = ("127.0.0.1",),
                 max_datagram_bytes: int = 1024, rcvbuf_bytes: int = 4 << 20) -> None:
        self.max_datagram_bytes = max_datagram_bytes
        self._hosts, self._pairs, self._allow_all = parse_allow_list(allowed_sources)
        self.counters: Counter[str] = Counter()
        self.last_error = ""
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        # a deep receive queue absorbs floods and scheduling stalls; SO_RCVBUFFORCE passes
        # net.core.rmem_max when privileged, SO_RCVBUF is capped by it otherwise
        for opt in (getattr(socket, "SO_RCVBUFFORCE", None), socket.SO_RCVBUF):
            if opt is None:
                continue
            try:
                self.sock.setsockopt(socket.SOL_SOCKET, opt, rcvbuf_bytes)
                break
            except OSError:
                continue
        self.rcvbuf_bytes = self.sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
        self._kernel_ts = False
        if SO_TIMESTAMPNS is not None:
            try:
                self.sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
                self._kernel_ts = True
            except OSError:
                pass
        self.sock.bind((host, port))
        self.sock.setblocking(False)
        self._anc = socket.CMSG_SPACE(_TS.size)

    @property
    def port(self) -> int:
        return int(self.sock.getsockname()[1])

    @property
    def address(self) -> tuple[str, int]:
        h, p = self.sock.getsockname()[:2]
        return str(h), int(p)

    def fileno(self) -> int:
        return self.sock.fileno()

    def allowed(self, source: tuple[str, int]) -> bool:
        return self._allow_all or source[0] in self._hosts or (source[0], source[1]) in self._pairs

    def read_all(self, limit: int = 100_000) -> list[Datagram]:
        """Every datagram queued now (up to ``limit``), oldest first; never blocks."""
        out: list[Datagram] = []
        bufsize = self.max_datagram_bytes + 1
        while len(out) < limit:
            try:
                data, anc, flags, src = self.sock.recvmsg(bufsize, self._anc)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as exc:  # e.g. ICMP port unreachable surfaced as ECONNREFUSED
                self.counters["socket_error"] += 1
                self.last_error = repr(exc)
                break  # never spin on a persistent error: the next wake-up tries again
            t_ns = time.time_ns()
            for level, kind, payload in anc:
                if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS and len(payload) >= _TS.size:
                    sec, nsec = _TS.unpack_from(payload)
                    t_ns = sec * 1_000_000_000 + nsec
            src = (str(src[0]), int(src[1]))
            if not self.allowed(src):
                self.counters["rejected_source"] += 1
                continue
            if len(data) > self.max_datagram_bytes or flags & socket.MSG_TRUNC:
                self.counters["oversized"] += 1
                continue
            out.append(Datagram(data, src, t_ns))
        self.counters["datagrams"] += len(out)
        return out

    def send(self, data: bytes, address: tuple[str, int]) -> None:
        try:
            self.sock.sendto(data, address)
        except OSError:
            self.counters["send_error"] += 1

    def close(self) -> None:
        self.sock.close()

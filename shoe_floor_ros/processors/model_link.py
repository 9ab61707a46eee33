"""The hand-over between the alert chain's reader and its model process (docs/latency.md).

With ``model_process`` the fused alert chain splits per foot in two processes: the reader keeps
what a total wrench decides alone (RCOF, the fused slip detector) and hands every model input
(sensor and total wrenches, the PSECR frames its decimation keeps, contours, dot fields, live
slip parameters) in arrival order to the model process, which runs the same
:class:`~shoe_floor_ros.processors.alert_chain.AlertChainCore` calls (:func:`apply`) and publishes
the pressure and friction fields and the model's slip alerts. So a friction solve of a slipping
patch (milliseconds) never holds up a datagram, and the models have a core and an interpreter lock
of their own.

The reader never waits on the model process: :class:`ModelFeed` frames each input (length prefix
+ pickle) into a byte buffer and writes what the non-blocking stream socket takes. While the
oldest input not yet taken is older than :data:`MAX_BACKLOG_S` or the buffer holds more than
:data:`MAX_PENDING_BYTES` (a stalled or dead model process), new inputs are dropped whole and
counted (never part of one); a live parameter change is never dropped. A PSECR frame goes as its
forces and status, the array's layout once at start-up (:class:`ModelsInit`).
:class:`ModelInbox` reads the frames on the other end.
"""

from __future__ import annotations

import pickle
import socket
import struct
import time
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.config import set_field
from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, Stamped
from shoe_floor_ros.processors.alert_chain import AlertChainCore, ChainConfig, ChainOutput

HEADER = struct.Struct("!I")
#: bytes the reader buffers for a model process that does not keep up; beyond, inputs are dropped
MAX_PENDING_BYTES = 4 << 20
#: age of the oldest input not yet taken beyond which inputs are dropped [s]: a model alert that
#: late is of no use to a wearer, and a stalled model process must not grow a backlog of seconds
MAX_BACKLOG_S = 0.5
#: the socket buffers asked for (small, Linux doubles it: a backlog waits in :class:`ModelFeed`,
#: where its age is known and bounded, not in the kernel, which then holds ~30 ms of 1 kHz inputs)
SOCKET_BUFFER_BYTES = 8 << 10
#: a model process whose oldest input waits longer than this has stopped reading (hung): the
#: reader gives up on it [s]
STALLED_S = 2 * MAX_BACKLOG_S

#: an input: (kind, *arguments); kinds: "sensor" (stream, wrench), "total" (wrench), "psecr"
#: (stamp [ns], force [N], status), "contour" (polygon), "dots" (slip fraction), "reconfigure"
#: (changed slip parameters: {name: (old, new)})
Item = tuple[Any, ...]
#: the kinds a datagram brings (their ``rx_ns`` is its kernel arrival)
DATAGRAM_KINDS = frozenset({"sensor", "total", "psecr"})
#: the model process's answer once its node is up
READY = b"R"


@dataclass
class ModelsInit:
    """The reader's first message: the chain's configuration and the model side's scheduling."""

    chain: ChainConfig
    foot: str
    #: the PSECR array's unit positions [m] and sections (CalibratedPsecrFrame's layout fields)
    layout: tuple[np.ndarray, np.ndarray, np.ndarray]
    rt_priority: int = 10
    rt_cpus: tuple[int, ...] = (-1,)
    diagnostics_period_s: float = 1.0
    #: the model process's executor thread (its /diagnostics; it shares the GIL with the model
    #: thread) under SCHED_FIFO this, below ``rt_priority``, on ``rt_cpus`` (0 = normal)
    executor_rt_priority: int = 0


def socket_pair() -> tuple[socket.socket, socket.socket]:
    """(reader end, model-process end): a Unix stream pair with large buffers."""
    a, b = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    for s in (a, b):
        for opt in (socket.SO_SNDBUF, socket.SO_RCVBUF):
            try:
                s.setsockopt(socket.SOL_SOCKET, opt, SOCKET_BUFFER_BYTES)
            except OSError:     # pragma: no cover - a kernel that refuses: its default stands
                pass
    return a, b


class ModelFeed:
    """Reader side: frames inputs onto the socket without ever blocking."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.sock.setblocking(False)
        self._pending = bytearray()
        #: (monotonic time it was framed [s], end offset in the buffer) of each buffered frame
        self._frames: deque[tuple[float, int]] = deque()
        self._written = 0      # bytes written since the start (offsets are counted on it)
        self.sent = 0          # inputs framed onto the socket (written or buffered)
        self.dropped = 0       # inputs dropped: the model process did not keep up
        self.closed = False    # the model process's end is gone

    def send(self, rx_ns: int, items: list[Item]) -> None:
        """Hand over ``items`` (one datagram's model inputs; ``rx_ns`` its arrival [ns, host
        clock])."""
        self.flush()
        if self.closed or self.backlogged():
            self.dropped += len(items)
            return
        self._frame((rx_ns, items))
        self.sent += len(items)
        self.flush()

    def send_control(self, msg: Any) -> None:
        """A message that is never dropped (start-up configuration, a live parameter change):
        buffered past the bounds (it is small and rare)."""
        if not self.closed:
            self._frame(msg)
            self.flush()

    def backlogged(self) -> bool:
        """The model process is behind: too many bytes, or its oldest input too old."""
        return len(self._pending) > MAX_PENDING_BYTES or self.oldest_age_s() > MAX_BACKLOG_S

    def oldest_age_s(self) -> float:
        """How long the oldest input not yet taken by the socket has waited [s] (0: none)."""
        return time.monotonic() - self._frames[0][0] if self._frames else 0.0

    def _frame(self, msg: Any) -> None:
        body = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
        self._pending += HEADER.pack(len(body))
        self._pending += body
        self._frames.append((time.monotonic(), self._written + len(self._pending)))

    def flush(self) -> None:
        """Write what the socket takes now (also from the reader's idle loop)."""
        if not self._pending or self.closed:
            return
        try:
            n = self.sock.send(self._pending)
        except (BlockingIOError, InterruptedError):
            return
        except OSError:               # EPIPE / ECONNRESET: the model process is gone
            self.closed = True
            return
        del self._pending[:n]
        self._written += n
        while self._frames and self._frames[0][1] <= self._written:
            self._frames.popleft()

    @property
    def pending_bytes(self) -> int:
        """Bytes framed but not yet taken by the socket."""
        return len(self._pending)

    def close(self) -> None:
        """Close the reader's end: the model process reads the end of its input and exits."""
        self.closed = True
        self.sock.close()


class ModelInbox:
    """Model-process side: the frames :class:`ModelFeed` wrote, one at a time (blocking)."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.sock.setblocking(True)
        self._file = sock.makefile("rb", buffering=1 << 16)
        self._closed = False
        self.closing = False      # :meth:`shutdown` was called (a read error is then expected)

    def recv(self) -> Any:
        """The next message; EOFError once the reader's end is closed."""
        head = self._file.read(HEADER.size)
        if len(head) < HEADER.size:
            raise EOFError("the alert chain reader closed the model link")
        (n,) = HEADER.unpack(head)
        body = self._file.read(n)
        if len(body) < n:
            raise EOFError("the model link ended inside a message")
        return pickle.loads(body)

    def shutdown(self) -> None:
        """Wake a :meth:`recv` blocked in another thread (it raises EOFError)."""
        self.closing = True
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass

    def close(self) -> None:
        """Close (after :meth:`shutdown` and the reading thread's end)."""
        if not self._closed:
            self._closed = True
            self._file.close()
            self.sock.close()


class ModelSide:
    """The model process's half of the chain: handed-over inputs into its own core, as the
    inline chain calls it (its ``model_rate_hz`` is 0: the reader decimated; its fused detector
    is off: the reader runs it)."""

    def __init__(self, init: ModelsInit, live: bool = True) -> None:
        from dataclasses import replace

        chain = replace(init.chain, model_rate_hz=0.0, slip=replace(init.chain.slip, fused=False))
        self.core = AlertChainCore(chain, init.foot, live)
        self.layout = init.layout

    def apply(self, item: Item, now_ns: int | None) -> ChainOutput | None:
        """One input; what it produced (None for a parameter change)."""
        core, kind = self.core, item[0]
        if kind == "sensor":
            return core.add_sensor(item[1], item[2], now_ns)
        if kind == "total":
            return core.add_total_models(item[1], now_ns)
        if kind == "psecr":
            frame = CalibratedPsecrFrame(item[2], item[3], *self.layout)
            return core.add_psecr(Stamped(item[1], frame), now_ns)
        if kind == "contour":
            return core.add_contour(item[1], now_ns)
        if kind == "dots":
            return core.add_dots(item[1], now_ns)
        if kind == "reconfigure":        # the new values onto this copy of the config, then as
            for name, (_old, new) in item[1].items():      # the parameter service's hook does
                set_field(core.slip.cfg, name, new)
            core.slip.reconfigure(item[1])
            return None
        raise ValueError(f"model link: unknown input kind {kind!r}")

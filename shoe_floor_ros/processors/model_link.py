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
+ pickle) into a byte buffer and writes what the non-blocking stream socket takes; while the
buffer is over :data:`MAX_PENDING_BYTES` (a stalled or dead model process) whole inputs are
dropped and counted, never part of one. :class:`ModelInbox` reads the frames on the other end.
"""

from __future__ import annotations

import pickle
import socket
import struct
from dataclasses import dataclass
from typing import Any

from shoe_floor_ros.processors.alert_chain import AlertChainCore, ChainConfig, ChainOutput

HEADER = struct.Struct("!I")
#: bytes the reader buffers for a model process that does not keep up; beyond, inputs are dropped
MAX_PENDING_BYTES = 4 << 20
#: the socket buffers asked for (the kernel may cap them)
SOCKET_BUFFER_BYTES = 4 << 20

#: an input: (kind, *arguments); kinds: "sensor" (stream, wrench), "total" (wrench), "psecr"
#: (frame), "contour" (polygon), "dots" (slip fraction), "reconfigure" (changed slip parameters)
Item = tuple[Any, ...]
#: the model process's answer once its node is up
READY = b"R"


@dataclass
class ModelsInit:
    """The reader's first message: the chain's configuration and the model side's scheduling."""

    chain: ChainConfig
    foot: str
    rt_priority: int = 10
    rt_cpus: tuple[int, ...] = (-1,)
    diagnostics_period_s: float = 1.0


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
        self.sent = 0          # inputs framed onto the socket (written or buffered)
        self.dropped = 0       # inputs dropped: the model process did not keep up
        self.closed = False    # the model process's end is gone

    def send(self, rx_ns: int, items: list[Item]) -> None:
        """Hand over ``items`` (one datagram's model inputs; ``rx_ns`` its arrival)."""
        if self.closed or len(self._pending) > MAX_PENDING_BYTES:
            self.dropped += len(items)
            self.flush()
            return
        body = pickle.dumps((rx_ns, items), protocol=pickle.HIGHEST_PROTOCOL)
        self._pending += HEADER.pack(len(body))
        self._pending += body
        self.sent += len(items)
        self.flush()

    def send_control(self, msg: Any) -> None:
        """A control message (start-up configuration), framed like the inputs."""
        body = pickle.dumps(msg, protocol=pickle.HIGHEST_PROTOCOL)
        self._pending += HEADER.pack(len(body)) + body
        self.flush()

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

    @property
    def pending_bytes(self) -> int:
        return len(self._pending)

    def close(self) -> None:
        self.closed = True
        self.sock.close()


class ModelInbox:
    """Model-process side: the frames :class:`ModelFeed` wrote, one at a time (blocking)."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.sock.setblocking(True)
        self._file = sock.makefile("rb", buffering=1 << 16)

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

    def close(self) -> None:
        self._file.close()
        self.sock.close()


def apply(core: AlertChainCore, item: Item, now_ns: int | None) -> ChainOutput | None:
    """One handed-over input into the model process's core (its ``model_rate_hz`` is 0: the
    reader decimated); returns what it produced (None for a reconfiguration)."""
    kind = item[0]
    if kind == "sensor":
        return core.add_sensor(item[1], item[2], now_ns)
    if kind == "total":
        return core.add_total_models(item[1], now_ns)
    if kind == "psecr":
        return core.add_psecr(item[1], now_ns)
    if kind == "contour":
        return core.add_contour(item[1], now_ns)
    if kind == "dots":
        return core.add_dots(item[1], now_ns)
    if kind == "reconfigure":
        core.slip.reconfigure(item[1])
        return None
    raise ValueError(f"model link: unknown input kind {kind!r}")

"""A small Foxglove WebSocket client (subprotocol ``foxglove.sdk.v1``): connects, subscribes to
every channel the server advertises, and decodes each message frame with the channel's advertised
schema (``ros2msg``/``cdr`` with mcap_ros2's dynamic decoder, ``protobuf`` from the advertised
FileDescriptorSet, ``jsonschema``/``json``). Used by the tests and as the client load of
``bench latency --with-viewer``; ``python -m shoe_floor_ros.view.wsclient URL`` prints counts.

Protocol (Foxglove WebSocket protocol): text frames are JSON (``serverInfo``, ``advertise``,
``unadvertise``, ...); the client sends ``{"op": "subscribe", "subscriptions": [{"id", "channelId"}]}``;
binary frame opcode 1 = message data: uint32 subscription id, uint64 log time [ns], payload
(little endian).
"""

from __future__ import annotations

import base64
import json
import re
import struct
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

SUBPROTOCOL = "foxglove.sdk.v1"
OP_MESSAGE_DATA = 1
MAX_RESUBSCRIBE = 1000


@dataclass
class ChannelInfo:
    id: int
    topic: str
    encoding: str
    schema_name: str
    schema_encoding: str
    schema: str
    decoder: Callable[[bytes], Any] | None = None
    count: int = 0
    payloads: list[tuple[int, bytes]] = field(default_factory=list)  # (log time ns, payload)
    messages: list[tuple[int, Any]] = field(default_factory=list)    # the same, decoded
    errors: list[str] = field(default_factory=list)


def make_decoder(c: ChannelInfo) -> Callable[[bytes], Any]:
    """A decoder of payloads from the channel's advertised encoding and schema."""
    if c.encoding == "json":
        return json.loads
    if c.encoding == "cdr" and c.schema_encoding == "ros2msg":
        from mcap.records import Schema
        from mcap_ros2.decoder import DecoderFactory

        dec = DecoderFactory().decoder_for("cdr", Schema(id=c.id, name=c.schema_name,
                                                         encoding="ros2msg", data=c.schema.encode()))
        if dec is None:
            raise ValueError(f"{c.topic}: no cdr decoder for {c.schema_name}")
        return dec
    if c.encoding == "protobuf" and c.schema_encoding == "protobuf":
        from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

        fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(c.schema))
        pool = descriptor_pool.DescriptorPool()
        for fd in fds.file:
            pool.Add(fd)
        cls = message_factory.GetMessageClass(pool.FindMessageTypeByName(c.schema_name))
        return cls.FromString  # type: ignore[no-any-return]
    raise ValueError(f"{c.topic}: unsupported encoding {c.encoding} / schema {c.schema_encoding}")


class FoxgloveClient:
    """Subscribes to every advertised channel; ``keep`` decoded messages per channel (0 = none,
    only counted; -1 = all)."""

    def __init__(self, url: str, decode: bool = True, keep: int = -1, open_timeout_s: float = 10.0) -> None:
        from websockets.sync.client import connect
        from websockets.typing import Subprotocol

        self.ws = connect(url, subprotocols=[Subprotocol(SUBPROTOCOL)], open_timeout=open_timeout_s,
                          max_size=None, compression=None, proxy=None, legacy=True)
        self.decode = decode
        self.keep = keep
        self.server_info: dict[str, Any] = {}
        self.channels: dict[int, ChannelInfo] = {}
        self._sub_to_channel: dict[int, int] = {}
        self._next_sub = 1
        self.statuses: list[dict[str, Any]] = []
        self.resubscribed = 0

    def by_topic(self) -> dict[str, ChannelInfo]:
        return {c.topic: c for c in self.channels.values()}

    def pump(self, until: Callable[[FoxgloveClient], bool], timeout_s: float) -> bool:
        """Read frames until ``until(self)`` holds (True) or ``timeout_s`` passes (False)."""
        from websockets.exceptions import ConnectionClosed

        deadline = time.monotonic() + timeout_s
        while not until(self):
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            try:
                frame = self.ws.recv(timeout=min(left, 0.2))
            except TimeoutError:
                continue
            except ConnectionClosed:
                return until(self)
            self._handle(frame)
        return True

    def _handle(self, frame: str | bytes) -> None:
        if isinstance(frame, str):
            msg = json.loads(frame)
            op = msg.get("op")
            if op == "serverInfo":
                self.server_info = msg
            elif op == "advertise":
                self._advertised(msg["channels"])
            elif op == "unadvertise":
                for cid in msg.get("channelIds", []):
                    self.channels.pop(cid, None)
            elif op == "status":
                self._status(msg)
            return
        if not frame or frame[0] != OP_MESSAGE_DATA:
            return
        sub_id, log_ns = struct.unpack_from("<IQ", frame, 1)
        c = self.channels.get(self._sub_to_channel.get(sub_id, -1))
        if c is None:
            return
        c.count += 1
        if self.keep < 0 or len(c.payloads) < self.keep:
            c.payloads.append((log_ns, bytes(frame[13:])))

    def decode_all(self) -> None:
        """Decode every payload kept (after receiving, so the read loop stays fast)."""
        for c in self.channels.values():
            c.messages = []
            c.errors = [e for e in c.errors if e.startswith("schema:")]
            for log_ns, payload in c.payloads:
                if c.decoder is None:
                    c.errors.append("no decoder")
                    continue
                try:
                    c.messages.append((log_ns, c.decoder(payload)))
                except Exception as exc:  # noqa: BLE001 - recorded for the caller to assert on
                    c.errors.append(f"{type(exc).__name__}: {exc}")

    def _status(self, msg: dict[str, Any]) -> None:
        """foxglove-sdk 0.30 can answer a subscription that follows a new channel's ``advertise``
        at once with "Unknown channel ID: N" (a race inside the server): subscribe again."""
        self.statuses.append(msg)
        m = re.fullmatch(r"Unknown channel ID: (\d+)", str(msg.get("message", "")))
        if m and int(m.group(1)) in self.channels and self.resubscribed < MAX_RESUBSCRIBE:
            self.resubscribed += 1
            self._subscribe([int(m.group(1))])

    def _subscribe(self, channel_ids: list[int]) -> None:
        subs = []
        for cid in channel_ids:
            sid, self._next_sub = self._next_sub, self._next_sub + 1
            self._sub_to_channel[sid] = cid
            subs.append({"id": sid, "channelId": cid})
        if subs:
            self.ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))

    def _advertised(self, chans: list[dict[str, Any]]) -> None:
        for a in chans:
            c = ChannelInfo(int(a["id"]), a["topic"], a["encoding"], a.get("schemaName", ""),
                            a.get("schemaEncoding", ""), a.get("schema", ""))
            if self.decode:
                try:
                    c.decoder = make_decoder(c)
                except Exception as exc:  # noqa: BLE001 - recorded for the caller to assert on
                    c.errors.append(f"schema: {type(exc).__name__}: {exc}")
            self.channels[c.id] = c
        self._subscribe([int(a["id"]) for a in chans])

    def close(self) -> None:
        self.ws.close()

    def __enter__(self) -> FoxgloveClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def main(argv: list[str] | None = None) -> int:
    """``python -m shoe_floor_ros.view.wsclient URL [SECONDS] [--no-decode]``: subscribe to
    everything for SECONDS (or until SIGINT), then print one JSON line of counts per topic."""
    import signal

    args = list(sys.argv[1:] if argv is None else argv)
    decode = "--no-decode" not in args
    args = [a for a in args if a != "--no-decode"]
    url, seconds = args[0], float(args[1]) if len(args) > 1 else float("inf")
    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    t_end = time.monotonic() + seconds
    with FoxgloveClient(url, decode=decode, keep=0) as cl:
        print(f"[wsclient] connected to {url}", flush=True)
        cl.pump(lambda _: stop["now"] or time.monotonic() > t_end, seconds)
        print(json.dumps({c.topic: c.count for c in cl.channels.values()}), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

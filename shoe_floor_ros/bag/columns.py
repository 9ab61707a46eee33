"""Bag topics decoded as NumPy columns, without a Python object per message.

A topic whose messages all have the same CDR layout (same serialised length, the same string and
sequence lengths: a sensor topic with a fixed frame id and fixed-length arrays) is one
fixed-stride record per message. Its layout is walked once from the message definition (rosbags
typestore) and the first message's length prefixes; every message's prefixes are then checked to
agree (one vectorised comparison per prefix) and each primitive field becomes a column view into
the concatenated bytes: ``(n,)`` for a scalar, ``(n, k)`` for a sequence or array of k values.
Little-endian CDR (what rosbag2 writes); anything else, or a topic whose layout varies, raises
:class:`ColumnError` naming why, and the caller falls back to per-message decoding.

``columns(reader, topic)["header.stamp.sec"]`` etc.; :func:`stamps_ns` combines a stamp pair.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.bag.typestore import typestore

PRIMITIVE = {"bool": "u1", "byte": "u1", "char": "u1", "uint8": "u1", "int8": "i1",
             "uint16": "<u2", "int16": "<i2", "uint32": "<u4", "int32": "<i4",
             "uint64": "<u8", "int64": "<i8", "float32": "<f4", "float64": "<f8"}
CDR_LE = (b"\x00\x01", b"\x00\x03")     # CDR / PL_CDR little endian (encapsulation id)
HEADER = 4                              # encapsulation header; alignment counts from after it


class ColumnError(ValueError):
    """The topic cannot be read as fixed-stride columns (the reason says why)."""


@dataclass(frozen=True)
class _Field:
    name: str
    offset: int          # from the start of the serialised message (incl. the 4-byte header)
    dtype: str
    count: int           # values (1 = scalar)


@dataclass(frozen=True)
class _Prefix:
    name: str
    offset: int
    value: int           # the first message's string / sequence length


def _align(pos: int, size: int) -> int:
    rel = pos - HEADER
    return pos + (-rel) % size


class _Walker:
    """Walks one message's CDR bytes along its definition, recording field offsets."""

    def __init__(self, data: bytes) -> None:
        self.data = data
        self.fields: list[_Field] = []
        self.prefixes: list[_Prefix] = []
        self.ts = typestore()

    def _u32(self, pos: int, name: str) -> tuple[int, int]:
        pos = _align(pos, 4)
        n = int(np.frombuffer(self.data, "<u4", 1, pos)[0])
        self.prefixes.append(_Prefix(name, pos, n))
        return pos + 4, n

    def message(self, msgtype: str, pos: int, prefix: str) -> int:
        for name, (nodetype, details) in self.ts.fielddefs[msgtype][1]:
            pos = self.node(int(nodetype), details, pos, prefix + name)
        return pos

    def node(self, nodetype: int, details: Any, pos: int, name: str) -> int:
        if nodetype == 1:                        # BASE
            typ = details[0]
            if typ == "string":
                pos, n = self._u32(pos, name + ".length")
                return pos + n
            return self._primitive(typ, 1, pos, name)
        if nodetype == 2:                        # NAME: nested message
            return self.message(details, pos, name + ".")
        sub, size = details
        if nodetype == 4:                        # SEQUENCE
            pos, size = self._u32(pos, name + ".length")
        if int(sub[0]) != 1 or sub[1][0] == "string":
            if size:
                raise ColumnError(f"{name}: a sequence of {sub[1]} is not a column")
            return pos
        return self._primitive(sub[1][0], size, pos, name)

    def _primitive(self, typ: str, count: int, pos: int, name: str) -> int:
        dt = np.dtype(PRIMITIVE[typ])
        pos = _align(pos, dt.itemsize) if count else pos
        self.fields.append(_Field(name, pos, PRIMITIVE[typ], count))
        return pos + dt.itemsize * count


def columns(raw: list[bytes], msgtype: str) -> dict[str, np.ndarray]:
    """Every primitive field of ``msgtype`` as a column over the messages ``raw`` (serialised
    CDR, in order). Raises :class:`ColumnError` if they do not share one fixed layout."""
    if not raw:
        raise ColumnError("no messages")
    first = raw[0]
    if first[:2] not in CDR_LE:
        raise ColumnError(f"not little-endian CDR (encapsulation {first[:2].hex()})")
    w = _Walker(first)
    end = w.message(msgtype, HEADER, "")
    size = len(first)
    if end > size or size - end > 8:
        raise ColumnError(f"layout walk ended at byte {end} of {size}")
    if any(len(r) != size for r in raw):
        raise ColumnError("messages differ in serialised length")
    buf = np.frombuffer(b"".join(raw), dtype=np.uint8).reshape(len(raw), size)
    for p in w.prefixes:
        got = buf[:, p.offset:p.offset + 4].copy().view("<u4")[:, 0]
        if np.any(got != p.value):
            raise ColumnError(f"{p.name} varies between messages")
    out: dict[str, np.ndarray] = {}
    for f in w.fields:
        nbytes = np.dtype(f.dtype).itemsize * f.count
        col = np.ascontiguousarray(buf[:, f.offset:f.offset + nbytes]).view(f.dtype)
        out[f.name] = col[:, 0] if f.count == 1 else col.reshape(len(raw), f.count)
    return out


def stamps_ns(cols: dict[str, np.ndarray], prefix: str = "header.stamp") -> np.ndarray:
    """``sec`` / ``nanosec`` columns of a Time field -> int64 ns."""
    return cols[prefix + ".sec"].astype(np.int64) * 1_000_000_000 + cols[prefix + ".nanosec"]

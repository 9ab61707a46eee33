"""PSECR array frame protocol, version 1 (specified in docs/protocols.md).

One little-endian datagram per frame::

    off      size  type          field
      0         2  char[2]       magic b"SP"
      2         1  uint8         version (1)
      3         1  uint8         n_units (32)
      4         4  uint32        sequence (frame counter, wraps at 2^32)
      8         8  uint64        device_time_ns (device clock at the trigger)
     16    2 * n   uint16[n]     raw ADC value per unit (12-bit converter: 0..4095)
   16+2n        4  uint32        CRC-32 (zlib / IEEE 802.3) of all preceding bytes

For 32 units a frame is 84 bytes. SFI Sec. 2: 32 independent PSECR units, 100 Hz.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

from shoe_floor_ros.core.stream.errors import ProtocolError

MAGIC = b"SP"
VERSION = 1
N_UNITS = 32
_HEAD = struct.Struct("<2sBBIQ")
_CRC = struct.Struct("<I")
HEAD_SIZE = _HEAD.size  # 16


def frame_size(n_units: int = N_UNITS) -> int:
    return HEAD_SIZE + 2 * n_units + _CRC.size


@dataclass(frozen=True)
class PsecrPacket:
    sequence: int
    device_time_ns: int
    raw: tuple[int, ...]
    version: int = VERSION


def encode(frame: PsecrPacket) -> bytes:
    n = len(frame.raw)
    body = _HEAD.pack(MAGIC, frame.version, n, frame.sequence & 0xFFFFFFFF,
                      frame.device_time_ns & 0xFFFFFFFFFFFFFFFF)
    body += struct.pack(f"<{n}H", *(max(0, min(0xFFFF, int(r))) for r in frame.raw))
    return body + _CRC.pack(zlib.crc32(body))


def decode(data: bytes, n_units: int = N_UNITS) -> PsecrPacket:
    """Decode and validate one frame of ``n_units`` units; ProtocolError(reason) otherwise."""
    want = frame_size(n_units)
    if len(data) < HEAD_SIZE or len(data) != frame_size(data[3]) or len(data) != want:
        raise ProtocolError("size", f"PSECR frame is {len(data)} bytes, expected {want}")
    if data[:2] != MAGIC:
        raise ProtocolError("header", f"bad magic {bytes(data[:2])!r}, expected {MAGIC!r}")
    if data[2] != VERSION:
        raise ProtocolError("version", f"protocol version {data[2]}, this reader speaks {VERSION}")
    (crc,) = _CRC.unpack_from(data, want - _CRC.size)
    if zlib.crc32(data[: want - _CRC.size]) != crc:
        raise ProtocolError("checksum", "CRC-32 mismatch")
    _, version, _n, seq, dev_ns = _HEAD.unpack_from(data)
    raw = struct.unpack_from(f"<{n_units}H", data, HEAD_SIZE)
    return PsecrPacket(seq, dev_ns, raw, version)

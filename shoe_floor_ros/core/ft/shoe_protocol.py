"""The shoe's own F/T datagram protocol, version 1 (specified in docs/protocols.md).

One little-endian 48-byte datagram per sensor and trigger::

    off size type        field
      0    2 char[2]     magic b"SF"
      2    1 uint8       version (1)
      3    1 uint8       sensor_id (0 = hindfoot, 1 = forefoot)
      4    4 uint32      sequence: trigger counter, shared by both sensors of a shoe (wraps at 2^32)
      8    8 uint64      device_time_ns: device clock at the trigger
     16   24 float32[6]  raw gauge channels c0..c5 (calibrated with the 6x6 matrix on the host)
     40    4 uint32      status bits (STATUS_*)
     44    4 uint32      CRC-32 (zlib / IEEE 802.3) of bytes 0..43

SFI Sec. 2: both sensors are triggered together at 100 Hz and streamed over wireless Ethernet.
"""

from __future__ import annotations

import math
import struct
import zlib
from dataclasses import dataclass

from shoe_floor_ros.core.stream.errors import ProtocolError

MAGIC = b"SF"
VERSION = 1
SENSOR_HINDFOOT = 0
SENSOR_FOREFOOT = 1
STATUS_OK = 0
STATUS_SATURATED = 0x1
STATUS_GAUGE_FAULT = 0x2
STATUS_LOW_BATTERY = 0x4

_BODY = struct.Struct("<2sBBIQ6fI")
_CRC = struct.Struct("<I")
BODY_SIZE = _BODY.size  # 44
DATAGRAM_SIZE = BODY_SIZE + _CRC.size  # 48


@dataclass(frozen=True)
class ShoeFtPacket:
    sensor_id: int
    sequence: int
    device_time_ns: int
    channels: tuple[float, float, float, float, float, float]
    status: int = STATUS_OK
    version: int = VERSION


def encode(pkt: ShoeFtPacket) -> bytes:
    body = _BODY.pack(MAGIC, pkt.version, pkt.sensor_id, pkt.sequence & 0xFFFFFFFF,
                      pkt.device_time_ns & 0xFFFFFFFFFFFFFFFF, *pkt.channels, pkt.status & 0xFFFFFFFF)
    return body + _CRC.pack(zlib.crc32(body))


def decode(data: bytes) -> ShoeFtPacket:
    """Decode and validate one datagram; ProtocolError(reason) names what is wrong."""
    if len(data) != DATAGRAM_SIZE:
        raise ProtocolError("size", f"shoe F/T datagram is {len(data)} bytes, expected {DATAGRAM_SIZE}")
    if data[:2] != MAGIC:
        raise ProtocolError("header", f"bad magic {bytes(data[:2])!r}, expected {MAGIC!r}")
    if data[2] != VERSION:
        raise ProtocolError("version", f"protocol version {data[2]}, this driver speaks {VERSION}")
    (crc,) = _CRC.unpack_from(data, BODY_SIZE)
    if zlib.crc32(data[:BODY_SIZE]) != crc:
        raise ProtocolError("checksum", "CRC-32 mismatch")
    _, version, sensor_id, seq, dev_ns, *ch, status = _BODY.unpack_from(data)
    if not all(math.isfinite(c) for c in ch):
        raise ProtocolError("nonfinite", f"channel values not finite: {ch}")
    return ShoeFtPacket(sensor_id, seq, dev_ns, tuple(ch), status, version)

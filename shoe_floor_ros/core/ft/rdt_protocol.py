"""ATI Net F/T "Raw Data Transfer" (RDT) UDP protocol (ATI Net F/T manual, Sec. "RDT").

Port 49152, big-endian. Request (host -> box), 8 bytes ``>HHI``: header 0x1234, command, sample
count (0 = stream forever). Commands: 0x0000 stop, 0x0002 start real-time streaming, 0x0042 set
software bias. Each response record, 36 bytes ``>III6i``: rdt_sequence, ft_sequence, status,
Fx Fy Fz Tx Ty Tz in counts (force = counts / counts_per_force, torque = counts /
counts_per_torque). The box sends each record to the address and port the start request came from.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from shoe_floor_ros.core.stream.errors import ProtocolError

RDT_PORT = 49152
RDT_HEADER = 0x1234
CMD_STOP = 0x0000
CMD_START = 0x0002
CMD_BIAS = 0x0042
COMMANDS = (CMD_STOP, CMD_START, CMD_BIAS)

_REQUEST = struct.Struct(">HHI")
_RECORD = struct.Struct(">III6i")
REQUEST_SIZE = _REQUEST.size  # 8
RECORD_SIZE = _RECORD.size  # 36
INT32_MIN, INT32_MAX = -(2**31), 2**31 - 1


@dataclass(frozen=True)
class RdtRecord:
    rdt_sequence: int
    ft_sequence: int
    status: int
    counts: tuple[int, int, int, int, int, int]


def encode_request(command: int, sample_count: int = 0) -> bytes:
    if command not in COMMANDS:
        raise ValueError(f"unknown RDT command 0x{command:04x}")
    return _REQUEST.pack(RDT_HEADER, command, sample_count)


def decode_request(data: bytes) -> tuple[int, int]:
    """(command, sample_count) of an 8-byte request; ProtocolError otherwise."""
    if len(data) != REQUEST_SIZE:
        raise ProtocolError("size", f"RDT request is {len(data)} bytes, expected {REQUEST_SIZE}")
    header, command, count = _REQUEST.unpack(data)
    if header != RDT_HEADER:
        raise ProtocolError("header", f"RDT request header 0x{header:04x}, expected 0x1234")
    if command not in COMMANDS:
        raise ProtocolError("command", f"unknown RDT command 0x{command:04x}")
    return command, count


def encode_record(rec: RdtRecord) -> bytes:
    return _RECORD.pack(rec.rdt_sequence & 0xFFFFFFFF, rec.ft_sequence & 0xFFFFFFFF,
                        rec.status & 0xFFFFFFFF, *(max(INT32_MIN, min(INT32_MAX, int(c)))
                                                   for c in rec.counts))


def decode_record(data: bytes) -> RdtRecord:
    """One 36-byte RDT record. Truncated or oversized datagrams raise ProtocolError("size")."""
    if len(data) != RECORD_SIZE:
        raise ProtocolError("size", f"RDT record is {len(data)} bytes, expected {RECORD_SIZE}")
    rdt_seq, ft_seq, status, *counts = _RECORD.unpack(data)
    return RdtRecord(rdt_seq, ft_seq, status, tuple(counts))

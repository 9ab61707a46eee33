"""F/T and PSECR wire protocols: round trips, every named defect, and hypothesis fuzzing of the
decoders and of the whole driver core (arbitrary bytes: only counted drops, never an exception,
never a non-finite number)."""

from __future__ import annotations

import math
import struct
import zlib

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shoe_floor_ros.core.ft import rdt_protocol as rdt
from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.core.ft.driver import FtDriverConfig, FtDriverCore
from shoe_floor_ros.core.psecr import protocol as psecr
from shoe_floor_ros.core.psecr.reader import PsecrReaderConfig, PsecrReaderCore
from shoe_floor_ros.core.stream.errors import ProtocolError

i32 = st.integers(-(2**31), 2**31 - 1)
u32 = st.integers(0, 2**32 - 1)
finite32 = st.floats(allow_nan=False, allow_infinity=False, width=32)
FUZZ = settings(max_examples=300, deadline=None)


def test_rdt_request_layout_matches_the_ati_manual() -> None:
    assert rdt.encode_request(rdt.CMD_START, 0) == bytes.fromhex("1234 0002 00000000")
    assert rdt.encode_request(rdt.CMD_STOP) == bytes.fromhex("1234 0000 00000000")
    assert rdt.encode_request(rdt.CMD_BIAS) == bytes.fromhex("1234 0042 00000000")
    assert rdt.decode_request(bytes.fromhex("1234 0002 0000000a")) == (rdt.CMD_START, 10)


@pytest.mark.parametrize(("data", "reason"), [
    (bytes.fromhex("1235 0002 00000000"), "header"),
    (bytes.fromhex("1234 0007 00000000"), "command"),
    (bytes.fromhex("1234 0002 0000"), "size"),
])
def test_rdt_bad_requests(data: bytes, reason: str) -> None:
    with pytest.raises(ProtocolError) as exc:
        rdt.decode_request(data)
    assert exc.value.reason == reason


def test_rdt_record_is_big_endian_36_bytes() -> None:
    rec = rdt.RdtRecord(1, 2, 0, (1_000_000, -2, 3, 4, 5, -6))
    data = rdt.encode_record(rec)
    assert len(data) == 36
    assert data[:12] == bytes.fromhex("00000001 00000002 00000000")
    assert struct.unpack(">i", data[12:16])[0] == 1_000_000
    assert rdt.decode_record(data) == rec


@given(u32, u32, u32, st.tuples(i32, i32, i32, i32, i32, i32))
@FUZZ
def test_rdt_record_round_trip(a: int, b: int, s: int, counts: tuple) -> None:
    rec = rdt.RdtRecord(a, b, s, counts)
    assert rdt.decode_record(rdt.encode_record(rec)) == rec


@given(st.binary(max_size=100))
@FUZZ
def test_rdt_decoder_only_raises_protocol_error(data: bytes) -> None:
    try:
        rec = rdt.decode_record(data)
    except ProtocolError as exc:
        assert exc.reason == "size"
        assert len(data) != 36
    else:
        assert len(data) == 36 and len(rec.counts) == 6


@given(st.integers(0, 255), u32, st.integers(0, 2**64 - 1), st.tuples(*[finite32] * 6), u32)
@FUZZ
def test_shoe_round_trip(sid: int, seq: int, dev: int, ch: tuple, status: int) -> None:
    pkt = shoe.ShoeFtPacket(sid, seq, dev, ch, status)
    data = shoe.encode(pkt)
    assert len(data) == shoe.DATAGRAM_SIZE == 48
    assert shoe.decode(data) == pkt


@given(st.data())
@FUZZ
def test_shoe_crc_catches_every_single_bit_flip(data: st.DataObject) -> None:
    raw = bytearray(shoe.encode(shoe.ShoeFtPacket(1, 7, 123, (1.0, 2.0, 3.0, 4.0, 5.0, 6.0))))
    i = data.draw(st.integers(2 * 8, 48 * 8 - 1))  # past the magic: every other bit
    raw[i // 8] ^= 1 << (i % 8)
    with pytest.raises(ProtocolError) as exc:
        shoe.decode(bytes(raw))
    assert exc.value.reason in ("checksum", "version")


@pytest.mark.parametrize(("mutate", "reason"), [
    (lambda d: d[:-1], "size"),
    (lambda d: d + b"\0", "size"),
    (lambda d: b"XX" + d[2:], "header"),
    (lambda d: d[:2] + b"\x02" + d[3:], "version"),
    (lambda d: d[:-4] + struct.pack("<I", zlib.crc32(d[:-4]) ^ 1), "checksum"),
])
def test_shoe_named_defects(mutate, reason: str) -> None:
    good = shoe.encode(shoe.ShoeFtPacket(0, 1, 2, (0.0,) * 6))
    with pytest.raises(ProtocolError) as exc:
        shoe.decode(mutate(good))
    assert exc.value.reason == reason


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_shoe_nonfinite_channel_is_rejected(bad: float) -> None:
    data = shoe.encode(shoe.ShoeFtPacket(0, 1, 2, (0.0, bad, 0.0, 0.0, 0.0, 0.0)))
    with pytest.raises(ProtocolError) as exc:
        shoe.decode(data)
    assert exc.value.reason == "nonfinite"


@given(st.binary(max_size=120))
@FUZZ
def test_shoe_decoder_only_raises_protocol_error(data: bytes) -> None:
    try:
        pkt = shoe.decode(data)
    except ProtocolError:
        return
    assert all(math.isfinite(c) for c in pkt.channels)


@given(u32, st.integers(0, 2**64 - 1), st.lists(st.integers(0, 65535), min_size=32, max_size=32))
@FUZZ
def test_psecr_round_trip(seq: int, dev: int, raw: list[int]) -> None:
    f = psecr.PsecrPacket(seq, dev, tuple(raw))
    data = psecr.encode(f)
    assert len(data) == psecr.frame_size(32) == 84
    assert psecr.decode(data) == f


@given(st.binary(max_size=200))
@FUZZ
def test_psecr_decoder_only_raises_protocol_error(data: bytes) -> None:
    try:
        psecr.decode(data)
    except ProtocolError as exc:
        assert exc.reason in ("size", "header", "version", "checksum")


def test_psecr_wrong_unit_count_is_a_size_error() -> None:
    data = psecr.encode(psecr.PsecrPacket(1, 2, (5,) * 16))
    with pytest.raises(ProtocolError) as exc:
        psecr.decode(data, 32)
    assert exc.value.reason == "size"


def _valid_shoe_or_noise() -> st.SearchStrategy[bytes]:
    good = st.builds(lambda sid, seq, ch: shoe.encode(shoe.ShoeFtPacket(sid, seq, seq * 10_000_000, ch)),
                     st.integers(0, 2), st.integers(0, 50),
                     st.tuples(*[st.floats(width=32, allow_subnormal=False)] * 6))
    return st.one_of(good, st.binary(max_size=64))


@given(st.lists(_valid_shoe_or_noise(), max_size=40))
@settings(max_examples=150, deadline=None)
def test_driver_core_survives_anything_and_never_outputs_nan(datagrams: list[bytes]) -> None:
    core = FtDriverCore(FtDriverConfig())
    t = 1_700_000_000_000_000_000
    for i, d in enumerate(datagrams):
        reading, total = core.process(d, t + i * 5_000_000)
        for w in ([] if reading is None else [reading.wrench, reading.wrench_shoe]) + (
                [] if total is None else [total.wrench]):
            assert all(math.isfinite(v) for v in w)
    accepted = sum(s.published for s in core.sensors.values())
    dropped = sum(core.malformed.values()) + sum(
        s.seq.duplicates + s.seq.late for s in core.sensors.values())
    assert accepted + dropped == len(datagrams)


@given(st.lists(st.one_of(st.binary(min_size=84, max_size=84), st.binary(max_size=100)), max_size=30))
@settings(max_examples=100, deadline=None)
def test_psecr_core_survives_anything(datagrams: list[bytes]) -> None:
    core = PsecrReaderCore(PsecrReaderConfig())
    for i, d in enumerate(datagrams):
        out = core.process(d, 1_700_000_000_000_000_000 + i)
        if out is not None:
            assert all(math.isfinite(v) for v in out.force_n)
    dropped = sum(core.malformed.values()) + core.seq.duplicates + core.seq.late
    assert core.published + dropped == len(datagrams)

"""PSECR core: calibration curve raw -> N, saturated/dead flags, the 32-unit layout."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from shoe_floor_ros.core.psecr import protocol
from shoe_floor_ros.core.psecr.calibration import (
    STATUS_DEAD,
    STATUS_OK,
    STATUS_SATURATED,
    PsecrCalibration,
)
from shoe_floor_ros.core.psecr.layout import SOLE_LENGTH_M, default_layout, load_layout
from shoe_floor_ros.core.psecr.reader import PsecrReaderConfig, PsecrReaderCore

ROOT = Path(__file__).resolve().parents[1]


def test_curve_interpolates_per_unit_gain_and_offset() -> None:
    cal = PsecrCalibration(n_units=2, curve_raw=(0.0, 1000.0, 2000.0), curve_force_n=(0.0, 10.0, 40.0),
                           unit_gain=(1.0, 2.0), unit_offset_raw=(100.0, 0.0))
    f, s = cal.apply(np.array([1600.0, 500.0]))
    assert f == pytest.approx([25.0, 10.0]) and list(s) == [STATUS_OK, STATUS_OK]
    assert cal.invert(f) == pytest.approx([1600.0, 500.0])


def test_saturated_and_dead_units_are_flagged_and_zeroed() -> None:
    cal = PsecrCalibration(dead_units=(7,))
    raw = np.full(32, 1500.0)
    raw[3] = 4095.0
    raw[5] = 0.0
    f, s = cal.apply(raw)
    assert s[3] == STATUS_SATURATED and s[5] == STATUS_DEAD and s[7] == STATUS_DEAD
    assert f[3] == f[5] == f[7] == 0.0
    assert np.all(f[[0, 1, 2, 4, 6]] > 0) and np.all(np.isfinite(f))


def test_bad_curve_is_a_clear_error() -> None:
    with pytest.raises(ValueError, match="increasing"):
        PsecrCalibration(curve_raw=(0.0, 2.0, 1.0), curve_force_n=(0.0, 1.0, 2.0))
    with pytest.raises(ValueError, match="unit_gain"):
        PsecrCalibration(unit_gain=(1.0,) * 31)


def test_default_layout_32_units_sections_of_1_to_4_on_the_sole() -> None:
    lay = default_layout("left")
    assert lay.n_units == protocol.N_UNITS == 32
    counts = np.bincount(lay.section_index)
    assert set(counts) <= {1, 2, 3, 4} and {1, 2, 3, 4} <= set(counts)
    assert 0 < min(lay.x_m) and max(lay.x_m) < SOLE_LENGTH_M
    assert max(abs(y) for y in lay.y_m) < 0.05
    # a section is transverse: one x per section, sections ordered heel -> toe
    xs = [{x for x, s in zip(lay.x_m, lay.section_index) if s == k} for k in range(len(counts))]
    assert all(len(x) == 1 for x in xs)
    assert [next(iter(x)) for x in xs] == sorted(next(iter(x)) for x in xs)
    right = default_layout("right")
    assert right.y_m == tuple(-y for y in lay.y_m)


def test_layout_file_is_the_default_layout() -> None:
    assert load_layout(ROOT / "config" / "psecr_layout.yaml") == default_layout("left")
    cfg = PsecrReaderConfig(foot="right", layout_file="config/psecr_layout.yaml")
    assert cfg.layout() == default_layout("right")


def test_reader_core_frames_to_forces() -> None:
    core = PsecrReaderCore(PsecrReaderConfig())
    cal = core.calibration
    want = np.linspace(0.0, 60.0, 32)
    raw = np.round(cal.invert(want))
    t0 = 1_700_000_000_000_000_000
    for k in range(5):
        frame = protocol.PsecrPacket(k, k * 10_000_000, tuple(int(r) for r in raw))
        out = core.process(protocol.encode(frame), t0 + k * 10_000_000 + 300_000)
        assert out is not None
    assert out.force_n == pytest.approx(want, abs=0.05)
    assert abs(out.stamp_ns - (t0 + 4 * 10_000_000)) <= 300_000
    core.process(protocol.encode(protocol.PsecrPacket(3, 0, tuple(int(r) for r in raw))), t0)
    assert core.seq.duplicates == 1


def test_reader_core_array_reboot_is_a_restart() -> None:
    core = PsecrReaderCore(PsecrReaderConfig())
    raw = (500,) * 32
    t0 = 1_700_000_000_000_000_000
    for k in range(200):
        core.process(protocol.encode(protocol.PsecrPacket(k, k * 10_000_000, raw)), t0 + k * 10_000_000)
    outs = [core.process(protocol.encode(protocol.PsecrPacket(k, k * 10_000_000, raw)),
                         t0 + (300 + k) * 10_000_000) for k in range(3)]
    assert all(o is not None for o in outs) and core.seq.restarts == 1 and core.seq.duplicates == 0


@given(st.lists(st.integers(0, 65535), min_size=32, max_size=32))
@settings(max_examples=200, deadline=None)
def test_calibration_of_any_raw_frame_is_finite_and_flagged(raw: list[int]) -> None:
    cal = PsecrCalibration()
    f, s = cal.apply(np.asarray(raw, float))
    r = np.asarray(raw)
    assert np.all(np.isfinite(f)) and np.all(f >= 0) and np.all(f <= 80.0 * 1.0 + 1e-9)
    assert np.all((s == STATUS_SATURATED) == (r >= 4000))
    assert np.all((s == STATUS_DEAD) == (r <= 5))
    assert np.all(f[s != STATUS_OK] == 0.0)

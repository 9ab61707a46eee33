"""Bag columns (bag/columns.py) equal rosbags' per-message decoding, field for field, on a
committed bag; a topic whose layout varies is refused with the reason."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.columns import ColumnError, columns, stamps_ns
from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.core.timebase import stamp_to_ns

BAG = Path(__file__).resolve().parents[1] / "bags" / "delayed_slip_soap"


def _raw(topic: str) -> tuple[list[bytes], list, str]:
    with BagReader(BAG) as r:
        msgs = list(r.messages([topic]))
        return [m.rawdata for m in msgs], [r.decode(m) for m in msgs], msgs[0].msgtype


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_wrench_columns_equal_rosbags() -> None:
    raw, msgs, msgtype = _raw("/left/ft/total_wrench")
    c = columns(raw, msgtype)
    assert stamps_ns(c).tolist() == [stamp_to_ns(m.header.stamp) for m in msgs]
    for part in ("force", "torque"):
        for axis in ("x", "y", "z"):
            want = [getattr(getattr(m.wrench, part), axis) for m in msgs]
            np.testing.assert_array_equal(c[f"wrench.{part}.{axis}"], want)


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_psecr_columns_equal_rosbags() -> None:
    raw, msgs, msgtype = _raw("/left/psecr/readings")
    c = columns(raw, msgtype)
    assert stamps_ns(c, "receive_stamp").tolist() == [stamp_to_ns(m.receive_stamp) for m in msgs]
    assert c["sequence"].tolist() == [m.sequence for m in msgs]
    for name in ("force_n", "raw", "status", "unit_x_m", "unit_y_m", "section_index"):
        np.testing.assert_array_equal(c[name], np.stack([np.asarray(getattr(m, name)) for m in msgs]))


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_varying_layout_is_refused() -> None:
    raw, _, msgtype = _raw("/left/ft/total_wrench")
    with pytest.raises(ColumnError, match="length"):
        columns([raw[0], raw[1] + b"\x00" * 8], msgtype)
    with pytest.raises(ColumnError, match="no messages"):
        columns([], msgtype)

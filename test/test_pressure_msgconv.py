"""PressureField / ContactContour / PsecrReadings converters on rclpy and rosbags messages."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from shoe_floor_ros.core.interfaces import ContourSource
from shoe_floor_ros.core.pressure.estimator import PressureEstimator
from shoe_floor_ros.core.pressure.synthetic import synthetic_case
from shoe_floor_ros.msgconv.pressure import (
    build_pressure_field,
    field_from_msg,
    params_from_msg,
    polygon_from_contour,
    psecr_from_msg,
    rclpy_pressure_types,
    rosbags_pressure_types,
)


@pytest.mark.parametrize("kind", ["rclpy", "rosbags"])
def test_pressure_field_round_trip(kind: str) -> None:
    types = rclpy_pressure_types() if kind == "rclpy" else rosbags_pressure_types()
    case = synthetic_case(0.46)
    est = PressureEstimator().estimate(case.polygon, case.forces, case.psecr, 0.46)
    msg = build_pressure_field(types, est, 1_700_000_000_123_456_789, "left_contact")
    assert msg.header.stamp.sec == 1_700_000_000 and msg.header.stamp.nanosec == 123_456_789
    f = field_from_msg(msg)
    assert np.array_equal(f.values, est.field.values) and np.array_equal(f.mask, est.field.mask)
    assert f.grid == est.field.grid
    p = params_from_msg(msg)
    assert np.allclose(p.legendre_coefficients, est.params.legendre_coefficients)
    assert np.allclose(p.section_x_m, est.params.section_x_m)
    assert msg.valid and msg.total_force_n == est.total_force_n and msg.flags == est.flags


def test_invalid_estimate_is_published_as_zeros() -> None:
    case = synthetic_case(0.46)
    forces = case.forces
    forces.normal_force_n = float("nan")
    est = PressureEstimator().estimate(case.polygon, forces, case.psecr, 0.46)
    msg = build_pressure_field(rosbags_pressure_types(), est, 0, "left_contact")
    assert not msg.valid and msg.flags & 2
    assert not np.any(msg.pressure_pa) and not np.any(msg.in_contact)
    assert msg.total_force_n == 0.0 and msg.legendre_coefficients.size == 0


def test_psecr_and_contour_readers() -> None:
    good = SimpleNamespace(force_n=[1.0, 2.0], status=b"\x00\x02", unit_x_m=[0.1, 0.2],
                           unit_y_m=[0.0, 0.01], section_index=[0, 1])
    fr = psecr_from_msg(good)
    assert list(fr.status) == [0, 2] and list(fr.section_index) == [0, 1]
    bad = SimpleNamespace(**{**good.__dict__, "unit_y_m": [0.0]})
    with pytest.raises(ValueError, match="disagree"):
        psecr_from_msg(bad)
    contour = SimpleNamespace(source=0, valid=True, x_m=[0, 0.1, 0.1], y_m=[0, 0, 0.02],
                              origin_in_shoe_x_m=0.01, origin_in_shoe_y_m=0.0,
                              heading_in_shoe_rad=0.0)
    poly = polygon_from_contour(contour)
    assert poly.valid and poly.source == ContourSource.VISION and poly.origin_in_shoe_x_m == 0.01
    contour.valid = False
    assert not polygon_from_contour(contour).valid
    contour.valid, contour.source = True, 99
    assert polygon_from_contour(contour).source == ContourSource.NONE

"""PressureField / ContactContour / PsecrReadings <-> pressure core (rclpy or rosbags alike).

Readers use attribute access only. :func:`build_pressure_field` takes the message classes in a
namespace (``types.PressureField, .GridSpec, .Header, .Time``): :func:`rclpy_pressure_types` or
:func:`rosbags_pressure_types`. Arrays are given as ``array.array`` to rclpy classes (their
setters reject numpy arrays) and as numpy arrays to rosbags classes.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np

from shoe_floor_ros.core.interfaces import (
    CalibratedPsecrFrame,
    ContactPolygon,
    ContourSource,
    GridField,
    GridSpec,
)
from shoe_floor_ros.core.pressure.estimator import PressureEstimate
from shoe_floor_ros.core.pressure.model import PressureModelParams
from shoe_floor_ros.msgconv.common import f64_array, header_msg, is_rosbags, u8_array


def polygon_from_contour(msg: Any) -> ContactPolygon:
    """ContactContour -> ContactPolygon (empty, source kept, when ``valid`` is false)."""
    try:
        src = ContourSource(int(msg.source))
    except ValueError:
        src = ContourSource.NONE
    x = np.asarray(msg.x_m, dtype=float)
    y = np.asarray(msg.y_m, dtype=float)
    if not bool(msg.valid) or x.shape != y.shape:
        return ContactPolygon(np.zeros(0), np.zeros(0), src)
    return ContactPolygon(x, y, src, float(msg.origin_in_shoe_x_m), float(msg.origin_in_shoe_y_m),
                          float(msg.heading_in_shoe_rad))


def psecr_from_msg(msg: Any) -> CalibratedPsecrFrame:
    """PsecrReadings -> CalibratedPsecrFrame; ValueError if the per-unit arrays disagree in length."""
    force = np.asarray(msg.force_n, dtype=float)
    status = np.frombuffer(bytes(msg.status), dtype=np.uint8) if isinstance(
        msg.status, (bytes, bytearray)) else np.asarray(msg.status, dtype=np.uint8)
    ux = np.asarray(msg.unit_x_m, dtype=float)
    uy = np.asarray(msg.unit_y_m, dtype=float)
    sec = np.asarray(msg.section_index, dtype=np.int64)
    n = len(force)
    if not (len(status) == len(ux) == len(uy) == len(sec) == n):
        raise ValueError(f"PsecrReadings arrays disagree: force {n}, status {len(status)}, "
                         f"x {len(ux)}, y {len(uy)}, section {len(sec)}")
    return CalibratedPsecrFrame(force, status, ux, uy, sec)








def _scalars(est: PressureEstimate) -> list[float]:
    p = est.params
    return [est.total_force_n, est.cop_x_m, est.cop_y_m, est.contact_length_m, p.heel_scale_n,
            p.toe_scale_n, p.heel_mu, p.heel_sigma, p.toe_mu, p.toe_sigma]


def publishable(est: PressureEstimate) -> bool:
    """The ``valid`` flag of the estimate's PressureField: valid and every number finite."""
    return bool(est.valid and np.all(np.isfinite(est.field.values))
                and all(math.isfinite(v) for v in _scalars(est)))


def published_field(est: PressureEstimate) -> GridField | None:
    """What :func:`field_from_msg` reads back from the estimate's PressureField (``None`` when
    it is flagged not valid): the offline hand-over between stages, without the message."""
    if not publishable(est):
        return None
    f = est.field
    return GridField(f.grid, np.asarray(f.values, dtype=float), np.asarray(f.mask, dtype=bool))


def build_pressure_field(types: Any, est: PressureEstimate, stamp_ns: int,
                         frame_id: str) -> Any:
    """A PressureField message from an estimate. Invalid estimates carry zeros, never NaN."""
    rb = is_rosbags(types.PressureField)
    g = est.field.grid
    p = est.params
    ok = publishable(est)
    finite = est.valid and bool(np.all(np.isfinite(est.field.values)))
    values = est.field.values if finite else np.zeros(g.shape)
    scal = _scalars(est)
    if not ok:
        scal = [0.0] * len(scal)
    coeffs = np.asarray(p.legendre_coefficients, float) if ok else np.zeros(0)
    sec_x = np.asarray(p.section_x_m, float) if ok else np.zeros(0)
    if coeffs.size and not np.all(np.isfinite(coeffs)):
        coeffs, sec_x = np.zeros(0), np.zeros(0)
    return types.PressureField(
        header=header_msg(types, stamp_ns, frame_id),
        valid=bool(ok), flags=int(est.flags) & 0xFF, contour_source=int(est.contour_source),
        grid=types.GridSpec(origin_x_m=float(g.origin_x_m), origin_y_m=float(g.origin_y_m),
                            cell_size_m=float(g.cell_size_m), nx=int(g.nx), ny=int(g.ny)),
        pressure_pa=f64_array(rb, values), in_contact=u8_array(rb, est.field.mask if ok else
                                                     np.zeros(g.shape)),
        total_force_n=float(scal[0]), cop_x_m=float(scal[1]), cop_y_m=float(scal[2]),
        contact_length_m=float(scal[3]), heel_scale_n=float(scal[4]),
        toe_scale_n=float(scal[5]), heel_mu=float(scal[6]), heel_sigma=float(scal[7]),
        toe_mu=float(scal[8]), toe_sigma=float(scal[9]), legendre_order=int(p.legendre_order),
        section_x_m=f64_array(rb, sec_x), legendre_coefficients=f64_array(rb, coeffs))


def grid_from_msg(msg: Any) -> GridSpec:
    g = msg.grid
    return GridSpec(float(g.origin_x_m), float(g.origin_y_m), float(g.cell_size_m), int(g.nx),
                    int(g.ny))


def field_from_msg(msg: Any) -> GridField:
    """PressureField -> GridField (pressure [Pa], mask from ``in_contact``; pressure > 0 if empty)."""
    grid = grid_from_msg(msg)
    values = np.asarray(msg.pressure_pa, dtype=float)
    if values.size != grid.nx * grid.ny:
        raise ValueError(f"pressure_pa has {values.size} cells, grid {grid.nx}x{grid.ny}")
    values = values.reshape(grid.shape)
    raw = msg.in_contact
    flags = (np.frombuffer(bytes(raw), dtype=np.uint8) if isinstance(raw, (bytes, bytearray))
             else np.asarray(raw, dtype=np.uint8))
    mask = flags.reshape(grid.shape).astype(bool) if flags.size == values.size else values > 0
    return GridField(grid, values, mask)


def params_from_msg(msg: Any) -> PressureModelParams:
    order = int(msg.legendre_order)
    sx = np.asarray(msg.section_x_m, dtype=float)
    c = np.asarray(msg.legendre_coefficients, dtype=float)
    c = c.reshape(sx.size, order + 1) if c.size == sx.size * (order + 1) else np.zeros((0, order + 1))
    return PressureModelParams(float(msg.heel_scale_n), float(msg.toe_scale_n), float(msg.heel_mu),
                               float(msg.heel_sigma), float(msg.toe_mu), float(msg.toe_sigma),
                               max(order, 1), sx if c.size else np.zeros(0), c)


def rclpy_pressure_types() -> Any:
    from builtin_interfaces.msg import Time
    from shoe_floor_msgs.msg import GridSpec as GridSpecMsg
    from shoe_floor_msgs.msg import PressureField
    from std_msgs.msg import Header

    return SimpleNamespace(PressureField=PressureField, GridSpec=GridSpecMsg, Header=Header,
                           Time=Time)


def rosbags_pressure_types() -> Any:
    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    return SimpleNamespace(PressureField=ts["shoe_floor_msgs/msg/PressureField"],
                           GridSpec=ts["shoe_floor_msgs/msg/GridSpec"],
                           Header=ts["std_msgs/msg/Header"], Time=ts["builtin_interfaces/msg/Time"])

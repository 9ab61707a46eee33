"""Friction core <-> FrictionField / SlipAlert messages; DotField -> vision slip fraction.

Builders take a namespace of message classes (``types.FrictionField``, ``.SlipAlert``,
``.GridSpec``, ``.Header``, ``.Time``): :func:`rclpy_friction_types` in the node,
:func:`rosbags_friction_types` offline. The PressureField reader is the pressure engineer's
:func:`shoe_floor_ros.msgconv.pressure.field_from_msg` (reused, not duplicated).
Published numbers are never NaN: invalid results carry zeros and ``valid = false``.
"""

from __future__ import annotations

import math
from types import SimpleNamespace
from typing import Any

import numpy as np

from shoe_floor_ros.core.friction.alerts import Alert
from shoe_floor_ros.core.friction.solver import FrictionResult
from shoe_floor_ros.core.interfaces import GridSpec
from shoe_floor_ros.msgconv.common import f64_array, finite_or_zero, is_rosbags, time_msg, u8_array
from shoe_floor_ros.msgconv.pressure import grid_from_msg

ALERT_TYPES = {"partial_slip": 1, "onset": 2, "termination": 3}     # SlipAlert.TYPE_*
ALERT_TYPE_NAMES = {v: k for k, v in ALERT_TYPES.items()}
DOT_SLIP = 1                                                         # DotField.DOT_SLIP






def build_friction_field(types: Any, res: FrictionResult | None, stamp_ns: int, frame_id: str,
                         grid: GridSpec | None = None) -> Any:
    """FrictionField on the beam grid (per-cell arrays, row-major; 0 outside contact)."""
    rb = is_rosbags(types.FrictionField)
    if res is None:
        g = grid or GridSpec(0.0, 0.0, 1.0, 0, 0)
        z = np.zeros(g.nx * g.ny)
        return types.FrictionField(
            header=types.Header(stamp=time_msg(types, stamp_ns), frame_id=frame_id), valid=False,
            grid=types.GridSpec(origin_x_m=float(g.origin_x_m), origin_y_m=float(g.origin_y_m),
                                cell_size_m=float(g.cell_size_m), nx=int(g.nx), ny=int(g.ny)),
            in_contact=u8_array(rb, z), friction_x_n=f64_array(rb, z), friction_y_n=f64_array(rb, z),
            deflection_x_m=f64_array(rb, z), deflection_y_m=f64_array(rb, z), stick=u8_array(rb, z),
            slip_fraction=0.0, global_slip=False, applied_friction_x_n=0.0,
            applied_friction_y_n=0.0, capacity_n=0.0, mu=0.0, iterations=0, residual_n=0.0,
            beam_count=0)
    net = res.network
    g = net.grid
    arrays = [np.nan_to_num(net.to_grid(a), nan=0.0, posinf=0.0, neginf=0.0) for a in
              (res.friction_x_n, res.friction_y_n, res.deflection_x_m, res.deflection_y_m)]
    return types.FrictionField(
        header=types.Header(stamp=time_msg(types, stamp_ns), frame_id=frame_id),
        valid=bool(np.all([np.all(np.isfinite(a)) for a in
                           (res.friction_x_n, res.deflection_x_m)])),
        grid=types.GridSpec(origin_x_m=float(g.origin_x_m), origin_y_m=float(g.origin_y_m),
                            cell_size_m=float(g.cell_size_m), nx=int(g.nx), ny=int(g.ny)),
        in_contact=u8_array(rb, net.mask()), friction_x_n=f64_array(rb, arrays[0]),
        friction_y_n=f64_array(rb, arrays[1]), deflection_x_m=f64_array(rb, arrays[2]),
        deflection_y_m=f64_array(rb, arrays[3]), stick=u8_array(rb, net.to_grid(res.stick.astype(np.uint8))),
        slip_fraction=finite_or_zero(res.slip_fraction), global_slip=bool(res.global_slip),
        applied_friction_x_n=finite_or_zero(res.applied_x_n),
        applied_friction_y_n=finite_or_zero(res.applied_y_n),
        capacity_n=finite_or_zero(res.capacity_n), mu=finite_or_zero(res.mu),
        iterations=int(res.iterations) & 0xFFFFFFFF,
        residual_n=finite_or_zero(res.residual_n), beam_count=int(res.beam_count))


def build_slip_alert(types: Any, alert: Alert, publish_ns: int, frame_id: str) -> Any:
    """SlipAlert: header.stamp = publish time, trigger_stamp = the triggering sample's stamp."""
    return types.SlipAlert(
        header=types.Header(stamp=time_msg(types, publish_ns), frame_id=frame_id),
        trigger_stamp=time_msg(types, alert.stamp_ns),
        decision_stamp=time_msg(types, alert.decided_ns or alert.stamp_ns),
        type=ALERT_TYPES[alert.type], foot=alert.foot,
        source=int(alert.source), evidence_mask=int(alert.evidence_mask) & 0xFF,
        rcof=finite_or_zero(alert.rcof) if alert.rcof_valid else 0.0, rcof_valid=bool(alert.rcof_valid),
        available_cof=finite_or_zero(alert.available_cof), slip_fraction=finite_or_zero(alert.slip_fraction),
        confidence=finite_or_zero(alert.confidence), sequence=int(alert.sequence) & 0xFFFFFFFF)


def vision_slip_fraction(msg: Any) -> float | None:
    """The dot field's slipping share of the dots in contact, or None if not usable."""
    if not bool(getattr(msg, "valid", False)):
        return None
    v = float(msg.slip_area_fraction)
    return v if math.isfinite(v) and 0.0 <= v <= 1.0 else None


def rclpy_friction_types() -> Any:
    from builtin_interfaces.msg import Time
    from shoe_floor_msgs.msg import FrictionField, SlipAlert
    from shoe_floor_msgs.msg import GridSpec as GridSpecMsg
    from std_msgs.msg import Header

    return SimpleNamespace(FrictionField=FrictionField, SlipAlert=SlipAlert, GridSpec=GridSpecMsg,
                           Header=Header, Time=Time)


def rosbags_friction_types() -> Any:
    from shoe_floor_ros.bag.typestore import typestore

    ts = typestore().types
    return SimpleNamespace(FrictionField=ts["shoe_floor_msgs/msg/FrictionField"],
                           SlipAlert=ts["shoe_floor_msgs/msg/SlipAlert"],
                           GridSpec=ts["shoe_floor_msgs/msg/GridSpec"],
                           Header=ts["std_msgs/msg/Header"], Time=ts["builtin_interfaces/msg/Time"])


def friction_maps_from_msg(msg: Any) -> tuple[GridSpec, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """FrictionField -> (grid, friction_x_n, friction_y_n, stick, in_contact), each ``(ny, nx)``;
    ValueError if a per-cell array does not match the grid."""
    grid = grid_from_msg(msg)
    n = grid.nx * grid.ny

    def cells(values: Any, dtype: Any) -> np.ndarray:
        a = (np.frombuffer(bytes(values), dtype=np.uint8) if isinstance(values, (bytes, bytearray))
             else np.asarray(values)).astype(dtype)
        if a.size != n:
            raise ValueError(f"FrictionField array of {a.size} cells on a {grid.nx}x{grid.ny} grid")
        return a.reshape(grid.shape)

    return (grid, cells(msg.friction_x_n, float), cells(msg.friction_y_n, float),
            cells(msg.stick, bool), cells(msg.in_contact, bool))

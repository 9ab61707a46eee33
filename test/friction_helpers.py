"""Synthetic slip bags for the friction tests: PressureField + total wrench of a stance, written
as a real MCAP bag with rosbags (the messages the pressure estimator and ft_driver publish)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.core.friction.synthetic import footprint_field, gait_profiles, stance
from shoe_floor_ros.msgconv.wrench import build_wrench_stamped, rosbags_geometry_types

T0_NS = 1_700_000_000_000_000_000
PF = "shoe_floor_msgs/msg/PressureField"
WS = "geometry_msgs/msg/WrenchStamped"


def _field_msg(ts, t: int, foot: str, f, valid: bool, fz_n: float, length_m: float):
    Time, Header, Grid = (ts["builtin_interfaces/msg/Time"], ts["std_msgs/msg/Header"],
                          ts["shoe_floor_msgs/msg/GridSpec"])
    g = f.grid
    return ts[PF](header=Header(stamp=Time(sec=t // 10**9, nanosec=t % 10**9),
                                frame_id=f"{foot}_contact"), valid=valid,
                  flags=0 if valid else 1, contour_source=1,
                  grid=Grid(origin_x_m=g.origin_x_m, origin_y_m=g.origin_y_m,
                            cell_size_m=g.cell_size_m, nx=g.nx, ny=g.ny),
                  pressure_pa=f.values.ravel().astype(np.float64),
                  in_contact=f.mask.ravel().astype(np.uint8), total_force_n=fz_n, cop_x_m=0.0,
                  cop_y_m=0.0, contact_length_m=length_m, heel_scale_n=0.0, toe_scale_n=0.0,
                  heel_mu=0.0, heel_sigma=0.0, toe_mu=0.0, toe_sigma=0.0, legendre_order=5,
                  section_x_m=np.zeros(0), legendre_coefficients=np.zeros(0))


def write_stance_bag(path: Path, kind: str = "delayed_slip", foot: str = "left",
                     cell_size_m: float = 0.006, nan_at: int | None = None, t0_ns: int = T0_NS,
                     lead_in_s: float = 0.0) -> list:
    """One stance of ``kind`` with heel strike at ``t0_ns``, after ``lead_in_s`` of swing (zero
    wrench, invalid fields). ``nan_at``: that stance sample's field is NaN. Returns the samples."""
    ts = typestore().types
    geo = rosbags_geometry_types()
    _t, rcof, fz = gait_profiles(kind)
    samples = stance(rcof, fz)
    with BagWriter(path) as w:
        n_lead = round(lead_in_s / 0.01)
        for k in range(n_lead, 0, -1):
            t = t0_ns - k * 10_000_000
            w.write(f"/{foot}/ft/total_wrench", WS, t,
                    build_wrench_stamped(geo, t, f"shoe_{foot}", (0.0, 0.0, 0.0)))
            empty = footprint_field(0.01, 0.01, cell_size_m, 0.0)
            empty.values[:] = 0.0
            empty.mask[:] = False
            w.write(f"/{foot}/pressure/field", PF, t + 1_000_000,
                    _field_msg(ts, t, foot, empty, False, 0.0, 0.0))
        for k, s in enumerate(samples):
            t = t0_ns + round(s.t_s * 1e9)
            w.write(f"/{foot}/ft/total_wrench", WS, t,
                    build_wrench_stamped(geo, t, f"shoe_{foot}", (s.fx_n, s.fy_n, s.fz_n)))
            f = footprint_field(s.contact_length_m, 0.09, cell_size_m, s.fz_n, s.heel_fraction,
                                x0_m=s.contact_x0_m)
            if nan_at == k:
                f.values[:] = np.nan
            w.write(f"/{foot}/pressure/field", PF, t + 1_000_000,
                    _field_msg(ts, t, foot, f, True, s.fz_n, s.contact_length_m))
    return samples

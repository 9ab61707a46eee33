"""Synthetic input streams for the pressure estimator tests: a stance of PSECR frames and
wrenches at 100 Hz as rosbags messages in a real MCAP bag (no contour: the stance model)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.core.pressure.synthetic import SyntheticCase, synthetic_case
from shoe_floor_ros.msgconv.wrench import build_wrench_stamped, rosbags_geometry_types

T0_NS = 1_700_000_000_000_000_000
PERIOD_NS = 10_000_000


def stance_cases(n: int) -> list[SyntheticCase]:
    """n frames through one stance (stance fraction estimated the same way by the node)."""
    return [synthetic_case(float(s)) for s in np.linspace(0.06, 0.94, n)]


def psecr_msg(stamp_ns: int, case: SyntheticCase, seq: int, foot: str = "left"):  # type: ignore[no-untyped-def]
    ts = typestore().types
    Time, Header = ts["builtin_interfaces/msg/Time"], ts["std_msgs/msg/Header"]
    st = Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9)
    p = case.psecr
    return ts["shoe_floor_msgs/msg/PsecrReadings"](
        header=Header(stamp=st, frame_id=f"shoe_{foot}"), receive_stamp=st, sequence=seq,
        force_n=np.asarray(p.force_n, float), raw=np.zeros(len(p.force_n)),
        status=np.asarray(p.status, np.uint8), unit_x_m=np.asarray(p.unit_x_m, float),
        unit_y_m=np.asarray(p.unit_y_m, float),
        section_index=np.asarray(p.section_index, np.uint16))


def write_stance_bag(path: Path, cases: list[SyntheticCase], foot: str = "left",
                     drop_total: tuple[int, ...] = (), nan_total: tuple[int, ...] = (),
                     malformed_psecr: tuple[int, ...] = ()) -> list[int]:
    """Write the streams. Frames in ``drop_total`` lack their total wrench, in ``nan_total`` it
    is NaN, in ``malformed_psecr`` the PSECR arrays disagree in length. Returns the stamps."""
    g = rosbags_geometry_types()
    stamps = []
    # swing before the stance so the stance tracker sees heel strike on the first frame
    with BagWriter(path) as w:
        for i, c in enumerate(cases):
            t = T0_NS + i * PERIOD_NS
            stamps.append(t)
            f = c.forces
            w.write(f"/{foot}/ft/hindfoot/wrench", "geometry_msgs/msg/WrenchStamped", t + 1000,
                    build_wrench_stamped(g, t, f"{foot}_hindfoot_ft", (0, 0, f.heel_force_n)))
            ps = psecr_msg(t, c, i, foot)
            if i in malformed_psecr:
                ps.unit_y_m = ps.unit_y_m[:-3]
            w.write(f"/{foot}/psecr/readings", "shoe_floor_msgs/msg/PsecrReadings", t + 2000, ps)
            if i not in drop_total:
                fz = float("nan") if i in nan_total else f.normal_force_n
                w.write(f"/{foot}/ft/total_wrench", "geometry_msgs/msg/WrenchStamped", t + 3000,
                        build_wrench_stamped(g, t, f"shoe_{foot}", (0, 0, fz),
                                             (f.moment_x_nm, f.moment_y_nm, 0)))
            w.write(f"/{foot}/ft/forefoot/wrench", "geometry_msgs/msg/WrenchStamped", t + 4000,
                    build_wrench_stamped(g, t, f"{foot}_forefoot_ft", (0, 0, f.toe_force_n)))
    return stamps

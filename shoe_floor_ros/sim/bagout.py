"""Simulation products -> rosbags messages -> an MCAP bag (deterministic: fixed stamps, fixed
order, log time = header stamp).

Topics (docs/topics.md): per foot ``ft/forefoot/wrench``, ``ft/hindfoot/wrench``,
``ft/total_wrench`` (effect ``ft``), ``psecr/readings`` (``psecr``), ``truth/slip`` (always),
``truth/pressure`` (``pressure``), ``truth/friction`` (``friction``); ``/camera/image_compressed``
(``camera``); ``/floor/condition`` once, at the first stamp, and the same floor in the bag's
``custom_data`` (:func:`scene_floor`). Messages are written sample by sample in time order,
topics in a fixed order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.bag.typestore import typestore
from shoe_floor_ros.bag.writer import BagWriter
from shoe_floor_ros.core.friction.floors import FloorCondition, named_floor
from shoe_floor_ros.core.interfaces import ContourSource
from shoe_floor_ros.core.timebase import ns_to_sec_nsec
from shoe_floor_ros.msgconv.floor import build_floor_condition, rosbags_floor_types
from shoe_floor_ros.sim.pipeline import GLOBAL, SimResult
from shoe_floor_ros.topics import topic

PF_OK, PF_NO_CONTACT, PF_EDGE = 0, 1, 4


class _NoModel:
    heel_scale_n = toe_scale_n = heel_mu = heel_sigma = toe_mu = toe_sigma = 0.0
    legendre_order = 0
    section_x_m: tuple[float, ...] = ()
    legendre_coefficients: tuple[float, ...] = ()


_NO_MODEL = _NoModel()


class _Msgs:
    def __init__(self) -> None:
        self.T = typestore().types

    def time(self, ns: int) -> Any:
        s, n = ns_to_sec_nsec(int(ns))
        return self.T["builtin_interfaces/msg/Time"](sec=s, nanosec=n)

    def header(self, ns: int, frame: str) -> Any:
        return self.T["std_msgs/msg/Header"](stamp=self.time(ns), frame_id=frame)

    def wrench(self, ns: int, frame: str, w: np.ndarray) -> Any:
        T = self.T
        V = T["geometry_msgs/msg/Vector3"]
        return T["geometry_msgs/msg/WrenchStamped"](
            header=self.header(ns, frame),
            wrench=T["geometry_msgs/msg/Wrench"](force=V(x=float(w[0]), y=float(w[1]), z=float(w[2])),
                                                 torque=V(x=float(w[3]), y=float(w[4]), z=float(w[5]))))

    def grid(self, g: Any) -> Any:
        return self.T["shoe_floor_msgs/msg/GridSpec"](
            origin_x_m=float(g.origin_x_m), origin_y_m=float(g.origin_y_m),
            cell_size_m=float(g.cell_size_m), nx=int(g.nx), ny=int(g.ny))


def _f64(a: Any) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).ravel())


def scene_floor(scene: Any) -> FloorCondition:
    """The floor condition a lab would record for ``scene``: the detector's COF of its contaminant
    (``FLOORS``), not the simulator's true COF (``truth/slip`` carries that per sample)."""
    return named_floor(scene.floor.contaminant, f"simulator (scene {scene.name})")


def write_bag(res: SimResult, path: str | Path) -> int:
    """Write every product of ``res`` into a new bag at ``path``; returns the message count."""
    M = _Msgs()
    T = M.T
    sc = res.scene
    entries: list[tuple[int, int, str, str, Any]] = []   # (stamp, order, topic, type, msg)

    def add(ns: int, order: int, name: str, foot: str | None, msg: Any) -> None:
        t = topic(name)
        entries.append((int(ns), order, t.resolved(foot), t.msgtype, msg))

    for fi, foot in enumerate(sc.feet):
        p = res.products[foot]
        kin = p["kinematics"]
        base = 100 * fi
        faults = p.get("packet_faults")
        keep = faults.keep if faults is not None else {}
        ft = p.get("ft")
        ps = p.get("psecr")
        pres = p.get("pressure")
        fric = p.get("friction")
        slip_fraction = fric.slip_fraction() if fric is not None else kin.slip_fraction
        for i in range(kin.n):
            ns = int(kin.stamp_ns[i])
            if ft is not None:
                if keep.get("ft/forefoot", None) is None or keep["ft/forefoot"][i]:
                    add(ns, base + 0, "ft/forefoot/wrench", foot,
                        M.wrench(ns, f"{foot}_forefoot_ft", ft.forefoot[i]))
                if keep.get("ft/hindfoot", None) is None or keep["ft/hindfoot"][i]:
                    add(ns, base + 1, "ft/hindfoot/wrench", foot,
                        M.wrench(ns, f"{foot}_hindfoot_ft", ft.hindfoot[i]))
                    if keep.get("ft/forefoot", None) is None or keep["ft/forefoot"][i]:
                        add(ns, base + 2, "ft/total_wrench", foot,
                            M.wrench(ns, f"shoe_{foot}", ft.total[i]))
            if ps is not None and (keep.get("psecr", None) is None or keep["psecr"][i]):
                lay = ps.layout
                force, raw, status = ps.frame(i)
                add(ns, base + 3, "psecr/readings", foot, T["shoe_floor_msgs/msg/PsecrReadings"](
                    header=M.header(ns, f"shoe_{foot}"), receive_stamp=M.time(ns), sequence=i,
                    force_n=_f64(force), raw=_f64(raw),
                    status=np.ascontiguousarray(status, dtype=np.uint8),
                    unit_x_m=_f64(lay.x_m), unit_y_m=_f64(lay.y_m),
                    section_index=np.asarray(lay.section_index, dtype=np.uint16)))
            add(ns, base + 4, "truth/slip", foot, T["shoe_floor_msgs/msg/SlipTruth"](
                header=M.header(ns, f"shoe_{foot}"), foot=foot, in_contact=bool(kin.in_contact[i]),
                global_slip=bool(kin.global_slip[i]),
                slip_fraction=float(slip_fraction[i]) if kin.in_contact[i] else 0.0,
                slip_velocity_x_m_s=float(kin.slip_velocity_m_s[i, 0]),
                slip_velocity_y_m_s=float(kin.slip_velocity_m_s[i, 1]),
                heel_displacement_m=float(kin.heel_displacement_m[i]),
                stance_percent=float(100.0 * kin.stance_fraction[i]),
                available_cof=float(kin.available_cof[i])))
            fld = pres.fields[i] if pres is not None else None
            if fld is not None and pres is not None:
                pp = pres.params[i] or _NO_MODEL   # truth model: no log-normal parameters
                poly = pres.polygons[i]
                vals = np.where(fld.mask, fld.values, 0.0)
                tot = float(vals.sum()) * fld.grid.cell_area_m2
                xs, ys = fld.grid.centres()
                cop = ((float((vals * xs).sum()) / float(vals.sum()), float((vals * ys).sum())
                        / float(vals.sum())) if vals.sum() > 0 else (0.0, 0.0))
                s = kin.stance_fraction[i]
                add(ns, base + 5, "truth/pressure", foot, T["shoe_floor_msgs/msg/PressureField"](
                    header=M.header(ns, f"{foot}_contact"), valid=True,
                    flags=PF_EDGE if (s < 0.05 or s > 0.95) else PF_OK,
                    contour_source=int(ContourSource.STANCE_MODEL), grid=M.grid(fld.grid),
                    in_contact=np.ascontiguousarray(fld.mask, dtype=np.uint8).ravel(),
                    pressure_pa=_f64(vals), total_force_n=tot, cop_x_m=cop[0], cop_y_m=cop[1],
                    contact_length_m=float(poly.length_m), heel_scale_n=float(pp.heel_scale_n),
                    toe_scale_n=float(pp.toe_scale_n), heel_mu=float(pp.heel_mu),
                    heel_sigma=float(pp.heel_sigma), toe_mu=float(pp.toe_mu),
                    toe_sigma=float(pp.toe_sigma), legendre_order=int(pp.legendre_order),
                    section_x_m=_f64(pp.section_x_m), legendre_coefficients=_f64(pp.legendre_coefficients)))
            r = fric.results[i] if fric is not None else None
            if r is not None:
                g = r.network.grid
                n_cells = g.nx * g.ny
                idx = r.network.iy * g.nx + r.network.ix

                def cells(v: np.ndarray, dtype: type = np.float64, _n: int = n_cells,
                          _idx: np.ndarray = idx) -> np.ndarray:
                    out: np.ndarray = np.zeros(_n, dtype=dtype)
                    out[_idx] = v
                    return out

                add(ns, base + 6, "truth/friction", foot, T["shoe_floor_msgs/msg/FrictionField"](
                    header=M.header(ns, f"{foot}_contact"), valid=True, grid=M.grid(g),
                    in_contact=cells(np.ones(idx.size), np.uint8),
                    friction_x_n=cells(r.friction_x_n), friction_y_n=cells(r.friction_y_n),
                    deflection_x_m=cells(r.deflection_x_m), deflection_y_m=cells(r.deflection_y_m),
                    stick=cells(r.stick.astype(np.uint8), np.uint8),
                    slip_fraction=float(r.slip_fraction), global_slip=bool(r.global_slip),
                    applied_friction_x_n=float(r.applied_x_n), applied_friction_y_n=float(r.applied_y_n),
                    capacity_n=float(r.capacity_n), mu=float(r.mu), iterations=int(r.iterations),
                    residual_n=float(r.residual_n), beam_count=int(r.beam_count)))
    cam = res.products[GLOBAL].get("camera")
    if cam is not None:
        for ns, png in zip(cam.stamp_ns, cam.png):
            add(ns, 1000, "/camera/image_compressed", None, T["sensor_msgs/msg/CompressedImage"](
                header=M.header(ns, "camera_optical"), format="png",
                data=np.frombuffer(png, dtype=np.uint8).copy()))
    floor = scene_floor(sc)
    first_ns = min((e[0] for e in entries), default=0)
    add(first_ns, -1, "/floor/condition", None,
        build_floor_condition(rosbags_floor_types(), floor, first_ns))
    entries.sort(key=lambda e: (e[0], e[1]))
    with BagWriter(path, custom_data=floor.custom_data()) as w:
        for ns, _o, name, msgtype, msg in entries:
            w.write(name, msgtype, ns, msg)
        return w.count

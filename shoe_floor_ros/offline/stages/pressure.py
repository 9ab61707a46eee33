"""Offline twin of ``pressure_estimator``: the same :class:`FootPressure` core per foot.

Consumes ``/<foot>/psecr/readings``, ``ft/total_wrench``, ``ft/forefoot/wrench``,
``ft/hindfoot/wrench`` and ``contact/contour`` (when a vision stage or the bag provides it) and
emits ``/<foot>/pressure/field`` as a rosbags ``PressureField`` message (the same message the live
node publishes, so the slip stage reads it with :func:`shoe_floor_ros.msgconv.pressure.field_from_msg`).
Writes ``pressure_<foot>.csv`` (one row per field: stamp, validity, flags, force, COP, fitted
longitudinal parameters, contour source). Parameters: the ``/<foot>/pressure_estimator`` entry of
the params file.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import Any

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.pressure.estimator import PressureEstimate
from shoe_floor_ros.core.pressure.stream import FootPressure, PressureStreamConfig, Wrench3
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.pressure import (
    build_pressure_field,
    polygon_from_contour,
    psecr_from_msg,
    rosbags_pressure_types,
)
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns, wrench_torque
from shoe_floor_ros.offline.pipeline import Envelope, Stage

CSV_COLUMNS = ("t_s", "valid", "flags", "contour_source", "total_force_n", "cop_x_m", "cop_y_m",
               "measured_cop_x_m", "contact_length_m", "heel_scale_n", "toe_scale_n", "heel_mu",
               "toe_mu", "sigma", "used_units", "dropped_units", "underdetermined_sections")
WRENCH = {"ft/total_wrench": "total", "ft/forefoot/wrench": "fore", "ft/hindfoot/wrench": "hind"}


def stream_config(params: dict[str, dict[str, Any]], foot: str) -> PressureStreamConfig:
    return config_from_dict(PressureStreamConfig, node_params(params, f"/{foot}/pressure_estimator"))


class PressureStage(Stage):
    name = "pressure"

    def __init__(self, foot: str, cfg: PressureStreamConfig) -> None:
        super().__init__()
        self.foot = foot
        self.core = FootPressure(cfg)
        self._warm = False
        self.types = rosbags_pressure_types()
        self.frame = f"{foot}_contact"
        self.out_topic = f"/{foot}/pressure/field"
        self.inputs = tuple(f"/{foot}/{t}" for t in
                            ("psecr/readings", *WRENCH, "contact/contour"))
        self.outputs = (self.out_topic,)
        self.rows: list[list[Any]] = []
        self.malformed = 0
        self.compute_s = 0.0

    def on_message(self, env: Envelope) -> None:
        rel = env.topic.split("/", 2)[2]
        msg = env.payload
        if not self._warm:                 # load the numba kernels outside the timed part
            self.core.estimator.warm_up()
            self._warm = True
        t0 = time.perf_counter()
        try:
            if rel == "psecr/readings":
                results = self.core.add_psecr(stamp_to_ns(msg.header.stamp), psecr_from_msg(msg))
            elif rel == "contact/contour":
                results = self.core.add_contour(stamp_to_ns(msg.header.stamp),
                                                polygon_from_contour(msg))
            else:
                _, _, fz = wrench_force(msg)
                mx, my, _ = wrench_torque(msg)
                results = self.core.add_wrench(WRENCH[rel], wrench_stamp_ns(msg),
                                               Wrench3(fz, mx, my))
        except (AttributeError, TypeError, ValueError, KeyError):
            self.malformed += 1
            return
        self.compute_s += time.perf_counter() - t0
        for stamp, est in results:
            self.rows.append(self._row(stamp, est))
            self.emit(self.out_topic, env.log_time_ns,
                      build_pressure_field(self.types, est, stamp, self.frame))

    @staticmethod
    def _row(stamp: int, e: PressureEstimate) -> list[Any]:
        p = e.params
        return [f"{stamp / 1e9:.6f}", int(e.valid), e.flags, e.contour_source,
                f"{e.total_force_n:.6f}", f"{e.cop_x_m:.6f}", f"{e.cop_y_m:.6f}",
                f"{e.measured_cop_x_m:.6f}", f"{e.contact_length_m:.6f}", f"{p.heel_scale_n:.4f}",
                f"{p.toe_scale_n:.4f}", f"{p.heel_mu:.6f}", f"{p.toe_mu:.6f}",
                f"{p.heel_sigma:.6f}", e.used_units, e.dropped_units, e.underdetermined_sections]

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None and self.rows:
            with open(out_dir / f"pressure_{self.foot}.csv", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(CSV_COLUMNS)
                w.writerows(self.rows)
        c = self.core.counters()
        n = len(self.rows)
        if not n and not self.malformed:
            return {}
        return {**c, "fields": n, "malformed": self.malformed,
                "valid": sum(1 for r in self.rows if r[1]),
                "ms_per_frame": round(1e3 * self.compute_s / max(n, 1), 4)}


def build(params: dict[str, dict[str, Any]], feet: list[str] | tuple[str, ...]) -> list[Stage]:
    stages: list[Stage] = []
    for foot in feet:
        st = PressureStage(foot, stream_config(params, foot))
        st.name = f"pressure_{foot}"
        stages.append(st)
    return stages

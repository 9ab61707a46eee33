"""Offline twin of ``pressure_estimator``: :class:`~shoe_floor_ros.processors.pressure.PressureProcessor`
per foot through the generic :class:`~shoe_floor_ros.offline.processor_stage.ProcessorStage`.

Consumes ``/<foot>/psecr/readings``, ``ft/total_wrench``, ``ft/forefoot/wrench``,
``ft/hindfoot/wrench`` and ``contact/contour`` (when a vision stage or the bag provides it) and
emits ``/<foot>/pressure/field`` (to the slip stage as the field itself, no message in between).
Writes ``pressure_<foot>.csv`` (one row per field: stamp, validity, flags, force, COP, fitted
longitudinal parameters, contour source). Parameters: the ``/<foot>/pressure_estimator`` entry
of the params file.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.interfaces import Stamped
from shoe_floor_ros.core.pressure.estimator import PressureEstimate
from shoe_floor_ros.core.pressure.stream import PressureStreamConfig
from shoe_floor_ros.offline.pipeline import Stage
from shoe_floor_ros.offline.processor_stage import ProcessorStage
from shoe_floor_ros.processors.pressure import PressureProcessor

CSV_COLUMNS = ("t_s", "valid", "flags", "contour_source", "total_force_n", "cop_x_m", "cop_y_m",
               "measured_cop_x_m", "contact_length_m", "heel_scale_n", "toe_scale_n", "heel_mu",
               "toe_mu", "sigma", "used_units", "dropped_units", "underdetermined_sections")


def stream_config(params: dict[str, dict[str, Any]], foot: str) -> PressureStreamConfig:
    return config_from_dict(PressureStreamConfig, node_params(params, f"/{foot}/pressure_estimator"))


class PressureStage(ProcessorStage):
    proc: PressureProcessor

    def __init__(self, foot: str, cfg: PressureStreamConfig) -> None:
        super().__init__(PressureProcessor(cfg, foot, live=False))
        #: per field the CSV's numbers, formatted when written (``_row``)
        self.rows: list[tuple[Any, ...]] = []

    def record(self, topic: str, out: Stamped[PressureEstimate]) -> None:
        e = out.value
        p = e.params
        self.rows.append((out.stamp_ns, e.valid, e.flags, e.contour_source, e.total_force_n,
                          e.cop_x_m, e.cop_y_m, e.measured_cop_x_m, e.contact_length_m,
                          p.heel_scale_n, p.toe_scale_n, p.heel_mu, p.toe_mu, p.heel_sigma,
                          e.used_units, e.dropped_units, e.underdetermined_sections))

    @staticmethod
    def _row(r: tuple[Any, ...]) -> list[Any]:
        """One kept row as written (``CSV_COLUMNS``)."""
        (stamp, valid, flags, src, total, cop_x, cop_y, mcop_x, length, s_h, s_t, mu_h, mu_t,
         sig, used, dropped, under) = r
        return [f"{stamp / 1e9:.6f}", int(valid), flags, src, f"{total:.6f}", f"{cop_x:.6f}",
                f"{cop_y:.6f}", f"{mcop_x:.6f}", f"{length:.6f}", f"{s_h:.4f}", f"{s_t:.4f}",
                f"{mu_h:.6f}", f"{mu_t:.6f}", f"{sig:.6f}", used, dropped, under]

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None and self.rows:
            with open(out_dir / f"pressure_{self.foot}.csv", "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(CSV_COLUMNS)
                w.writerows(self._row(r) for r in self.rows)
        p = self.proc
        n = len(self.rows)
        if not n and not p.malformed.count:
            return {}
        return {**p.core.counters(), "fields": n, "malformed": p.malformed.count,
                "valid": p.valid_fields,
                "ms_per_frame": round(1e3 * p.compute_s / max(n, 1), 4)}


def build(params: dict[str, dict[str, Any]], feet: list[str] | tuple[str, ...]) -> list[Stage]:
    return [PressureStage(foot, stream_config(params, foot)) for foot in feet]

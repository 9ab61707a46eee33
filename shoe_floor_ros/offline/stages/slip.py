"""Offline twin of ``slip_predictor``: :class:`~shoe_floor_ros.processors.slip.SlipProcessor`
per foot through the generic :class:`~shoe_floor_ros.offline.processor_stage.ProcessorStage`.

Consumes ``/<foot>/pressure/field`` (from the pressure stage as a field, or a bag message),
``/<foot>/ft/total_wrench`` and, when present, ``/<foot>/contact/dots``. Emits
``/<foot>/friction/field`` and ``/<foot>/slip/alerts`` (alert header.stamp = trigger stamp
offline). Writes ``friction_<foot>.csv``: one row per solved frame (``FRAME_COLUMNS``).
(``alerts.csv``, every emitter's alerts, is written by :mod:`shoe_floor_ros.offline.stages.alerts`
from the ``slip/alerts`` this stage emits: the predictor's decision, ``source`` model / rcof /
vision, and the fused wrench detector's, ``source`` fused. The fused detector runs over the
whole record in one compiled pass, :mod:`shoe_floor_ros.core.friction.fused_batch`; its alerts
go out at ``finish``, each with the log time of the sample that decided it.)

Parameters: the ``/<foot>/slip_predictor`` entry of the params file; the recording's floor
changes from their stamps on (:mod:`shoe_floor_ros.offline.floor`).
"""

from __future__ import annotations

import csv
from array import array
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.friction.alerts import Alert
from shoe_floor_ros.core.friction.floors import FloorCondition
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.offline.floor import changes_for
from shoe_floor_ros.offline.pipeline import Stage
from shoe_floor_ros.offline.processor_stage import ProcessorStage
from shoe_floor_ros.processors.slip import ALERTS, FrictionFrame, SlipProcessor

FRAME_COLUMNS = ("stamp_s", "beam_count", "slip_fraction", "global_slip", "mu", "demand_n",
                 "capacity_n", "iterations", "residual_n", "converged", "max_deflection_m",
                 "solve_ms")
FRAME_FORMATS = ("{:.6f}", "{}", "{:.4f}", "{}", "{:.4g}", "{:.4f}", "{:.4f}", "{}", "{:.3e}", "{}",
                 "{:.4e}", "{:.3f}")


def predictor_config(params: dict[str, dict[str, Any]], foot: str) -> SlipPredictorConfig:
    cfg = config_from_dict(SlipPredictorConfig, node_params(params, f"/{foot}/slip_predictor"))
    cfg.foot = cfg.foot or foot
    return cfg


class SlipStage(ProcessorStage):
    proc: SlipProcessor

    def __init__(self, foot: str, cfg: SlipPredictorConfig,
                 floor_changes: list[tuple[int, FloorCondition]] | None = None) -> None:
        super().__init__(SlipProcessor(cfg, foot, live=False, fused_record=True),
                         floor_changes=floor_changes)
        self.alerts: list[Alert] = []
        self._wrench_ns, self._wrench_log_ns = array("q"), array("q")   # stamp, log time
        self.frames: list[tuple[Any, ...]] = []

    @property
    def core(self) -> Any:
        return self.proc.core

    @property
    def compute_s(self) -> float:
        return self.proc.compute_s

    def consume(self, topic: str, value: Any, log_ns: int) -> None:
        if topic == "ft/total_wrench" and self.proc.fused is not None:
            self._wrench_ns.append(value.stamp_ns)
            self._wrench_log_ns.append(log_ns)
        super().consume(topic, value, log_ns)

    def _emit_fused(self) -> None:
        """The fused detector's alerts of the record, each at the log time of the sample that
        decided it (where the live node publishes it)."""
        outs = self.proc.flush()
        stamps = np.frombuffer(self._wrench_ns, dtype=np.int64)
        order = np.argsort(stamps, kind="stable")
        sorted_ns = stamps[order]
        ks = np.searchsorted(sorted_ns, np.array([a.decided_ns for _, a in outs], dtype=np.int64))
        for (t, a), k in zip(outs, ks.tolist(), strict=True):
            found = k < len(stamps) and sorted_ns[k] == a.decided_ns
            self.record(t, a)
            self._emit_one(t, a, self._wrench_log_ns[order[k]] if found else a.decided_ns)
        self._wrench_ns, self._wrench_log_ns = array("q"), array("q")

    def record(self, topic: str, out: Any) -> None:
        if topic == ALERTS:
            self.alerts.append(out)
            return
        f: FrictionFrame = out
        r = f.result
        if r is not None:   # numbers now, formatted when written (finish)
            self.frames.append((f.stamp_ns / 1e9, r.beam_count, r.slip_fraction,
                                int(r.global_slip), r.mu, r.demand_n, r.capacity_n, r.iterations,
                                r.residual_n, int(r.converged), r.max_deflection_m(),
                                1e3 * f.solve_s))

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        self._emit_fused()
        if out_dir is not None:
            with (out_dir / f"friction_{self.foot}.csv").open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(FRAME_COLUMNS)
                w.writerows([f.format(v) for f, v in zip(FRAME_FORMATS, row, strict=True)]
                            for row in self.frames)
        c = self.proc.core.counters
        return {"frames": len(self.frames), "alerts": len(self.alerts), "bad_input": c.bad_input,
                "unconverged": c.unconverged, "malformed": self.proc.malformed.count,
                "ms_per_frame": round(1e3 * self.proc.compute_s / max(self.proc.frames, 1), 3),
                "solve_ms_mean": round(1e3 * self.proc.solve_s / max(self.proc.frames, 1), 3)}


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    return [SlipStage(foot, predictor_config(params, foot), changes_for(params, "slip_predictor", foot))
            for foot in feet]

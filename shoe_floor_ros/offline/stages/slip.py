"""Offline twin of ``slip_predictor``: :class:`~shoe_floor_ros.processors.slip.SlipProcessor`
per foot through the generic :class:`~shoe_floor_ros.offline.processor_stage.ProcessorStage`.

Consumes ``/<foot>/pressure/field`` (from the pressure stage as a field, or a bag message),
``/<foot>/ft/total_wrench`` and, when present, ``/<foot>/contact/dots``. Emits
``/<foot>/friction/field`` and ``/<foot>/slip/alerts`` (alert header.stamp = trigger stamp
offline). Writes:

- ``alerts.csv``: every slip alert of every foot, in order (``ALERT_COLUMNS``; ``stamp_s`` = the
  triggering sample's stamp, ``type`` in partial_slip / onset / termination, ``source`` model /
  rcof / vision for the predictor's decision, ``fused`` for the fused wrench detector's);
- ``friction_<foot>.csv``: one row per solved frame (``FRAME_COLUMNS``).

Parameters: the ``/<foot>/slip_predictor`` entry of the params file.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.friction.alerts import SOURCE_NAMES, Alert
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.offline.pipeline import Envelope, Stage
from shoe_floor_ros.offline.processor_stage import ProcessorStage
from shoe_floor_ros.processors.slip import ALERTS, FrictionFrame, SlipProcessor

ALERT_COLUMNS = ("stamp_s", "type", "source", "foot", "evidence", "rcof", "rcof_valid",
                 "available_cof", "slip_fraction", "confidence", "sequence")
FRAME_COLUMNS = ("stamp_s", "beam_count", "slip_fraction", "global_slip", "mu", "demand_n",
                 "capacity_n", "iterations", "residual_n", "converged", "max_deflection_m",
                 "solve_ms")


def predictor_config(params: dict[str, dict[str, Any]], foot: str) -> SlipPredictorConfig:
    cfg = config_from_dict(SlipPredictorConfig, node_params(params, f"/{foot}/slip_predictor"))
    cfg.foot = cfg.foot or foot
    return cfg


def _evidence_names(mask: int) -> str:
    return "+".join(n for b, n in sorted(SOURCE_NAMES.items()) if mask & b)


def alert_record(a: Alert) -> dict[str, Any]:
    """One slip alert as a row of ``ALERT_COLUMNS`` (typed; ``stamp_s`` = trigger stamp, µs)."""
    return {"stamp_s": round(a.stamp_ns / 1e9, 6), "type": a.type, "source": a.source_name, "foot": a.foot,
            "evidence": _evidence_names(a.evidence_mask), "rcof": a.rcof,
            "rcof_valid": int(a.rcof_valid), "available_cof": a.available_cof,
            "slip_fraction": a.slip_fraction, "confidence": a.confidence, "sequence": a.sequence}


ALERT_FORMATS = ("{:.6f}", "{}", "{}", "{}", "{}", "{:.4f}", "{}", "{:.4g}", "{:.4f}", "{:.3f}",
                 "{}")


class SlipStage(ProcessorStage):
    proc: SlipProcessor

    def __init__(self, foot: str, cfg: SlipPredictorConfig) -> None:
        super().__init__(SlipProcessor(cfg, foot, live=False))
        self.alerts: list[Alert] = []
        self.frames: list[list[Any]] = []

    @property
    def core(self) -> Any:
        return self.proc.core

    @property
    def compute_s(self) -> float:
        return self.proc.compute_s

    def record(self, topic: str, out: Any) -> None:
        if topic == ALERTS:
            self.alerts.append(out)
            return
        f: FrictionFrame = out
        r = f.result
        if r is not None:
            self.frames.append([f"{f.stamp_ns / 1e9:.6f}", r.beam_count, f"{r.slip_fraction:.4f}",
                                int(r.global_slip), f"{r.mu:.4g}", f"{r.demand_n:.4f}",
                                f"{r.capacity_n:.4f}", r.iterations, f"{r.residual_n:.3e}",
                                int(r.converged), f"{r.max_deflection_m():.4e}",
                                f"{1e3 * f.solve_s:.3f}"])

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None:
            with (out_dir / f"friction_{self.foot}.csv").open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(FRAME_COLUMNS)
                w.writerows(self.frames)
        c = self.proc.core.counters
        return {"frames": len(self.frames), "alerts": len(self.alerts), "bad_input": c.bad_input,
                "unconverged": c.unconverged, "malformed": self.proc.malformed.count,
                "ms_per_frame": round(1e3 * self.proc.compute_s / max(len(self.frames), 1), 3)}


class AlertsCsv(Stage):
    """Collects the slip stages' alerts of all feet into one ``alerts.csv``."""

    name = "slip_alerts"

    def __init__(self, stages: list[SlipStage]) -> None:
        super().__init__()
        self.stages = stages

    def on_message(self, env: Envelope) -> None:  # pragma: no cover - consumes nothing
        pass

    def all_alerts(self) -> list[Alert]:
        return sorted((a for st in self.stages for a in st.alerts),
                      key=lambda a: (a.stamp_ns, a.foot, a.sequence))

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        alerts = self.all_alerts()
        if out_dir is not None:
            with (out_dir / "alerts.csv").open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(ALERT_COLUMNS)
                for a in alerts:
                    w.writerow([f.format(v) for f, v in
                                zip(ALERT_FORMATS, alert_record(a).values(), strict=True)])
        counts: dict[str, int] = {}
        for a in alerts:
            counts[f"{a.foot}_{a.type}"] = counts.get(f"{a.foot}_{a.type}", 0) + 1
        return counts


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    stages = [SlipStage(foot, predictor_config(params, foot)) for foot in feet]
    return [*stages, AlertsCsv(stages)]

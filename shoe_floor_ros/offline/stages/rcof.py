"""Offline twin of ``rcof_monitor``: :class:`~shoe_floor_ros.processors.rcof.RcofProcessor` per
foot through the generic :class:`~shoe_floor_ros.offline.processor_stage.ProcessorStage`
(emitting ``/<foot>/rcof/state``, ``gait/events``, ``gait/steps``, ``rcof/alerts`` for later
stages), then at the end the vectorised analysis of the whole record (exact stance %, optional
zero-lag filter).

Files written into the output directory:

- ``steps.csv``: one row per step and foot from the offline analysis (columns: ``STEP_COLUMNS``);
- ``steps_online.csv``: the same from the streaming monitor (what the live node publishes);
- ``rcof_<foot>.csv``: per sample (``SAMPLE_COLUMNS``), offline and online values side by side.

After a recorded floor change (:mod:`shoe_floor_ros.offline.floor`) each step carries the COF of
the floor at its heel strike, in both step files.

Times in the CSVs are header stamps in seconds (for imported recordings: the recording's own time
base, see ``shoe_floor_ros.gaitdata.importer``).
"""

from __future__ import annotations

import csv
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.friction.floors import FloorCondition
from shoe_floor_ros.core.interfaces import Stamped, StampedWrench
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig, RcofSample
from shoe_floor_ros.core.rcof.offline import RecordAnalysis, analyze_record
from shoe_floor_ros.core.rcof.steps import StepSummaryData
from shoe_floor_ros.offline.floor import changes_for
from shoe_floor_ros.offline.pipeline import Envelope, Stage
from shoe_floor_ros.offline.processor_stage import ProcessorStage
from shoe_floor_ros.processors.rcof import STATE, STEPS, RcofProcessor

STEP_COLUMNS = ("foot", "step_index", "heel_strike_s", "toe_off_s", "stance_duration_s",
                "peak_rcof_weight_acceptance", "peak_rcof_weight_acceptance_time_s",
                "peak_rcof_weight_acceptance_percent", "peak_rcof_stance", "peak_rcof_stance_time_s",
                "peak_rcof_stance_percent", "peak_normal_force_n", "available_cof", "margin",
                "slip_probability", "partial")
SAMPLE_COLUMNS = ("t_s", "fx_n", "fy_n", "fz_n", "rcof", "valid", "in_stance", "stance_percent",
                  "rcof_online", "valid_online", "stance_percent_online")


def monitor_config(params: dict[str, dict[str, Any]], foot: str) -> RcofMonitorConfig:
    """The ``/<foot>/rcof_monitor`` parameters of a params file as a core config."""
    return config_from_dict(RcofMonitorConfig, node_params(params, f"/{foot}/rcof_monitor"))


def step_record(foot: str, s: StepSummaryData) -> dict[str, Any]:
    """One step as a row of ``STEP_COLUMNS`` (typed; times = absolute stamps in seconds)."""
    return {"foot": foot, "step_index": s.step_index,
            "heel_strike_s": s.heel_strike_ns / 1e9,
            "toe_off_s": s.toe_off_ns / 1e9,
            "stance_duration_s": s.stance_duration_s,
            "peak_rcof_weight_acceptance": s.peak_rcof_weight_acceptance,
            "peak_rcof_weight_acceptance_time_s": s.peak_rcof_weight_acceptance_time_s,
            "peak_rcof_weight_acceptance_percent": s.peak_rcof_weight_acceptance_percent,
            "peak_rcof_stance": s.peak_rcof_stance, "peak_rcof_stance_time_s": s.peak_rcof_stance_time_s,
            "peak_rcof_stance_percent": s.peak_rcof_stance_percent,
            "peak_normal_force_n": s.peak_normal_force_n, "available_cof": s.available_cof,
            "margin": s.margin, "slip_probability": s.slip_probability, "partial": int(s.partial)}


STEP_FORMATS = ("{}", "{}", "{:.6f}", "{:.6f}", "{:.6f}", "{:.6f}", "{:.6f}", "{:.3f}", "{:.6f}",
                "{:.6f}", "{:.3f}", "{:.3f}", "{:.4f}", "{:.6f}", "{:.6g}", "{}")


def step_row(foot: str, s: StepSummaryData) -> list[str]:
    """:func:`step_record` formatted for ``steps.csv``."""
    return [f.format(v) for f, v in zip(STEP_FORMATS, step_record(foot, s).values(),
                                        strict=True)]


class RcofFootStage(ProcessorStage):
    """One foot: the streaming processor, plus every decoded sample kept for the record analysis."""

    proc: RcofProcessor

    def __init__(self, foot: str, cfg: RcofMonitorConfig,
                 floor_changes: list[tuple[int, FloorCondition]] | None = None) -> None:
        super().__init__(RcofProcessor(cfg, foot, live=False), floor_changes=floor_changes)
        self.cfg = cfg
        #: the COF before any recorded floor change; (first sample stamp, available COF) of each
        #: segment after one
        self.initial_cof = cfg.available_cof
        self.cof_segments: list[tuple[int, float]] = []
        self.stamps: list[int] = []
        self.forces: list[tuple[float, float, float]] = []
        self.online: list[tuple[float, bool, float]] = []
        self.online_steps: list[StepSummaryData] = []
        self.record_analysis: RecordAnalysis | None = None

    def consume(self, topic: str, value: Any, log_ns: int) -> None:
        w: StampedWrench = value
        if len(self.floors_applied) > len(self.cof_segments):    # a floor change since the last
            self.cof_segments.append((w.stamp_ns, self.cfg.available_cof))
        self.stamps.append(w.stamp_ns)
        self.forces.append((w.fx_n, w.fy_n, w.fz_n))
        super().consume(topic, value, log_ns)

    def record(self, topic: str, out: Any) -> None:
        if topic == STATE:
            s: RcofSample = out.value
            self.online.append((s.rcof, s.valid, s.stance_percent))
        elif topic == STEPS:
            self.online_steps.append(out)

    def samples(self) -> dict[str, np.ndarray] | None:
        """The record analysis per sample (the columns of ``rcof_<foot>.csv`` the report plots;
        ``t_s`` = absolute stamp in seconds), or None before :meth:`finish` / without samples."""
        rec = self.record_analysis
        if rec is None:
            return None
        return {"t_s": rec.stamp_ns / 1e9, "fx_n": rec.fx_n,
                "fy_n": rec.fy_n, "fz_n": rec.fz_n, "rcof": rec.rcof,
                "valid": rec.valid.astype(float), "in_stance": rec.in_stance.astype(float),
                "stance_percent": rec.stance_percent}

    def steps(self) -> list[dict[str, Any]]:
        """The record analysis's steps as :func:`step_record` rows."""
        rec = self.record_analysis
        return [] if rec is None else [step_record(self.foot, s) for s in rec.steps]

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        self.flush(self.stamps[-1] if self.stamps else 0)
        if self.stamps:
            st = np.array(self.stamps, dtype=np.int64)
            f = np.array(self.forces, dtype=np.float64)
            self.record_analysis = analyze_record(st, f[:, 0], f[:, 1], f[:, 2], self.cfg, "offline")
            if self.cof_segments:
                self.record_analysis = self._steps_per_floor(st, f)
        return {}          # reported by RcofSummary, in one entry for all feet

    def _steps_per_floor(self, st: np.ndarray, f: np.ndarray) -> RecordAnalysis:
        """After floor changes: each step summarised with the COF of the floor at its heel strike
        (the streaming monitor's rule: a change applies from the next stance); the stances and
        samples do not depend on the COF."""
        rec = self.record_analysis
        assert rec is not None
        cofs = [(np.iinfo(np.int64).min, self.initial_cof), *self.cof_segments]
        by_cof = {c: analyze_record(st, f[:, 0], f[:, 1], f[:, 2],
                                    dataclasses.replace(self.cfg, available_cof=c), "offline")
                  for _, c in cofs}
        same = {c: {s.step_index: s for s in a.steps} for c, a in by_cof.items()}
        steps = [same[[c for from_ns, c in cofs if from_ns <= s.heel_strike_ns][-1]].get(
                     s.step_index, s) for s in rec.steps]
        return dataclasses.replace(rec, steps=steps)


class RcofSummary(Stage):
    """After the per-foot stages: ``steps.csv``, ``steps_online.csv``, ``rcof_<foot>.csv`` and
    the ``rcof`` summary (per foot: samples, steps, monitor counts, sample rate)."""

    name = "rcof"

    def __init__(self, feet: list[RcofFootStage]) -> None:
        super().__init__()
        self.feet = feet

    def on_message(self, env: Envelope) -> None:  # pragma: no cover - consumes nothing
        pass

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        summary: dict[str, Any] = {"malformed": sum(ft.proc.malformed.count for ft in self.feet)}
        rows: list[list[Any]] = []
        online_rows: list[list[Any]] = []
        for ft in self.feet:
            rec = ft.record_analysis
            if rec is None:
                continue
            rows += [step_row(ft.foot, s) for s in rec.steps]
            online_rows += [step_row(ft.foot, s) for s in ft.online_steps]
            summary[ft.foot] = {"samples": len(ft.stamps), "steps": len(rec.steps),
                                "steps_online": len(ft.online_steps), **ft.proc.monitor.counts,
                                "sample_rate_hz": round(rec.sample_rate_hz, 3)}
            if out_dir is not None:
                _write_samples(out_dir / f"rcof_{ft.foot}.csv", rec, ft.online)
        if out_dir is not None:
            for name, rr in (("steps.csv", rows), ("steps_online.csv", online_rows)):
                with (out_dir / name).open("w", newline="") as fh:
                    w = csv.writer(fh)
                    w.writerow(STEP_COLUMNS)
                    w.writerows(rr)
        return summary


def _write_samples(path: Path, rec: RecordAnalysis, online: list[tuple[float, bool, float]]) -> None:
    n = len(rec.stamp_ns)
    # the stream drops exactly the samples the offline analysis drops, so the rows align
    on = np.array(online, dtype=np.float64) if len(online) == n else np.zeros((n, 3))
    cols = [rec.stamp_ns / 1e9, rec.fx_n, rec.fy_n, rec.fz_n, rec.rcof, rec.valid.astype(int),
            rec.in_stance.astype(int), rec.stance_percent, on[:, 0], on[:, 1], on[:, 2]]
    fmt = ["%.6f", "%.4f", "%.4f", "%.4f", "%.6f", "%d", "%d", "%.3f", "%.6f", "%.0f", "%.3f"]
    np.savetxt(path, np.column_stack(cols), delimiter=",", fmt=fmt, header=",".join(SAMPLE_COLUMNS),
               comments="")


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    stages = [RcofFootStage(foot, monitor_config(params, foot), changes_for(params, "rcof_monitor", foot))
              for foot in feet]
    return [*stages, RcofSummary(stages)]


__all__ = ["RcofFootStage", "RcofSummary", "Stamped", "build", "monitor_config", "step_record",
           "step_row"]

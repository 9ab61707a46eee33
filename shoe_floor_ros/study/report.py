"""The study report, ``DIR/report.html`` (figures next to it, :mod:`shoe_floor_ros.report.html`).

Sections: failed trials with their errors (first, so they are not missed), the distribution of
peak RCOF per condition, slips per condition, alert scores per condition (trials with ground
truth), the per-subject table and the per-trial table. Each trial's own report is
``DIR/trials/<trial_id>/report.html``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.report import study_figures
from shoe_floor_ros.report.html import Section, write_report
from shoe_floor_ros.study.tables import PEAK

CONDITION_TABLE_COLUMNS = ("floor_name", "trials", "failed", "subjects", "full_steps", "peak_rcof_median",
                           "peak_rcof_q1", "peak_rcof_q3", "slip_onsets", "fused_onsets", "rcof_alerts")
TRIAL_TABLE_COLUMNS = ("trial_id", "status", "cached", "subject", "trial", "floor_name", "full_steps",
                       "peak_rcof_median", "peak_rcof_max", "slip_onsets", "fused_onsets", "rcof_alerts",
                       "elapsed_s")


def _available_cof(steps: Sequence[dict[str, Any]], trials: Sequence[dict[str, Any]]) -> dict[str, float]:
    """Per condition: the median available COF the analysis used (steps), else the bag's floor
    mu_static."""
    out: dict[str, float] = {}
    for cond in {t["floor_name"] for t in trials}:
        vals = [float(s["available_cof"]) for s in steps if s["floor_name"] == cond
                and isinstance(s.get("available_cof"), (int, float))]
        if not vals:
            vals = [float(t["floor_mu_static"]) for t in trials if t["floor_name"] == cond
                    and _is_number(t.get("floor_mu_static"))]
        if vals:
            out[cond] = float(np.median(vals))
    return out


def _shown(rows: Sequence[dict[str, Any]], columns: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Rows for an HTML table: the chosen columns, an absent value as an empty cell."""
    return [{c: ("" if r.get(c) is None else r.get(c)) for c in (columns or list(r))} for r in rows]


def _is_number(v: Any) -> bool:
    try:
        float(v)
    except (TypeError, ValueError):
        return False
    return True


def write_study_report(out_dir: Path, trials: Sequence[dict[str, Any]], steps: Sequence[dict[str, Any]],
                       conditions: Sequence[dict[str, Any]], scores: Sequence[dict[str, Any]],
                       subjects: Sequence[dict[str, Any]]) -> Path:
    failed = [t for t in trials if t["status"] != "ok"]
    ok = len(trials) - len(failed)
    sections: list[Section] = []
    if failed:
        sections.append(Section("Failed trials", "These inputs could not be analysed; every other "
                                "trial was.", tables=[("failed trials", [
                                    {"trial_id": t["trial_id"], "input": t["input"], "error": t["error"]}
                                    for t in failed])]))
    peaks: dict[str, dict[str, list[float]]] = {}
    for s in steps:
        v = s.get(PEAK)
        if not s.get("partial") and isinstance(v, (int, float)) and np.isfinite(v):
            peaks.setdefault(s["floor_name"], {}).setdefault(s["subject"], []).append(float(v))
    if peaks:
        fig = study_figures.peak_rcof_by_condition(out_dir / "peak_rcof_by_condition.png",
                                                   dict(sorted(peaks.items())),
                                                   _available_cof(steps, trials))
        sections.append(Section("Peak RCOF per condition",
                                "Peak RCOF of weight acceptance of every full step (partial steps at "
                                "a recording's edges excluded), per floor condition.", [fig],
                                [("per condition (all columns: conditions.csv)",
                                  _shown(conditions, CONDITION_TABLE_COLUMNS))]))
    if conditions:
        sections.append(Section("Slips per condition",
                                "Slip onsets of the slip predictor and of the fused wrench detector "
                                "(alerts.csv of each trial) and threshold alerts of the RCOF "
                                "monitor, per 100 full steps.",
                                [study_figures.slips_by_condition(out_dir / "slips_by_condition.png",
                                                                  conditions)]))
    if scores:
        sections.append(Section("Alert scores per condition",
                                "Trials with ground truth (simulated bags): true slip episodes "
                                "detected / missed and false onsets, per alert emitter (scoring "
                                "rules: docs/study.md, shoe_floor_ros/report/scoring.py).",
                                [study_figures.alert_scores_by_condition(
                                    out_dir / "alert_scores_by_condition.png", scores)],
                                [("alert scores", _shown(scores))]))
    sections.append(Section("Subjects", tables=[("per subject and condition", _shown(subjects))]))
    trial_table = _shown(trials, TRIAL_TABLE_COLUMNS)
    sections.append(Section("Trials", "Each trial's own report: trials/<trial_id>/report.html.",
                            tables=[("trials (all columns: trials.csv)", trial_table)]))
    intro = (f"{len(trials)} trials: {ok} analysed, {len(failed)} failed. Tables: trials.csv, "
             "steps.csv, conditions.csv, subjects.csv, alert_scores.csv (and .parquet of each).")
    return write_report(out_dir / "report.html", "shoe_floor_ros study", intro, sections)

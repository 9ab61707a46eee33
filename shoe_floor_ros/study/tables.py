"""The study's tables: one row per trial, one per step, one per condition (CSV and Parquet).

Grouping keys come from the bag's ``metadata.yaml`` ``custom_data`` (``subject``, ``trial``,
``floor_name``, ``floor_mu_static``, ``floor_mu_kinetic``, written by ``record --trial/--subject``
and the floor tools). Absent keys fall back: ``trial`` = the trial id (the bag's or file's name),
``subject`` = ``unknown``, ``floor_name`` = the floor the trial was analysed with (``--floor``),
else ``unknown``. ``floor_mu_*`` = the COF the analysis used (``--floor`` over the bag's).
The *condition* of a trial is its ``floor_name``.

Slip onsets, partial slips, terminations: the slip predictor's alerts (``alerts.csv``);
``fused_onsets``: the fused wrench detector's onsets (same file, source ``fused``); ``rcof_alerts``:
the RCOF monitor's threshold alerts.

Peak RCOF of a step = ``peak_rcof_weight_acceptance`` (WEAR: the weight-acceptance peak is
the friction demand that predicts slips), full steps only (``partial`` = 0: a step cut by the
recording's start or end has no trustworthy peak).
"""

from __future__ import annotations

import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.report.scoring import emitter_of
from shoe_floor_ros.study.run import Outcome

GROUP_KEYS = ("subject", "trial", "floor_name", "floor_mu_static", "floor_mu_kinetic")
TRIAL_COLUMNS = ("trial_id", "input", "kind", "status", "error", "cached", "subject", "trial",
                 "floor_name", "floor_mu_static", "floor_mu_kinetic", "messages", "steps",
                 "full_steps", "peak_rcof_median", "peak_rcof_max", "slip_onsets", "partial_slips",
                 "slip_terminations", "fused_onsets", "rcof_alerts", "true_episodes", "detected", "missed",
                 "false_onsets", "elapsed_s")
CONDITION_COLUMNS = ("floor_name", "trials", "failed", "subjects", "full_steps", "peak_rcof_median",
                     "peak_rcof_q1", "peak_rcof_q3", "peak_rcof_max", "slip_onsets",
                     "slip_onsets_per_100_steps", "fused_onsets", "fused_onsets_per_100_steps",
                     "rcof_alerts", "rcof_alerts_per_100_steps")
PEAK = "peak_rcof_weight_acceptance"


def groups(o: Outcome, floor: str | None) -> dict[str, str]:
    res = o.result or {}
    cd = res.get("custom_data") or {}
    used = res.get("floor") or {}
    return {"subject": cd.get("subject") or "unknown", "trial": cd.get("trial") or o.trial.trial_id,
            "floor_name": cd.get("floor_name") or used.get("name") or floor or "unknown",
            "floor_mu_static": str(used.get("mu_static", cd.get("floor_mu_static", ""))),
            "floor_mu_kinetic": str(used.get("mu_kinetic", cd.get("floor_mu_kinetic", "")))}


def _peaks(steps: Sequence[dict[str, Any]]) -> list[float]:
    return [float(s[PEAK]) for s in steps if not s.get("partial") and _finite(s.get(PEAK))]


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and math.isfinite(v)


def _scores(res: dict[str, Any], emitter: str = "slip_predictor") -> dict[str, int]:
    rows = [r for r in res.get("alert_scores", []) if r.get("emitter") == emitter]
    return {k: int(sum(int(r.get(k) or 0) for r in rows))
            for k in ("true_episodes", "detected", "missed", "false_onsets")}


def trial_rows(outcomes: Sequence[Outcome], floor: str | None) -> list[dict[str, Any]]:
    rows = []
    for o in outcomes:
        res = o.result or {}
        steps = res.get("steps", [])
        alerts = res.get("alerts", [])
        peaks = _peaks(steps)
        scores = _scores(res) if o.status == "ok" else {}
        truth = bool(res.get("alert_scores"))
        rows.append({"trial_id": o.trial.trial_id, "input": str(o.trial.path), "kind": o.trial.kind,
                     "status": o.status, "error": o.error, "cached": o.cached, **groups(o, floor),
                     "messages": res.get("messages"), "steps": len(steps) if res else None,
                     "full_steps": len(peaks) if res else None,
                     "peak_rcof_median": float(np.median(peaks)) if peaks else None,
                     "peak_rcof_max": max(peaks) if peaks else None,
                     **{c: sum(1 for a in alerts if a.get("type") == t and emitter_of(a) == e)
                        if res else None
                        for c, t, e in (("slip_onsets", "onset", "slip_predictor"),
                                        ("partial_slips", "partial_slip", "slip_predictor"),
                                        ("slip_terminations", "termination", "slip_predictor"),
                                        ("fused_onsets", "onset", "fused"))},
                     "rcof_alerts": sum(res.get("rcof_alerts", {}).values()) if res else None,
                     **{k: (scores.get(k) if truth else None)
                        for k in ("true_episodes", "detected", "missed", "false_onsets")},
                     "elapsed_s": res.get("elapsed_s")})
    return rows


def step_rows(outcomes: Sequence[Outcome], floor: str | None) -> list[dict[str, Any]]:
    rows = []
    for o in outcomes:
        g = groups(o, floor)
        for s in (o.result or {}).get("steps", []):
            rows.append({"trial_id": o.trial.trial_id, **g, **s})
    return rows


def condition_rows(trials: Sequence[dict[str, Any]], steps: Sequence[dict[str, Any]]
                   ) -> list[dict[str, Any]]:
    out = []
    for cond in sorted({t["floor_name"] for t in trials}):
        ts = [t for t in trials if t["floor_name"] == cond]
        ok = [t for t in ts if t["status"] == "ok"]
        peaks = np.array(_peaks([s for s in steps if s["floor_name"] == cond]))
        n_full = int(sum(t["full_steps"] or 0 for t in ok))
        onsets = int(sum(t["slip_onsets"] or 0 for t in ok))
        rcof = int(sum(t["rcof_alerts"] or 0 for t in ok))
        fused = int(sum(t["fused_onsets"] or 0 for t in ok))
        q = np.percentile(peaks, [25, 50, 75]) if peaks.size else [None] * 3
        out.append({"floor_name": cond, "trials": len(ts), "failed": len(ts) - len(ok),
                    "subjects": len({t["subject"] for t in ts}), "full_steps": n_full,
                    "peak_rcof_median": _f(q[1]), "peak_rcof_q1": _f(q[0]), "peak_rcof_q3": _f(q[2]),
                    "peak_rcof_max": _f(peaks.max()) if peaks.size else None,
                    "slip_onsets": onsets,
                    "slip_onsets_per_100_steps": round(100 * onsets / n_full, 2) if n_full else None,
                    "fused_onsets": fused,
                    "fused_onsets_per_100_steps": round(100 * fused / n_full, 2) if n_full else None,
                    "rcof_alerts": rcof,
                    "rcof_alerts_per_100_steps": round(100 * rcof / n_full, 2) if n_full else None})
    return out


def score_rows(outcomes: Sequence[Outcome], floor: str | None) -> list[dict[str, Any]]:
    """Alert scores against ground truth (simulated bags) summed per condition and emitter."""
    keys = ("trials", "true_episodes", "detected", "missed", "false_onsets")
    acc: dict[tuple[str, str], dict[str, int]] = {}
    for o in outcomes:
        cond = groups(o, floor)["floor_name"]
        seen: set[tuple[str, str]] = set()
        for r in (o.result or {}).get("alert_scores", []):
            key = (cond, str(r.get("emitter")))
            d = acc.setdefault(key, dict.fromkeys(keys, 0))
            d["trials"] += key not in seen
            seen.add(key)
            for k in keys[1:]:
                d[k] += int(r.get(k) or 0)
    return [{"floor_name": c, "emitter": e, **d,
             "sensitivity": round(d["detected"] / d["true_episodes"], 3) if d["true_episodes"] else None}
            for (c, e), d in sorted(acc.items())]


def subject_rows(trials: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per subject and condition: trials, full steps, median peak RCOF of the trials, slips."""
    out = []
    for subj, cond in sorted({(t["subject"], t["floor_name"]) for t in trials}):
        ts = [t for t in trials if (t["subject"], t["floor_name"]) == (subj, cond) and t["status"] == "ok"]
        med = [t["peak_rcof_median"] for t in ts if t["peak_rcof_median"] is not None]
        out.append({"subject": subj, "floor_name": cond, "trials": len(ts),
                    "full_steps": int(sum(t["full_steps"] or 0 for t in ts)),
                    "peak_rcof_median_of_trials": float(np.median(med)) if med else None,
                    "slip_onsets": int(sum(t["slip_onsets"] or 0 for t in ts)),
                    "rcof_alerts": int(sum(t["rcof_alerts"] or 0 for t in ts))})
    return out


def _f(v: Any) -> float | None:
    return None if v is None else float(v)


# ------------------------------------------------------------------------------------------ writing
def columns_of(rows: Sequence[dict[str, Any]], first: Sequence[str] = ()) -> list[str]:
    cols = list(first)
    for r in rows:
        cols += [k for k in r if k not in cols]
    return cols


def _arrow_column(values: list[Any]) -> Any:
    import pyarrow as pa

    present = [v for v in values if v is not None and v != ""]
    if present and all(isinstance(v, bool) for v in present):
        return pa.array([None if v in (None, "") else bool(v) for v in values], pa.bool_())
    if present and all(isinstance(v, int) and not isinstance(v, bool) for v in present):
        return pa.array([None if v in (None, "") else v for v in values], pa.int64())
    if present and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in present):
        return pa.array([None if v in (None, "") else float(v) for v in values], pa.float64())
    return pa.array([None if v is None else str(v) for v in values], pa.string())


def write_table(rows: Sequence[dict[str, Any]], stem: Path, first: Sequence[str] = ()) -> list[Path]:
    """``stem.csv`` and ``stem.parquet`` (column types inferred: bool, int64, float64, string)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = columns_of(rows, first)
    csv_path, pq_path = stem.with_suffix(".csv"), stem.with_suffix(".parquet")
    with csv_path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, cols)
        w.writeheader()
        w.writerows({c: ("" if r.get(c) is None else r.get(c)) for c in cols} for r in rows)
    table = pa.table({c: _arrow_column([r.get(c) for r in rows]) for c in cols})
    pq.write_table(table, pq_path)
    return [csv_path, pq_path]

"""Figures of a study report (``shoe-floor study``): per condition (floor), the distribution of
the steps' peak RCOF, slip counts and alert scores against ground truth. Matplotlib, Agg."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.report.figures import _save, plt

SUBJECT_COLOURS = plt.get_cmap("tab10")


def peak_rcof_by_condition(path: Path, peaks: dict[str, dict[str, list[float]]],
                           available_cof: dict[str, float]) -> str:
    """Box plot of the steps' peak RCOF per condition; points per step coloured by subject;
    the condition's available COF (floor COF the analysis used) as a dashed segment."""
    conds = list(peaks)
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(conds) + 3), 4.5))
    data = [np.concatenate([np.asarray(v, float) for v in peaks[c].values()] or [np.zeros(0)])
            for c in conds]
    ax.boxplot(data, positions=range(len(conds)), widths=0.5, showfliers=False)
    subjects = sorted({s for c in conds for s in peaks[c]})
    rng = np.random.default_rng(0)
    for j, s in enumerate(subjects):
        for k, c in enumerate(conds):
            vals = peaks[c].get(s, [])
            x = k + rng.uniform(-0.18, 0.18, len(vals))
            ax.plot(x, vals, "o", ms=3.5, alpha=0.7, color=SUBJECT_COLOURS(j % 10),
                    label=s if vals and s not in ax.get_legend_handles_labels()[1] else None)
    for k, c in enumerate(conds):
        if c in available_cof:
            ax.plot([k - 0.35, k + 0.35], [available_cof[c]] * 2, "k--", lw=1.2,
                    label="available COF" if "available COF" not in ax.get_legend_handles_labels()[1]
                    else None)
    ax.set_xticks(range(len(conds)), [f"{c}\n(n = {len(d)} steps)" for c, d in zip(conds, data, strict=True)])
    ax.set_xlabel("condition (floor)")
    ax.set_ylabel("peak RCOF, weight acceptance")
    ax.set_title("peak RCOF of each full step")
    if subjects:
        ax.legend(fontsize=7, title="subject", title_fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    return _save(fig, path)


def slips_by_condition(path: Path, rows: Sequence[dict[str, Any]]) -> str:
    """Slip onsets (slip predictor, fused detector) and RCOF-monitor alerts per 100 full steps,
    per condition;
    the absolute counts above the bars."""
    conds = [r["floor_name"] for r in rows]
    fig, ax = plt.subplots(figsize=(max(5.0, 1.6 * len(conds) + 2), 3.8))
    x = np.arange(len(conds))
    series = (("slip_onsets", "slip_onsets_per_100_steps", "slip onsets (slip predictor)", "#d55e00"),
              ("fused_onsets", "fused_onsets_per_100_steps", "onsets (fused detector)", "#cc79a7"),
              ("rcof_alerts", "rcof_alerts_per_100_steps", "RCOF monitor alerts", "#0072b2"))
    for off, (key, rate, label, colour) in zip((-0.27, 0.0, 0.27), series, strict=True):
        h = [r.get(rate) or 0.0 for r in rows]
        bars = ax.bar(x + off, h, width=0.27, color=colour, label=label)
        for b, r in zip(bars, rows, strict=True):
            ax.text(b.get_x() + b.get_width() / 2, b.get_height(), str(r.get(key, 0)), ha="center",
                    va="bottom", fontsize=8)
    ax.set_xticks(x, conds)
    ax.set_ylim(bottom=0)
    ax.set_xlabel("condition (floor)")
    ax.set_ylabel("per 100 full steps")
    ax.set_title("slips per condition (count above each bar)")
    ax.legend(fontsize=8)
    return _save(fig, path)


def alert_scores_by_condition(path: Path, rows: Sequence[dict[str, Any]]) -> str:
    """Per condition and emitter, against the simulated ground truth: detected and missed true
    slip episodes (stacked) and false onsets."""
    labels = [f"{r['floor_name']}\n{r['emitter']}" for r in rows]
    fig, ax = plt.subplots(figsize=(max(5.0, 1.3 * len(rows) + 2), 4.0))
    x = np.arange(len(rows))
    det = np.array([r["detected"] for r in rows])
    mis = np.array([r["missed"] for r in rows])
    ax.bar(x - 0.2, det, width=0.4, color="#009e73", label="detected")
    ax.bar(x - 0.2, mis, width=0.4, bottom=det, color="#cccccc", label="missed")
    ax.bar(x + 0.2, [r["false_onsets"] for r in rows], width=0.4, color="#d55e00",
           label="false onsets")
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("episodes / alerts")
    ax.set_title("alert scores against ground truth (simulated trials)")
    ax.legend(fontsize=8)
    return _save(fig, path)

"""Vectorised offline analysis of a whole record: the same definitions as the streaming
:class:`~shoe_floor_ros.core.rcof.monitor.RcofMonitor` (tested equal without filtering), plus the
exact stance % and the optional zero-lag filter (SFI Sec. 4)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from shoe_floor_ros.core.rcof.filters import causal_lowpass, estimate_sample_rate_hz, zero_lag_lowpass
from shoe_floor_ros.core.rcof.gait_events import Stance, detect_stances
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.core.rcof.rcof import rcof_gated_array
from shoe_floor_ros.core.rcof.stance import exact_stance_percent
from shoe_floor_ros.core.rcof.steps import StepSummaryData


@dataclass
class RecordAnalysis:
    """Per-sample arrays (kept samples only; header stamps [ns]) and the per-step summaries."""

    stamp_ns: NDArray[np.int64]
    fx_n: NDArray[np.float64]
    fy_n: NDArray[np.float64]
    fz_n: NDArray[np.float64]
    rcof: NDArray[np.float64]
    valid: NDArray[np.bool_]
    in_stance: NDArray[np.bool_]
    stance_percent: NDArray[np.float64]
    stances: list[Stance]
    steps: list[StepSummaryData]
    counts: dict[str, int]
    sample_rate_hz: float


def analyze_record(stamp_ns: ArrayLike, fx_n: ArrayLike, fy_n: ArrayLike, fz_n: ArrayLike,
                   cfg: RcofMonitorConfig | None = None, filter_mode: str = "offline") -> RecordAnalysis:
    """Gated RCOF, stances and step summaries of a record.

    ``filter_mode``: ``"offline"`` applies ``cfg.offline_cutoff_hz`` zero-lag, ``"online"``
    ``cfg.online_cutoff_hz`` causally (one pass, no gap resets), ``"none"`` no filter.
    """
    cfg = cfg or RcofMonitorConfig()
    t = np.asarray(stamp_ns, dtype=np.int64)
    f = np.stack([np.asarray(a, dtype=np.float64) for a in (fx_n, fy_n, fz_n)], axis=1)
    finite = np.all(np.isfinite(f), axis=1)
    # time must increase: drop samples not later than every kept sample before them
    lowest = np.iinfo(np.int64).min
    tf = np.where(finite, t, lowest)
    prev_max = np.concatenate([[lowest], np.maximum.accumulate(tf)[:-1]])
    keep = finite & (t > prev_max)
    idx = np.flatnonzero(keep)
    dropped_before = np.zeros(len(idx), dtype=bool)
    if len(idx):
        dropped_before[1:] = np.diff(idx) > 1
        dropped_before[0] = idx[0] > 0
    t, f = t[idx], f[idx]
    raw = f.copy()
    fs = cfg.sample_rate_hz if cfg.sample_rate_hz > 0 else estimate_sample_rate_hz(t)
    cutoff = {"offline": cfg.offline_cutoff_hz, "online": cfg.online_cutoff_hz}.get(filter_mode, 0.0)
    if cutoff > 0 and fs > 2 * cutoff and len(t) > 1:
        f = zero_lag_lowpass(f, fs, cutoff, cfg.filter_order) if filter_mode == "offline" \
            else causal_lowpass(f, fs, cutoff, cfg.filter_order)
    sat = np.zeros(len(t), dtype=bool)
    if cfg.saturation_n > 0:
        sat = np.any(np.abs(raw) >= cfg.saturation_n, axis=1)
    rcof, valid = rcof_gated_array(f[:, 0], f[:, 1], f[:, 2], cfg.effective_gate_n)
    rcof[sat] = 0.0
    valid &= ~sat
    stances = detect_stances(t, f[:, 2], dropped_before | sat, cfg.event_config())
    in_stance = np.zeros(len(t), dtype=bool)
    pct = np.zeros(len(t))
    steps: list[StepSummaryData] = []
    for st in stances:
        a = int(np.searchsorted(t, st.heel_strike_ns, side="left"))
        b = int(np.searchsorted(t, st.toe_off_ns, side="right"))
        sl = slice(a, b)
        in_stance[sl] = True
        pct[sl] = exact_stance_percent(t[sl], st.heel_strike_ns, st.toe_off_ns)
        if st.long_enough:
            steps.append(cfg.summarise(st, t[sl], rcof[sl], valid[sl], f[sl, 2]))
    counts = {"samples": len(t), "dropped": int((~keep).sum()), "saturated": int(sat.sum()),
              "valid": int(valid.sum()), "steps": len(steps),
              "partial_steps": sum(s.partial for s in steps),
              "short_stances": sum(not s.long_enough for s in stances)}
    return RecordAnalysis(t, f[:, 0], f[:, 1], f[:, 2], rcof, valid, in_stance, pct, stances, steps,
                          counts, fs)

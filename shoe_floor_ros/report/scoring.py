"""Slip alerts scored against a simulated bag's ground truth (``/<foot>/truth/slip``).

A true slip episode is a run of samples with ``global_slip``. An onset alert *detects* an
episode when stamped from ``ONSET_LEAD_S`` before its start to its end (an early warning counts,
a late one must still come while the foot slides); a termination alert belongs to it from its
start to ``TERMINATION_LAG_S`` after its end. An onset matching no episode is a false onset: the
figure an assistive device cares about as much as the delay, since each one is a needless
reaction. Each alert emitter (the slip predictor's model decision, the fused wrench detector's
alerts on the same topic with ``source`` fused, the RCOF monitor's threshold alert) is scored
separately.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

ONSET_LEAD_S = 0.2
TERMINATION_LAG_S = 0.3
EMITTERS = ("slip_predictor", "fused", "rcof_monitor")


@dataclass(frozen=True)
class Episode:
    start_s: float
    end_s: float


def episodes(t_s: np.ndarray, global_slip: np.ndarray) -> list[Episode]:
    """Runs of true global slip: first and last slipping sample's stamps."""
    s = np.asarray(global_slip, dtype=int)
    starts = np.flatnonzero(np.diff(np.r_[0, s]) == 1)
    ends = np.flatnonzero(np.diff(np.r_[s, 0]) == -1)
    return [Episode(float(t_s[a]), float(t_s[b])) for a, b in zip(starts, ends, strict=True)]


def emitter_of(a: dict[str, Any]) -> str:
    """The emitter of an alert row: its ``emitter`` if given, ``fused`` for the fused detector's
    alerts on ``slip/alerts``, else the slip predictor."""
    return str(a.get("emitter") or ("fused" if a.get("source") == "fused" else "slip_predictor"))


def _onsets(alerts: Sequence[dict[str, Any]], emitter: str) -> list[float]:
    return sorted(float(a["stamp_s"]) for a in alerts
                  if a["type"] == "onset" and emitter_of(a) == emitter)


def _terminations(alerts: Sequence[dict[str, Any]], emitter: str) -> list[float]:
    return sorted(float(a["stamp_s"]) for a in alerts
                  if a["type"] == "termination" and emitter_of(a) == emitter)


def _delay_ms(t: float | None, ref: float) -> float | str:
    return "" if t is None else round(1e3 * (t - ref), 1)


def episode_rows(foot: str, eps: Sequence[Episode], alerts: Sequence[dict[str, Any]]
                 ) -> list[dict[str, Any]]:
    """One row per true episode: the first matching alerts of each emitter and their delays."""
    rows = []
    on_sp, term_sp = _onsets(alerts, "slip_predictor"), _terminations(alerts, "slip_predictor")
    on_rm, on_fu = _onsets(alerts, "rcof_monitor"), _onsets(alerts, "fused")
    for e in eps:
        on = next((t for t in on_sp if e.start_s - ONSET_LEAD_S <= t <= e.end_s), None)
        term = next((t for t in term_sp if e.start_s <= t <= e.end_s + TERMINATION_LAG_S), None)
        rm = next((t for t in on_rm if e.start_s - ONSET_LEAD_S <= t <= e.end_s), None)
        fu = next((t for t in on_fu if e.start_s - ONSET_LEAD_S <= t <= e.end_s), None)
        rows.append({"foot": foot, "truth_slip_start_s": e.start_s, "truth_slip_end_s": e.end_s,
                     "onset_alert_s": "" if on is None else on, "onset_delay_ms": _delay_ms(on, e.start_s),
                     "termination_alert_s": "" if term is None else term,
                     "termination_delay_ms": _delay_ms(term, e.end_s),
                     "rcof_monitor_alert_s": "" if rm is None else rm,
                     "rcof_monitor_delay_ms": _delay_ms(rm, e.start_s),
                     "fused_alert_s": "" if fu is None else fu,
                     "fused_delay_ms": _delay_ms(fu, e.start_s)})
    return rows


EPISODE_COLUMNS = ("foot", "truth_slip_start_s", "truth_slip_end_s", "onset_alert_s", "onset_delay_ms",
                   "termination_alert_s", "termination_delay_ms", "rcof_monitor_alert_s",
                   "rcof_monitor_delay_ms", "fused_alert_s", "fused_delay_ms")
SCORE_COLUMNS = ("foot", "emitter", "true_episodes", "detected", "missed", "false_onsets",
                 "onset_delay_ms_median", "onset_delay_ms_max", "termination_delay_ms_median")


def scores(foot: str, eps: Sequence[Episode], alerts: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per emitter: detected / missed episodes, false onsets, delay figures."""
    out = []
    for emitter in EMITTERS:
        onsets, terms = _onsets(alerts, emitter), _terminations(alerts, emitter)
        delays, term_delays, used = [], [], set()
        for e in eps:
            hit = [t for t in onsets if e.start_s - ONSET_LEAD_S <= t <= e.end_s]
            used.update(hit)
            if hit:
                delays.append(1e3 * (hit[0] - e.start_s))
            t_end = [t for t in terms if e.start_s <= t <= e.end_s + TERMINATION_LAG_S]
            if t_end:
                term_delays.append(1e3 * (t_end[0] - e.end_s))
        out.append({"foot": foot, "emitter": emitter, "true_episodes": len(eps),
                    "detected": len(delays), "missed": len(eps) - len(delays),
                    "false_onsets": sum(1 for t in onsets if t not in used),
                    "onset_delay_ms_median": round(float(np.median(delays)), 1) if delays else "",
                    "onset_delay_ms_max": round(max(delays), 1) if delays else "",
                    "termination_delay_ms_median": (round(float(np.median(term_delays)), 1)
                                                    if term_delays else "")})
    return out

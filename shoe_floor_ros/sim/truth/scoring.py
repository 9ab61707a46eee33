"""Scoring alert streams against truth slip events (docs/validation.md, "Scoring").

- an onset alert *hits* a true event when it is decided within [onset - ``early_s``, onset +
  ``late_s``] (within +100 ms; ``early_s`` = 30 ms accepts an alert that anticipates
  the onset by up to three samples); the first hit of an event counts, every other onset alert
  (second alerts of one event, alerts on micro-slips or on held feet) is a *false onset*;
- onset delay = decided stamp - true onset; termination delay = decided stamp of the first
  termination alert after the hit - true end (an event with no termination before the next
  heel strike counts as a missed termination);
- partial lead = true onset - the last partial-slip warning decided before the hit within the
  same stance (events with no warning have no lead).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

ONSET, TERMINATION, PARTIAL = "onset", "termination", "partial_slip"


@dataclass(frozen=True)
class TrueEvent:
    onset_ns: int
    end_ns: int
    stance_end_ns: int
    tag: str = ""


@dataclass(frozen=True)
class Emitted:
    kind: str
    decided_ns: int


@dataclass
class Score:
    events: int = 0
    hits: int = 0
    false_onsets: int = 0
    stances: int = 0
    onset_delay_ms: list[float] = field(default_factory=list)
    term_delay_ms: list[float] = field(default_factory=list)
    term_missed: int = 0
    partial_lead_ms: list[float] = field(default_factory=list)

    def add(self, other: Score) -> None:
        self.events += other.events
        self.hits += other.hits
        self.false_onsets += other.false_onsets
        self.stances += other.stances
        self.onset_delay_ms += other.onset_delay_ms
        self.term_delay_ms += other.term_delay_ms
        self.term_missed += other.term_missed
        self.partial_lead_ms += other.partial_lead_ms

    @property
    def recall(self) -> float:
        return self.hits / self.events if self.events else float("nan")

    @property
    def false_per_100(self) -> float:
        return 100.0 * self.false_onsets / self.stances if self.stances else float("nan")

    def pct(self, which: str, q: float) -> float:
        v = getattr(self, which)
        return float(np.percentile(v, q)) if v else float("nan")

    def summary(self) -> dict[str, float]:
        return {"recall_onset": self.recall, "false_onsets_per_100_stances": self.false_per_100,
                "onset_delay_ms_p50": self.pct("onset_delay_ms", 50),
                "onset_delay_ms_p95": self.pct("onset_delay_ms", 95),
                "termination_delay_ms_p50": self.pct("term_delay_ms", 50),
                "termination_delay_ms_p95": self.pct("term_delay_ms", 95),
                "termination_missed": float(self.term_missed),
                "partial_lead_ms_p50": self.pct("partial_lead_ms", 50),
                "partial_warned_share": (len(self.partial_lead_ms) / self.hits
                                         if self.hits else float("nan")),
                "events": float(self.events), "stances": float(self.stances)}


def score(events: list[TrueEvent], alerts: list[Emitted], stance_starts_ns: list[int],
          early_s: float = 0.03, late_s: float = 0.10) -> Score:
    """Score one trial (events and alerts sorted by time)."""
    sc = Score(events=len(events), stances=len(stance_starts_ns))
    onsets = sorted(a.decided_ns for a in alerts if a.kind == ONSET)
    terms = sorted(a.decided_ns for a in alerts if a.kind == TERMINATION)
    partials = sorted(a.decided_ns for a in alerts if a.kind == PARTIAL)
    used: set[int] = set()
    starts = np.asarray(stance_starts_ns, dtype=np.int64)
    for ev in events:
        lo, hi = ev.onset_ns - int(early_s * 1e9), ev.onset_ns + int(late_s * 1e9)
        hit = next((i for i, t in enumerate(onsets) if lo <= t <= hi and i not in used), None)
        if hit is None:
            continue
        used.add(hit)
        t_hit = onsets[hit]
        sc.hits += 1
        sc.onset_delay_ms.append((t_hit - ev.onset_ns) / 1e6)
        term = next((t for t in terms if t > t_hit), None)
        if term is not None and term <= ev.stance_end_ns + int(0.2e9):
            sc.term_delay_ms.append((term - ev.end_ns) / 1e6)
        else:
            sc.term_missed += 1
        k = int(np.searchsorted(starts, ev.onset_ns, side="right")) - 1
        st0 = int(starts[k]) if k >= 0 else 0
        warn = [t for t in partials if st0 <= t <= t_hit]
        if warn:
            sc.partial_lead_ms.append((ev.onset_ns - warn[-1]) / 1e6)
    sc.false_onsets = len(onsets) - len(used)
    return sc

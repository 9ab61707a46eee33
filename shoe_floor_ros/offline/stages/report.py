"""Last offline stage: ``DIR/report.html`` with PNG figures, from what the earlier stages of its
pipeline hold (the RCOF record analysis and steps of :class:`~.rcof.RcofFootStage`, the slip
alerts of :class:`~.slip.AlertsCsv`; no CSV file is read back).

Consumes ``/<foot>/pressure/field``, ``/<foot>/friction/field`` and ``/<foot>/rcof/alerts``
(messages emitted by the earlier stages, or recorded in the bag) and ``/<foot>/truth/slip``
(simulated bags).
Writes, when the bag has ground truth (:mod:`shoe_floor_ros.report.scoring`),
``alerts_vs_truth.csv``: per true slip episode, the first onset and termination alerts and their
delays; ``alert_scores.csv``: per alert emitter, detected / missed episodes and false onsets.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.offline.pipeline import Envelope, Stage
from shoe_floor_ros.offline.stages.rcof import RcofFootStage
from shoe_floor_ros.offline.stages.slip import AlertsCsv, alert_record

STANCE_POINTS_PCT = (12.0, 46.0, 92.0)     # SFI Fig. 8
MAX_FIELDS_PER_FOOT = 30000
S = TypeVar("S", bound=Stage)


def _write_csv(path: Path, columns: tuple[str, ...], rows: list[dict[str, Any]]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, columns)
        w.writeheader()
        w.writerows(rows)


def _grid_extent(g: Any) -> tuple[float, float, float, float]:
    # images are drawn transposed: horizontal = y, vertical = x
    return (g.origin_y_m, g.origin_y_m + g.ny * g.cell_size_m,
            g.origin_x_m, g.origin_x_m + g.nx * g.cell_size_m)


class ReportStage(Stage):
    name = "report"

    def __init__(self, feet: list[str] | tuple[str, ...]) -> None:
        super().__init__()
        self.feet = tuple(feet)
        self.inputs = tuple(f"/{f}/{t}" for f in self.feet
                            for t in ("pressure/field", "friction/field", "truth/slip", "rcof/alerts"))
        self.pressure: dict[str, list[tuple[int, np.ndarray, tuple]]] = {f: [] for f in self.feet}
        self.friction: dict[str, list[tuple[int, dict]]] = {f: [] for f in self.feet}
        self.truth: dict[str, list[tuple[int, bool, bool, float]]] = {f: [] for f in self.feet}
        self.rcof_alerts: list[dict[str, Any]] = []

    def on_message(self, env: Envelope) -> None:
        foot, rel = env.topic.split("/", 2)[1:]
        m = env.payload
        if rel == "rcof/alerts":
            self.rcof_alerts.append({"stamp_s": stamp_to_ns(m.trigger_stamp) / 1e9, "type": "onset",
                                     "source": "rcof", "emitter": "rcof_monitor", "foot": foot,
                                     "rcof": float(m.rcof), "available_cof": float(m.available_cof)})
            return
        if rel == "truth/slip":
            self.truth[foot].append((stamp_to_ns(m.header.stamp), bool(m.in_contact),
                                     bool(m.global_slip), float(m.available_cof)))
            return
        if not getattr(m, "valid", False):
            return
        g = m.grid
        shape = (int(g.ny), int(g.nx))
        if rel == "pressure/field" and len(self.pressure[foot]) < MAX_FIELDS_PER_FOOT:
            p = np.asarray(m.pressure_pa, dtype=float).reshape(shape)
            self.pressure[foot].append((stamp_to_ns(m.header.stamp), p.T.copy(), _grid_extent(g)))
        elif rel == "friction/field" and len(self.friction[foot]) < MAX_FIELDS_PER_FOOT:
            def arr(name: str, dtype: type = float) -> np.ndarray:
                return np.asarray(getattr(m, name), dtype=dtype).reshape(shape).T.copy()
            self.friction[foot].append((stamp_to_ns(m.header.stamp), {
                "dx": arr("deflection_x_m"), "dy": arr("deflection_y_m"),
                "stick": arr("stick", np.uint8), "mask": arr("in_contact", np.uint8).astype(bool),
                "slip_fraction": float(m.slip_fraction), "extent": _grid_extent(g)}))

    def _stages(self, kind: type[S]) -> list[S]:
        """The stages of this pipeline of ``kind`` (the report reads what they hold)."""
        stages = self._bus.stages if self._bus is not None else ()
        return [st for st in stages if isinstance(st, kind)]

    # ---------------------------------------------------------------- report
    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is None:
            return {}
        from shoe_floor_ros.report import figures, scoring
        from shoe_floor_ros.report.html import Section, write_report

        rcof_feet = {st.foot: st for st in self._stages(RcofFootStage)}
        alerts = [alert_record(a) for st in self._stages(AlertsCsv) for a in st.all_alerts()]
        alerts += self.rcof_alerts
        alerts.sort(key=lambda a: a["stamp_s"])
        steps = [row for st in rcof_feet.values() for row in st.steps()]
        sections: list[Section] = []
        t0_candidates: list[float] = []
        truth_rows: list[dict[str, Any]] = []
        score_rows: list[dict[str, Any]] = []
        figs_made = 0
        for foot in self.feet:
            col = rcof_feet[foot].samples() if foot in rcof_feet else None
            if col is None and not self.pressure[foot]:
                continue
            sec = Section(f"{foot} foot")
            foot_alerts = [a for a in alerts if a["foot"] == foot]
            acof = self._available_cof(foot, steps)
            if col is not None:
                t0_candidates.append(float(col["t_s"][0]))
                sec.figures.append(figures.rcof_vs_stance(
                    out_dir / f"rcof_stance_{foot}.png", foot, col["t_s"], col["rcof"], col["valid"],
                    col["stance_percent"], col["in_stance"], acof, foot_alerts))
                sec.figures.append(figures.grf(out_dir / f"grf_{foot}.png", foot, col["t_s"],
                                               col["fx_n"], col["fy_n"], col["fz_n"]))
                maps = self._pressure_at_stance(foot, col)
                if maps:
                    sec.figures.append(figures.pressure_maps(out_dir / f"pressure_{foot}.png", foot, maps))
            panels = self._friction_around_onset(foot, foot_alerts)
            if panels:
                sec.figures.append(figures.friction_before_after(
                    out_dir / f"friction_onset_{foot}.png", foot, panels))
            if self.truth[foot]:
                t, _, slip = self._truth_arrays(foot)
                eps = scoring.episodes(t, slip)
                truth_rows += scoring.episode_rows(foot, eps, foot_alerts)
                score_rows += scoring.scores(foot, eps, foot_alerts)
            sec.tables.append((f"steps ({foot})", [s for s in steps if s.get("foot") == foot]))
            figs_made += len(sec.figures)
            sections.append(sec)
        if alerts or any(self.truth.values()):
            truth = {f: self._truth_arrays(f) for f in self.feet if self.truth[f]}
            t0 = min(t0_candidates) if t0_candidates else (alerts[0]["stamp_s"] if alerts else 0.0)
            tl = Section("Alert timeline", "Markers: alerts by type and deciding source. "
                         "Shaded (simulated bags): true contact (grey) and true global slip (red).")
            tl.figures.append(figures.alert_timeline(out_dir / "alert_timeline.png", self.feet,
                                                     alerts, truth, t0))
            tl.tables.append(("alerts", alerts))
            if score_rows:
                tl.tables.append(("alert scores against ground truth", score_rows))
                tl.tables.append(("alerts against ground truth, per true slip episode", truth_rows))
                _write_csv(out_dir / "alert_scores.csv", scoring.SCORE_COLUMNS, score_rows)
                _write_csv(out_dir / "alerts_vs_truth.csv", scoring.EPISODE_COLUMNS, truth_rows)
            figs_made += 1
            sections.append(tl)
        write_report(out_dir / "report.html", "shoe_floor_ros offline analysis",
                     "RCOF, ground reaction forces, pressure and friction fields and slip alerts "
                     "computed offline from the bag by the same core code the live graph runs. "
                     "Per-sample data: rcof_<foot>.csv, pressure_<foot>.csv, friction_<foot>.csv; "
                     "steps.csv, alerts.csv.", sections)
        return {"report": str(out_dir / "report.html"), "figures": figs_made,
                "truth_episodes": len(truth_rows),
                "false_onsets": {f"{r['foot']}_{r['emitter']}": r["false_onsets"] for r in score_rows}}

    def _available_cof(self, foot: str, steps: list[dict]) -> float | None:
        if self.truth[foot]:
            return float(np.median([t[3] for t in self.truth[foot]]))
        vals = [s["available_cof"] for s in steps if s.get("foot") == foot
                and isinstance(s.get("available_cof"), float)]
        return float(np.median(vals)) if vals else None

    def _pressure_at_stance(self, foot: str, col: dict[str, np.ndarray]) -> list[tuple]:
        fields = self.pressure[foot]
        if not fields:
            return []
        ins = col["in_stance"].astype(int)
        starts = np.flatnonzero(np.diff(np.r_[0, ins]) == 1)
        ends = np.flatnonzero(np.diff(np.r_[ins, 0]) == -1)
        # first stance that neither starts nor ends at the recording's edge
        full = [(a, b) for a, b in zip(starts, ends) if a > 0 and b < len(ins) - 1]
        if not full:
            return []
        a, b = full[0]
        stamps = np.array([f[0] for f in fields]) / 1e9
        out = []
        for pct in STANCE_POINTS_PCT:
            i = a + int(np.argmin(np.abs(col["stance_percent"][a:b + 1] - pct)))
            j = int(np.argmin(np.abs(stamps - col["t_s"][i])))
            if abs(stamps[j] - col["t_s"][i]) < 0.05:
                out.append((pct, fields[j][1], fields[j][2]))
        return out

    def _friction_around_onset(self, foot: str, alerts: list[dict]) -> list[tuple[str, dict]]:
        onsets = [a for a in alerts if a["type"] == "onset"]
        frames = self.friction[foot]
        if not onsets or not frames:
            return []
        t_on = round(onsets[0]["stamp_s"] * 1e9)
        stamps = np.array([f[0] for f in frames])
        i = min(int(np.searchsorted(stamps, t_on)), len(frames) - 1)
        picks = [("at onset", i), ("after onset", min(i + 5, len(frames) - 1))]
        if i > 0 and t_on - stamps[i - 1] < 100_000_000:  # a loaded frame shortly before onset
            picks.insert(0, ("before onset", max(i - 3, 0)))
        return [(f"{lab} ({(frames[k][0] - t_on) / 1e6:+.0f} ms)", frames[k][1]) for lab, k in picks]

    def _truth_arrays(self, foot: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tr = self.truth[foot]
        return (np.array([t[0] for t in tr]) / 1e9, np.array([t[1] for t in tr]),
                np.array([t[2] for t in tr]))


def build(params: dict[str, dict[str, Any]], feet: list[str] | tuple[str, ...]) -> list[Stage]:
    return [ReportStage(feet)]

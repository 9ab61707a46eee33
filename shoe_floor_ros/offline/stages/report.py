"""Last offline stage: ``DIR/report.html`` with PNG figures, from what the earlier stages of its
pipeline hold (the RCOF record analysis and steps of :class:`~.rcof.RcofFootStage`, every
emitter's alerts of :class:`~.alerts.AlertsCsv`; no CSV file is read back).

Consumes ``/<foot>/pressure/field``, ``/<foot>/friction/field`` (messages emitted by the earlier
stages, or recorded in the bag) and ``/<foot>/truth/slip`` (simulated bags).
Writes, when the bag has ground truth (:mod:`shoe_floor_ros.report.scoring`),
``alerts_vs_truth.csv``: per true slip episode, the first onset and termination alerts and their
delays; ``alert_scores.csv``: per alert emitter, a verdict first (a missed true slip leads),
detected / missed episodes and false onsets.
The report opens with what was missed, then the floor the detector used and where it came from
(:mod:`shoe_floor_ros.offline.floor`), each segment's floor when the recording changed it; the
RCOF plots draw the (first) COF; its tables give times in seconds since the recording's first
sample.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from shoe_floor_ros.config import node_params
from shoe_floor_ros.core.friction.predictor import SlipPredictorConfig
from shoe_floor_ros.core.rcof.monitor import RcofMonitorConfig
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.offline.floor import from_params
from shoe_floor_ros.offline.pipeline import Envelope, Stage
from shoe_floor_ros.offline.stages.alerts import AlertsCsv
from shoe_floor_ros.offline.stages.rcof import RcofFootStage

STANCE_POINTS_PCT = (12.0, 46.0, 92.0)     # SFI Fig. 8
MAX_FIELDS_PER_FOOT = 30000
S = TypeVar("S", bound=Stage)


#: absolute stamps [s] in CSV rows; the report's tables show them relative to the first sample
TIME_COLUMNS = ("stamp_s", "heel_strike_s", "toe_off_s", "truth_slip_start_s", "truth_slip_end_s",
                "onset_alert_s", "termination_alert_s", "rcof_monitor_alert_s", "fused_alert_s")


def relative_times(rows: list[dict[str, Any]], t0_s: float) -> list[dict[str, Any]]:
    """Rows with their absolute time columns as seconds since ``t0_s`` (for the report's tables)."""
    out = []
    for r in rows:
        r = dict(r)
        for k in TIME_COLUMNS:
            if isinstance(r.get(k), float):
                r[k] = round(r[k] - t0_s, 4)
        out.append(r)
    return out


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

    def __init__(self, feet: list[str] | tuple[str, ...],
                 params: dict[str, dict[str, Any]] | None = None) -> None:
        super().__init__()
        self.feet = tuple(feet)
        self.inputs = tuple(f"/{f}/{t}" for f in self.feet
                            for t in ("pressure/field", "friction/field", "truth/slip"))
        params = params or {}
        self.floor = from_params(params)
        d_rm, d_sp = RcofMonitorConfig(), SlipPredictorConfig()
        # the COF the detector compares with, per foot: (RCOF monitor ACOF, slip mu_s, mu_k)
        self.cof = {f: (float(node_params(params, f"/{f}/rcof_monitor").get("available_cof",
                                                                           d_rm.available_cof)),
                        float(node_params(params, f"/{f}/slip_predictor").get("mu_static",
                                                                            d_sp.mu_static)),
                        float(node_params(params, f"/{f}/slip_predictor").get("mu_dynamic",
                                                                            d_sp.mu_dynamic)))
                    for f in self.feet}
        self.pressure: dict[str, list[tuple[int, np.ndarray, tuple]]] = {f: [] for f in self.feet}
        self.friction: dict[str, list[tuple[int, dict]]] = {f: [] for f in self.feet}
        self.truth: dict[str, list[tuple[int, bool, bool, float]]] = {f: [] for f in self.feet}

    def on_message(self, env: Envelope) -> None:
        foot, rel = env.topic.split("/", 2)[1:]
        m = env.payload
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
        alerts = [r for st in self._stages(AlertsCsv) for r in st.records()]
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
            acof, mu_s, mu_k = self.cof[foot]
            if col is not None:
                t0_candidates.append(float(col["t_s"][0]))
                sec.figures.append(figures.rcof_vs_stance(
                    out_dir / f"rcof_stance_{foot}.png", foot, col["t_s"], col["rcof"], col["valid"],
                    col["stance_percent"], col["in_stance"], acof, foot_alerts,
                    cof_label=self._cof_label(acof, mu_s, mu_k)))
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
            if self.truth[foot]:
                t0_candidates.append(float(self.truth[foot][0][0]) / 1e9)
            figs_made += len(sec.figures)
            sections.append(sec)
        t0 = min(t0_candidates + [a["stamp_s"] for a in alerts[:1]], default=0.0)
        rel = f"times in s since the recording's first sample (stamp {t0:.6f} s)"
        for sec in sections:
            sec.tables = [(f"{cap}; {rel}", relative_times(list(rows), t0)) for cap, rows in sec.tables]
        if alerts or any(self.truth.values()):
            truth = {f: self._truth_arrays(f) for f in self.feet if self.truth[f]}
            tl = Section("Alert timeline", "Markers: alerts by type and deciding source. "
                         "Shaded (simulated bags): true contact (grey) and true global slip (red).")
            tl.figures.append(figures.alert_timeline(out_dir / "alert_timeline.png", self.feet,
                                                     alerts, truth, t0))
            tl.tables.append((f"alerts (alerts.csv, every emitter); {rel}",
                              relative_times(alerts, t0)))
            if score_rows:
                score_rows.sort(key=lambda r: not str(r["verdict"]).startswith("MISSED"))
                tl.tables.append(("alert scores against ground truth", score_rows))
                tl.tables.append((f"alerts against ground truth, per true slip episode; {rel}",
                                  relative_times(truth_rows, t0)))
                _write_csv(out_dir / "alert_scores.csv", scoring.SCORE_COLUMNS, score_rows)
                _write_csv(out_dir / "alerts_vs_truth.csv", scoring.EPISODE_COLUMNS, truth_rows)
            figs_made += 1
            sections.append(tl)
        sections.insert(0, self._floor_section())
        if score_rows:
            missed = scoring.missed_text(score_rows)
            n_true = len(truth_rows)
            sections.insert(0, Section(
                "Against ground truth", missed or f"Every alert emitter detected all {n_true} true "
                f"slip(s) of the bag (false onsets: alert scores below).", warning=bool(missed)))
        write_report(out_dir / "report.html", "shoe_floor_ros offline analysis",
                     "RCOF, ground reaction forces, pressure and friction fields and slip alerts "
                     "computed offline from the bag by the same core code the live graph runs. "
                     "Per-sample data: rcof_<foot>.csv, pressure_<foot>.csv, friction_<foot>.csv; "
                     "steps.csv, alerts.csv.", sections)
        return {"report": str(out_dir / "report.html"), "figures": figs_made,
                "truth_episodes": len(truth_rows),
                "false_onsets": {f"{r['foot']}_{r['emitter']}": r["false_onsets"] for r in score_rows}}

    @staticmethod
    def _cof_label(acof: float, mu_s: float, mu_k: float) -> str:
        """The one COF line of an RCOF plot: the RCOF monitor's threshold; the slip model's COF
        beside it when it differs."""
        txt = f"detector's available COF {acof:.3g}"
        if not (np.isclose(mu_s, acof) and np.isclose(mu_k, acof)):
            txt += f" (slip model mu_s {mu_s:.3g}, mu_k {mu_k:.3g})"
        return txt

    def _floor_section(self) -> Any:
        from shoe_floor_ros.report.html import Section

        f = self.floor
        if not f:
            return Section("Floor condition", "The detector used the COF of the params file "
                           "(this pipeline was built without a floor choice).")
        first = (f"{f['floor_name']} (mu_s {f['floor_mu_static']:g}, mu_k "
                 f"{f['floor_mu_kinetic']:g}) from {f['floor_origin']}")
        changes = [str(ch).split(" ", 1) for ch in f.get("floor_changes", [])]
        if not changes:
            return Section("Floor condition", f"The detector used floor {first}. The RCOF plots "
                           "draw this COF.")
        if not f.get("floor_changes_applied", False):
            return Section("Floor condition", f"The detector used floor {first} throughout. The "
                           "recording's /floor/condition changed at stamp " + "; at stamp ".join(
                               f"{ns} s to {what}" for ns, what in changes) + ": not applied.")
        segments = [f"from the start: {first}"] + [f"from stamp {ns} s: {what}" for ns, what in changes]
        return Section("Floor condition", "The floor changed during the recording; the detector "
                       "used, segment by segment (each node from its own change on): "
                       + "; ".join(segments) + ". Each step's available_cof is its stance's floor; "
                       "the RCOF plots draw the first segment's COF.")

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
    return [ReportStage(feet, params)]

"""Offline twin of ``rcof_monitor``: the streaming core per total-wrench message (emitting
``/<foot>/rcof/state``, ``gait/events``, ``gait/steps``, ``rcof/alerts`` for later stages), then
at the end the vectorised analysis of the whole record (exact stance %, optional zero-lag filter).

Files written into the output directory:

- ``steps.csv``: one row per step and foot from the offline analysis (columns: ``STEP_COLUMNS``);
- ``steps_online.csv``: the same from the streaming monitor (what the live node publishes);
- ``rcof_<foot>.csv``: per sample (``SAMPLE_COLUMNS``), offline and online values side by side.

Times in the CSVs are header stamps in seconds (for imported recordings: the recording's own time
base, see ``shoe_floor_ros.gaitdata.importer``).
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.core.rcof.offline import analyze_record
from shoe_floor_ros.core.rcof.steps import StepSummaryData
from shoe_floor_ros.msgconv.rcof import (
    build_gait_event,
    build_rcof_alert,
    build_rcof_state,
    build_step_summary,
    rosbags_rcof_types,
    to_ns,
)
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns
from shoe_floor_ros.offline.pipeline import Envelope, Stage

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


def step_row(foot: str, t0_ns: int, s: StepSummaryData) -> list[Any]:
    return [foot, s.step_index, f"{to_ns(t0_ns, s.heel_strike_s) / 1e9:.6f}",
            f"{to_ns(t0_ns, s.toe_off_s) / 1e9:.6f}", f"{s.stance_duration_s:.6f}",
            f"{s.peak_rcof_weight_acceptance:.6f}", f"{s.peak_rcof_weight_acceptance_time_s:.6f}",
            f"{s.peak_rcof_weight_acceptance_percent:.3f}", f"{s.peak_rcof_stance:.6f}",
            f"{s.peak_rcof_stance_time_s:.6f}", f"{s.peak_rcof_stance_percent:.3f}",
            f"{s.peak_normal_force_n:.3f}", f"{s.available_cof:.4f}", f"{s.margin:.6f}",
            f"{s.slip_probability:.6g}", int(s.partial)]


class _Foot:
    def __init__(self, foot: str, cfg: RcofMonitorConfig) -> None:
        self.foot = foot
        self.cfg = cfg
        self.monitor = RcofMonitor(cfg)
        self.frame = f"shoe_{foot}"
        self.t0_ns: int | None = None
        self.stamps: list[int] = []
        self.forces: list[tuple[float, float, float]] = []
        self.online: list[tuple[float, bool, float]] = []
        self.online_steps: list[StepSummaryData] = []


class RcofStage(Stage):
    name = "rcof"

    def __init__(self, cfgs: dict[str, RcofMonitorConfig]) -> None:
        super().__init__()
        self.feet = {f"/{foot}/ft/total_wrench": _Foot(foot, cfg) for foot, cfg in cfgs.items()}
        self.inputs = tuple(self.feet)
        self.outputs = tuple(f"/{foot}/{t}" for foot in cfgs
                             for t in ("rcof/state", "gait/events", "gait/steps", "rcof/alerts"))
        self.types = rosbags_rcof_types()
        self.malformed = 0

    def on_message(self, env: Envelope) -> None:
        ft = self.feet[env.topic]
        try:
            stamp_ns = wrench_stamp_ns(env.payload)
            fx, fy, fz = wrench_force(env.payload)
        except (AttributeError, TypeError, ValueError):
            self.malformed += 1
            return
        if ft.t0_ns is None:
            ft.t0_ns = stamp_ns
        ft.stamps.append(stamp_ns)
        ft.forces.append((fx, fy, fz))
        out = ft.monitor.update((stamp_ns - ft.t0_ns) * 1e-9, fx, fy, fz)
        self._emit(ft, env.log_time_ns, stamp_ns, out)

    def _emit(self, ft: _Foot, log_ns: int, stamp_ns: int | None, out: Any) -> None:
        p, t, fr, t0 = f"/{ft.foot}/", self.types, ft.frame, ft.t0_ns or 0
        if out.sample is not None and stamp_ns is not None:
            s = out.sample
            ft.online.append((s.rcof, s.valid, s.stance_percent))
            self.emit(p + "rcof/state", log_ns, build_rcof_state(t, stamp_ns, fr, s))
        for ev in out.events:
            self.emit(p + "gait/events", log_ns, build_gait_event(t, t0, fr, ft.foot, ev))
        if out.step is not None:
            ft.online_steps.append(out.step)
            self.emit(p + "gait/steps", log_ns, build_step_summary(t, t0, fr, ft.foot, out.step))
        if out.alert is not None:
            trig = stamp_ns if stamp_ns is not None else to_ns(t0, out.alert.t_s)
            self.emit(p + "rcof/alerts", log_ns, build_rcof_alert(t, trig, trig, fr, ft.foot, out.alert))

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        summary: dict[str, Any] = {"malformed": self.malformed}
        rows: list[list[Any]] = []
        online_rows: list[list[Any]] = []
        for ft in self.feet.values():
            last_log = ft.stamps[-1] if ft.stamps else 0
            self._emit(ft, last_log, None, ft.monitor.finish())
            if not ft.stamps:
                continue
            t0 = ft.t0_ns or 0
            st = np.array(ft.stamps, dtype=np.int64)
            f = np.array(ft.forces, dtype=np.float64)
            rec = analyze_record((st - t0) * 1e-9, f[:, 0], f[:, 1], f[:, 2], ft.cfg, "offline")
            rows += [step_row(ft.foot, t0, s) for s in rec.steps]
            online_rows += [step_row(ft.foot, t0, s) for s in ft.online_steps]
            summary[ft.foot] = {"samples": len(ft.stamps), "steps": len(rec.steps),
                                "steps_online": len(ft.online_steps), **ft.monitor.counts,
                                "sample_rate_hz": round(rec.sample_rate_hz, 3)}
            if out_dir is not None:
                self._write_samples(out_dir / f"rcof_{ft.foot}.csv", t0, rec, ft.online)
        if out_dir is not None:
            for name, rr in (("steps.csv", rows), ("steps_online.csv", online_rows)):
                with (out_dir / name).open("w", newline="") as fh:
                    w = csv.writer(fh)
                    w.writerow(STEP_COLUMNS)
                    w.writerows(rr)
        return summary

    @staticmethod
    def _write_samples(path: Path, t0_ns: int, rec: Any, online: list[tuple[float, bool, float]]) -> None:
        n = len(rec.t_s)
        # the stream drops exactly the samples the offline analysis drops, so the rows align
        on = np.array(online, dtype=np.float64) if len(online) == n else np.zeros((n, 3))
        t_abs = (t0_ns + np.round(rec.t_s * 1e9)) / 1e9
        cols = [t_abs, rec.fx_n, rec.fy_n, rec.fz_n, rec.rcof, rec.valid.astype(int),
                rec.in_stance.astype(int), rec.stance_percent, on[:, 0], on[:, 1], on[:, 2]]
        fmt = ["%.6f", "%.4f", "%.4f", "%.4f", "%.6f", "%d", "%d", "%.3f", "%.6f", "%.0f", "%.3f"]
        np.savetxt(path, np.column_stack(cols), delimiter=",", fmt=fmt, header=",".join(SAMPLE_COLUMNS),
                   comments="")


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    return [RcofStage({foot: monitor_config(params, foot) for foot in feet})]

"""``shoe-floor bench accuracy``: every model's accuracy-vs-time sweep in one table and one plot,
and the recommended operating point for a 100 Hz and a 1 kHz sample budget.

Rows come from the models' own benchmarks, run here on reduced sizes (same code paths):

- pressure (``bench/pressure.py``): Legendre order, grid cell, section interpolation, fit options;
  error = mean COP error [mm] against the known synthetic field on a 1 mm reference grid;
- friction (``bench/friction.py``): beam size c, E_thresh, ramp steps, stateful sub-steps;
  error = relative traction / field error against a converged fine reference;
- vision (``bench/vision.py``): contour downsampling, region of interest, sub-pixel method;
  error = median dot-centroid error [px] (IoU and identification in the CSV);
- simulator (``bench/sim.py``): heel-contact integration step, wear cap, pressure grid; errors
  against each effect's fine reference;
- alerts (``bench/alerts.py``, 2 stances per scene): debounce, unloading gate, decision rule;
  here "time" is the worst onset delay an assistive device sees (debounce included, transport
  not) and the error is the count of false onsets over the simulated soap stances.

Operating point: for each per-sample model (pressure, friction) the most accurate setting whose
time fits its share of the budget. Budget = half the sample period per foot, split between
pressure and friction in proportion to their default costs (the other half is left for
transport, the RCOF monitor and the other foot). Vision has its own 112 fps budget (8.9 ms).

Writes ``--out``/accuracy.csv and accuracy.png. Last stdout line: JSON.
"""

from __future__ import annotations

import argparse
import csv
import json
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

FIELDS = ("model", "knob", "setting", "ms", "error", "error_unit", "default")


def pressure_rows(frames: int) -> list[dict[str, Any]]:
    from shoe_floor_ros.bench.pressure import run_config, stance_cases, sweep_configs
    from shoe_floor_ros.core.pressure.estimator import PressureEstimatorConfig

    cases = stance_cases(frames, 0.05)
    rows = []
    for name, cfg in sweep_configs(PressureEstimatorConfig(), [0.002, 0.003, 0.005, 0.008, 0.01]):
        r = run_config(cases, cfg, 2)
        knob, _, setting = name.partition("=")
        rows.append({"model": "pressure", "knob": knob if setting else "option", "setting": name,
                     "ms": r["ms_per_frame"], "error": r["cop_error_mm_mean"], "error_unit": "COP mm",
                     "default": name == "default"})
    return rows


def friction_rows(tmp: Path) -> list[dict[str, Any]]:
    import contextlib
    import io

    from shoe_floor_ros.bench import friction

    with contextlib.redirect_stdout(io.StringIO()):
        friction.main(["--out", str(tmp), "--frames", "30", "--reference-frames", "2"])
    rows = []
    with (tmp / "friction_bench.csv").open() as fh:
        for r in csv.DictReader(fh):
            sweep = r["sweep"]
            if sweep == "relaxation" or not r.get("error"):
                continue
            setting = _friction_setting(sweep, r)
            rows.append({"model": "friction", "knob": sweep, "setting": setting, "ms": float(r["ms"]),
                         "error": float(r["error"]), "error_unit": "relative",
                         "default": False, "beams": int(r["beams"])})
    return rows


def _friction_setting(sweep: str, r: dict[str, str]) -> str:
    if sweep == "cell_size":
        return f"c={float(r['c_mm']):g}mm N={r['beams']}"
    if sweep == "tolerance":
        return f"tol={float(r['tolerance_rel']):g}"
    if sweep == "ramp_steps":
        return f"steps={r['steps']}"
    return f"substeps={r['substeps']}"


def vision_rows(frames: int) -> list[dict[str, Any]]:
    from shoe_floor_ros.bench.vision import _config, measure_all, walking_frames
    from shoe_floor_ros.core.vision.pipeline import VisionConfig

    keys = [(ds, roi, sub) for ds in (1, 2, 4) for roi in (False, True) for sub in ("binary", "moments")]
    res = measure_all([VisionConfig()] + [_config(*k) for k in keys], walking_frames(frames), 1)
    names = ["default"] + [f"ds={d} roi={'on' if r else 'off'} {s}" for d, r, s in keys]
    return [{"model": "vision", "knob": "pipeline", "setting": n, "ms": m["ms"], "error": m["err_px"],
             "error_unit": "dot px", "default": n == "default", "iou": m["iou"]}
            for n, m in zip(names, res)]


def sim_rows() -> list[dict[str, Any]]:
    from shoe_floor_ros.bench import sim

    rows = [{"model": "sim", "knob": "heel_dt", "setting": f"dt={r['dt_s']:g}s", "ms": r["time_ms"],
             "error": 1e3 * r["disp_error_m"], "error_unit": "heel disp mm", "default": r["dt_s"] == 1e-4}
            for r in sim.heel_knob(1)]
    rows += [{"model": "sim", "knob": "wear_cap", "setting": f"cap={r['cap_mm']:g}mm", "ms": r["time_ms"],
              "error": r["max_error_mm"], "error_unit": "wear mm", "default": abs(r["cap_mm"] - 0.2) < 1e-9}
             for r in sim.wear_knob(1)]
    rows += [{"model": "sim", "knob": "pressure_grid", "setting": f"cell={r['cell_size_mm']:g}mm",
              "ms": r["time_ms"], "error": r["cop_error_mm"], "error_unit": "COP mm",
              "default": abs(r["cell_size_mm"] - 10) < 1e-9} for r in sim.grid_knob(1)]
    return rows


def alert_rows(steps: int = 2) -> list[dict[str, Any]]:
    from shoe_floor_ros.bench import alerts

    rows = []
    for label, s in alerts.per_setting(alerts.run_sweep(steps, list(alerts.SWEEP))).items():
        c = s["cfg"]
        knob = "decision" if c["alerts.decision"] != "model" else "debounce+unloading"
        rows.append({"model": "alerts", "knob": knob, "setting": label.replace(", ", "/"),
                     "ms": s["worst_seen_delay_ms"], "error": float(s["false_onsets"]),
                     "error_unit": f"false onsets ({s['detected']}/{s['episodes']} slips found)",
                     "default": c == alerts.DEFAULT})
    return rows


def operating_point(rows: list[dict[str, Any]], rate_hz: float) -> dict[str, Any]:
    """Most accurate setting per model within its share of the per-sample budget."""
    budget_ms = 0.5 * 1e3 / rate_hz
    p_def = next(r["ms"] for r in rows if r["model"] == "pressure" and r["default"])
    f_cells = [r for r in rows if r["model"] == "friction" and r["knob"] == "cell_size"]
    f_def = min(f_cells, key=lambda r: abs(r.get("beams", 0) - 1500))["ms"] if f_cells else 0.0
    share = {"pressure": budget_ms * p_def / (p_def + f_def), "friction": budget_ms * f_def / (p_def + f_def)}
    out: dict[str, Any] = {"rate_hz": rate_hz, "budget_ms_per_foot": budget_ms}
    for model, knob in (("pressure", None), ("friction", "cell_size")):
        cands = [r for r in rows if r["model"] == model and (knob is None or r["knob"] == knob)
                 and r["ms"] <= share[model] and np.isfinite(r["error"])]
        best = min(cands, key=lambda r: r["error"]) if cands else None
        out[model] = ({"setting": best["setting"], "ms": round(best["ms"], 3),
                       "error": round(best["error"], 4), "error_unit": best["error_unit"],
                       "share_ms": round(share[model], 3)} if best else
                      {"setting": None, "share_ms": round(share[model], 3),
                       "note": "nothing fits: decimate the model (run it every k-th sample)"})
    return out


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    models = ["pressure", "friction", "vision", "sim", "alerts"]
    fig, axes = plt.subplots(1, 5, figsize=(20, 4))
    for ax, m in zip(axes, models):
        rs = [r for r in rows if r["model"] == m]
        floor = 1e-6 if m != "alerts" else 0.0  # errors of exactly 0 at the floor of the log axis
        for knob in sorted({r["knob"] for r in rs}):
            k = sorted((r for r in rs if r["knob"] == knob), key=lambda r: r["ms"])
            unit = k[0]["error_unit"]
            style = "o" if m in ("vision", "alerts") else "o-"
            ax.plot([r["ms"] for r in k], [max(r["error"], floor) for r in k], style,
                    label=f"{knob} [{unit}]", ms=4)
        for r in rs:
            if r["default"]:
                ax.plot(r["ms"], max(r["error"], floor), "k*", ms=12)
        if m == "alerts":  # latency an assistive device waits vs false onsets (linear)
            ax.set_xlabel("worst onset delay seen [ms]")
            ax.set_ylabel("false onsets")
            ax.set_title("alerts (star = default)")
            ax.legend(fontsize=7)
            continue
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("time [ms]")
        ax.set_ylabel("error")
        ax.set_title(f"{m} (star = default)")
        ax.legend(fontsize=7)
    fig.suptitle("accuracy vs time, every model knob")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench accuracy") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/bench_accuracy"))
    ap.add_argument("--frames", type=int, default=8, help="pressure / vision frames per setting")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        rows = (pressure_rows(args.frames) + friction_rows(Path(tmp)) + vision_rows(args.frames)
                + sim_rows() + alert_rows())
    print(f"{'model':<9} {'knob':<14} {'setting':<26} {'ms':>9} {'error':>11}  unit")
    for r in rows:
        print(f"{r['model']:<9} {r['knob']:<14} {r['setting']:<26} {r['ms']:>9.3f} {r['error']:>11.4g}  "
              f"{r['error_unit']}{'  (default)' if r['default'] else ''}")
    with (args.out / "accuracy.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    plot(rows, args.out / "accuracy.png")
    points = [operating_point(rows, 100.0), operating_point(rows, 1000.0)]
    for pnt in points:
        print(f"operating point at {pnt['rate_hz']:.0f} Hz (budget {pnt['budget_ms_per_foot']:.2f} ms per "
              f"sample per foot): pressure {pnt['pressure'].get('setting')}, "
              f"friction {pnt['friction'].get('setting')}")
    vis = [r for r in rows if r["model"] == "vision" and r["ms"] <= 1e3 / 112 / 2]
    best_vis = min(vis, key=lambda r: r["error"]) if vis else None
    print(f"vision at 112 fps with a 2x margin (<= 4.46 ms): {best_vis['setting'] if best_vis else 'none'}")
    print(f"wrote {args.out / 'accuracy.csv'} and {args.out / 'accuracy.png'}")
    print(json.dumps({"rows": len(rows), "operating_point_100hz": points[0],
                      "operating_point_1khz": points[1],
                      "vision_2x_margin": best_vis["setting"] if best_vis else None}))
    return 0

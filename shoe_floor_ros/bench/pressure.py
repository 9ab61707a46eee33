"""``shoe-floor bench pressure``: accuracy vs time of the normal-load estimator (SFI Sec. 3.1).

Cases: a stance of synthetic frames (``--frames``, S = 4 % .. 96 %, SFI Fig. 8 pattern:
heel peak, heel + toe, toe peak) from the forward model on a fine 1 mm reference grid, PSECR
readings sampled at the 32 units with ``--noise`` relative noise, total wrench and heel/toe split
from the reference field. The estimator (one warm-started instance per configuration, as live)
runs over the stance; per configuration:

- ms/frame (per frame the best of ``--repeats`` warm-started passes over the stance, mean over
  the frames; one core),
- COP error [mm] against the reference field's COP,
- field error: relative L1 of the estimate (resampled to the 1 mm reference) vs the reference,
- peak location error [mm] (highest cell) and peak pressure ratio (estimate / reference).

Sweeps: Legendre order 1-5, cell size, section interpolation (linear / nearest), each with the
others at the default; plus, as the baseline measured in the same run, the default through the
NumPy reference of the whole per-frame estimate (``use_numba = False``: vectorised NumPy lateral
fit, LM and field), with the largest difference of the two paths' fields over the stance.
Target: <= 0.15 ms per frame at the default (the per-frame estimate in numba).

Last stdout line: JSON with ``ms_per_frame_default``, ``cop_error_mm_default`` and the rest.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time
from typing import Any

import numpy as np

from shoe_floor_ros.core.interfaces import GridField
from shoe_floor_ros.core.pressure.estimator import PressureEstimator, PressureEstimatorConfig
from shoe_floor_ros.core.pressure.model import default_grid, field_cop
from shoe_floor_ros.core.pressure.synthetic import SyntheticCase, synthetic_case, warm_up_estimator

TARGET_MS = 0.15
REFERENCE_CELL_M = 0.001


def resample_to(est: GridField, ref: GridField) -> np.ndarray:
    """The estimate's value at each reference cell centre (0 outside the estimate's contact)."""
    xs, ys = ref.grid.centres()
    g = est.grid
    ix = np.floor((xs - g.origin_x_m) / g.cell_size_m).astype(int)
    iy = np.floor((ys - g.origin_y_m) / g.cell_size_m).astype(int)
    ok = (ix >= 0) & (ix < g.nx) & (iy >= 0) & (iy < g.ny)
    out = np.zeros(ref.grid.shape)
    out[ok] = np.where(est.mask, est.values, 0.0)[iy[ok], ix[ok]]
    return out


def run_config(cases: list[SyntheticCase], cfg: PressureEstimatorConfig,
               repeats: int, keep: list[GridField] | None = None) -> dict[str, Any]:
    """The figures of one configuration; ``keep``: gets the last pass's fields."""
    grids = [default_grid(c.polygon, cfg.cell_size_m) for c in cases]
    frame_s = np.full(len(cases), np.inf)
    results = []
    for _ in range(max(repeats, 1)):
        est = PressureEstimator(cfg)
        warm_up_estimator(est)
        res = []
        for i, (c, g) in enumerate(zip(cases, grids)):
            t0 = time.perf_counter()
            res.append(est.estimate(c.polygon, c.forces, c.psecr, c.stance_fraction, grid=g))
            frame_s[i] = min(frame_s[i], time.perf_counter() - t0)
        results = res
    if keep is not None:
        keep.extend(r.field for r in results)
    # per frame the best of the passes (the machine is shared: preemption only adds time)
    best = float(frame_s.mean())
    cop, l1, peak_mm, peak_ratio = [], [], [], []
    for c, r in zip(cases, results):
        tx, ty = field_cop(c.truth)
        cop.append(1e3 * float(np.hypot(r.cop_x_m - tx, r.cop_y_m - ty)))
        ref = c.truth.values
        est_on_ref = resample_to(r.field, c.truth)
        l1.append(float(np.abs(est_on_ref - ref).sum() / ref.sum()))
        xs, ys = c.truth.grid.centres()
        i_ref = np.unravel_index(np.argmax(ref), ref.shape)
        ex, ey = r.field.grid.centres()
        i_est = np.unravel_index(np.argmax(r.field.values), r.field.values.shape)
        peak_mm.append(1e3 * float(np.hypot(ex[i_est] - xs[i_ref], ey[i_est] - ys[i_ref])))
        peak_ratio.append(float(r.field.values.max() / ref.max()))
    return {"ms_per_frame": 1e3 * best, "cop_error_mm_mean": float(np.mean(cop)),
            "cop_error_mm_max": float(np.max(cop)), "field_rel_l1_mean": float(np.mean(l1)),
            "peak_error_mm_mean": float(np.mean(peak_mm)),
            "peak_ratio_mean": float(np.mean(peak_ratio)),
            "valid": sum(r.valid for r in results), "frames": len(results)}


def stance_cases(frames: int, noise: float) -> list[SyntheticCase]:
    """Known synthetic fields over one stance (fixed seed), sampled by the PSECR layout."""
    rng = np.random.default_rng(2024)
    return [synthetic_case(float(s), cell_size_m=REFERENCE_CELL_M, noise_rel=noise, rng=rng)
            for s in np.linspace(0.04, 0.96, frames)]


def sweep_configs(default: PressureEstimatorConfig, cells: list[float]
                  ) -> list[tuple[str, PressureEstimatorConfig]]:
    """The knobs swept: Legendre order, cell size, section interpolation, fit options."""
    rows: list[tuple[str, PressureEstimatorConfig]] = [("default", default)]
    rows += [(f"order={k}", dataclasses.replace(default, legendre_order=k)) for k in (1, 2, 3, 4, 5)]
    rows += [(f"cell={c * 1e3:g}mm", dataclasses.replace(default, cell_size_m=c)) for c in cells]
    rows += [("interp=nearest", dataclasses.replace(default, section_interpolation="nearest"))]
    rows += [("refinements=0", dataclasses.replace(default, lateral_refinements=0)),
             ("tie_peaks", dataclasses.replace(default, tie_peaks=True)),
             ("fixed_sigma", dataclasses.replace(default, fit_sigma=False)),
             ("baseline_numpy", dataclasses.replace(default, use_numba=False))]
    return rows


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench pressure") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=24, help="frames over one stance")
    ap.add_argument("--repeats", type=int, default=5, help="timing passes (best per frame kept)")
    ap.add_argument("--noise", type=float, default=0.05, help="relative PSECR noise")
    ap.add_argument("--cells", type=float, nargs="*", default=[0.002, 0.003, 0.005, 0.008, 0.01])
    ap.add_argument("--quick", action="store_true", help="8 frames, 1 repeat (smoke run)")
    a = ap.parse_args(argv)
    if a.quick:
        a.frames, a.repeats = 8, 1
    if hasattr(os, "sched_setaffinity"):
        try:
            os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
        except OSError:
            pass
    cases = stance_cases(a.frames, a.noise)
    default = PressureEstimatorConfig()
    rows = sweep_configs(default, a.cells)
    out: dict[str, dict[str, Any]] = {}
    print(f"pressure estimator: {a.frames} frames over a stance, PSECR noise {a.noise:.0%}, "
          f"reference grid {REFERENCE_CELL_M * 1e3:g} mm; default cell "
          f"{default.cell_size_m * 1e3:g} mm, order {default.legendre_order}, "
          f"{default.section_interpolation} sections")
    hdr = (f"{'config':<20}{'ms/frame':>10}{'COP mm':>9}{'COP max':>9}{'field L1':>10}"
           f"{'peak mm':>9}{'peak ratio':>11}{'valid':>7}")
    print(hdr)
    print("-" * len(hdr))
    fields: dict[str, list[GridField]] = {"default": [], "baseline_numpy": []}
    for name, cfg in rows:
        r = run_config(cases, cfg, a.repeats, fields.get(name))
        out[name] = r
        print(f"{name:<20}{r['ms_per_frame']:>10.3f}{r['cop_error_mm_mean']:>9.3f}"
              f"{r['cop_error_mm_max']:>9.3f}{r['field_rel_l1_mean']:>10.3f}"
              f"{r['peak_error_mm_mean']:>9.2f}{r['peak_ratio_mean']:>11.3f}"
              f"{r['valid']:>4}/{r['frames']}", flush=True)
    d, b = out["default"], out["baseline_numpy"]
    diff = max(float(np.abs(x.values - y.values).max() / max(np.abs(y.values).max(), 1e-300))
               for x, y in zip(fields["default"], fields["baseline_numpy"]))
    summary = {
        "ms_per_frame_default": round(d["ms_per_frame"], 4),
        "cop_error_mm_default": round(d["cop_error_mm_mean"], 4),
        "cop_error_mm_max_default": round(d["cop_error_mm_max"], 4),
        "field_rel_l1_default": round(d["field_rel_l1_mean"], 4),
        "peak_error_mm_default": round(d["peak_error_mm_mean"], 3),
        "target_ms": TARGET_MS, "meets_target": d["ms_per_frame"] <= TARGET_MS,
        "ms_per_frame_numpy_baseline": round(b["ms_per_frame"], 4),
        "speedup_vs_numpy": round(b["ms_per_frame"] / d["ms_per_frame"], 3),
        "max_field_rel_diff_vs_numpy": float(f"{diff:.3g}"),
        "frames": a.frames, "noise_rel": a.noise,
        "sweep": {k: {kk: (round(vv, 4) if isinstance(vv, float) else vv) for kk, vv in v.items()}
                  for k, v in out.items()},
    }
    print(f"default: {d['ms_per_frame']:.3f} ms/frame (target <= {TARGET_MS} ms), "
          f"COP error {d['cop_error_mm_mean']:.3f} mm; NumPy baseline "
          f"{b['ms_per_frame']:.3f} ms/frame (numba {b['ms_per_frame'] / d['ms_per_frame']:.1f}x), "
          f"largest field difference numba vs NumPy {diff:.2g} of the peak")
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

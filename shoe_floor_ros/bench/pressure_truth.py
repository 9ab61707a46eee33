"""``shoe-floor bench pressure_truth``: the normal-load estimator against fields outside its
family (docs/validation.md, "Pressure").

Cases (frames from 10 % to 90 % of stance, every 20 ms):

- ``truth``: fields of the independent truth model (:mod:`shoe_floor_ros.sim.truth`, a curved
  sole rolling on a non-linear foundation: not log-normal x Legendre). PSECR units read the mean
  pressure over their 10 mm x 10 mm area (plus 0.2 N noise); the F/T inputs are the truth's
  total moments and its hindfoot / forefoot split at x = 0.12 m. The contour given to the
  estimator is the graph's no-camera stance contour (``stance``), the truth's own loaded outline
  (``outline``), that outline shifted 8 mm forward (``shifted``) or rotated by 4 deg (``rotated``);
- ``sigma_varies``: the estimator's own family but with the log-normal sigma changing within the
  stance (0.25 -> 0.6), readings at the units' true positions.

Each with sigma fitted per frame (``frame``) and held per stance (``stance``: fitted on the first
8 frames, then held: the paper's reading), against a 2 mm reference: COP error [mm], peak
location error [mm], peak pressure error [%], relative L2 error; ms/frame (one core). Total
force is not reported: the estimator rescales to the measured F_z, so it cannot fail.
Last stdout line: JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, ContactPolygon, ForceInput, GridField
from shoe_floor_ros.core.pressure.contact_frame import ContactFrame
from shoe_floor_ros.core.pressure.estimator import PressureEstimator, PressureEstimatorConfig
from shoe_floor_ros.core.pressure.model import PressureModelParams, evaluate_points
from shoe_floor_ros.core.pressure.stance_contour import (
    SoleOutlineConfig,
    outline_between,
    stance_contour,
)
from shoe_floor_ros.core.pressure.synthetic import warm_up_estimator
from shoe_floor_ros.core.psecr.layout import default_layout
from shoe_floor_ros.sim.truth.population import draw_trial
from shoe_floor_ros.sim.truth.stance import StanceTruth, simulate_stance

SPLIT_X_M = 0.12
UNIT_M = 0.01
REF_M = 0.002
CONTOURS = ("stance", "outline", "shifted", "rotated")


@dataclass
class Frame:
    polygon: ContactPolygon
    forces: ForceInput
    psecr: CalibratedPsecrFrame
    stance_fraction: float
    ref_x: np.ndarray            # reference points, shoe frame
    ref_y: np.ndarray
    ref_p: np.ndarray            # reference pressure there [Pa]


def _ref_grid(length_m: float) -> tuple[np.ndarray, np.ndarray]:
    xs = np.arange(0.5 * REF_M, length_m, REF_M)
    ys = np.arange(-0.06 + 0.5 * REF_M, 0.06, REF_M)
    gx, gy = np.meshgrid(xs, ys)
    return gx.ravel(), gy.ravel()


def _moved(poly: ContactPolygon, dx: float = 0.0, heading: float = 0.0) -> ContactPolygon:
    return ContactPolygon(poly.x_m, poly.y_m, poly.source, poly.origin_in_shoe_x_m + dx,
                          poly.origin_in_shoe_y_m, poly.heading_in_shoe_rad + heading)


def truth_frames(tr: StanceTruth, contour: str, rng: np.random.Generator) -> list[Frame]:
    lay = default_layout("left")
    ux, uy = np.asarray(lay.x_m), np.asarray(lay.y_m)
    sec = np.asarray(lay.section_index)
    outline = SoleOutlineConfig(length_m=tr.params.shape.length_m)
    rx, ry = _ref_grid(tr.params.shape.length_m)
    el = tr.elements
    out = []
    for k in range(tr.n):
        s = float(tr.t_s[k] / tr.params.stance_s)
        if not 0.1 <= s <= 0.9 or k % 2:
            continue
        fz_el = tr.element_normal_n[k]
        fz = float(fz_el.sum())
        loaded = fz_el > 0
        if fz < 50.0 or not loaded.any():
            continue
        if contour == "stance":
            poly = stance_contour(outline, s)
        else:
            x0 = max(0.0, float(el.x_m[loaded].min()) - 0.005)
            x1 = min(outline.length_m, float(el.x_m[loaded].max()) + 0.005)
            poly = outline_between(outline, x0, x1)
            if contour == "shifted":
                poly = _moved(poly, dx=0.008)
            elif contour == "rotated":
                poly = _moved(poly, heading=math.radians(4.0))
        forces = ForceInput(fz, float((el.y_m * fz_el).sum()), float(-(el.x_m * fz_el).sum()),
                            float(fz_el[el.x_m < SPLIT_X_M].sum()),
                            float(fz_el[el.x_m >= SPLIT_X_M].sum()))
        unit = tr.unit_average_pa(k, ux, uy, UNIT_M) * UNIT_M ** 2
        unit = np.maximum(unit + 0.2 * rng.standard_normal(unit.shape), 0.0)
        ps = CalibratedPsecrFrame(unit, np.zeros(unit.size, np.uint8), ux, uy, sec)
        out.append(Frame(poly, forces, ps, s, rx, ry, tr.pressure_at(k, rx, ry)))
    return out


def sigma_frames(rng: np.random.Generator, n: int = 30) -> list[Frame]:
    """The estimator's family with sigma 0.25 -> 0.6 over the stance."""
    outline = SoleOutlineConfig()
    lay = default_layout("left")
    ux, uy = np.asarray(lay.x_m), np.asarray(lay.y_m)
    sec = np.asarray(lay.section_index)
    out = []
    for s in np.linspace(0.12, 0.88, n):
        poly = stance_contour(outline, float(s))
        frame = ContactFrame.from_polygon(poly)
        l_s = frame.length_m
        sig = 0.25 + 0.35 * (s - 0.12) / 0.76
        wh = float(np.clip(1.0 - s / 0.8, 0.0, 1.0))
        fz = 700.0
        pp = PressureModelParams.from_peaks(wh * fz, (1 - wh) * fz, min(0.04, 0.4 * l_s),
                                            l_s - min(0.07, 0.4 * l_s), l_s, sig)
        rx, ry = _ref_grid(outline.length_m)
        bx, by = frame.shoe_to_contact(rx, ry)
        ref = evaluate_points(pp, frame, bx, by)
        scale = fz / max(float(ref.sum()) * REF_M ** 2, 1e-9)
        ref = ref * scale
        cx, cy = float((ref * rx).sum() / ref.sum()), float((ref * ry).sum() / ref.sum())
        bux, buy = frame.shoe_to_contact(ux, uy)
        unit = evaluate_points(pp, frame, bux, buy) * scale * UNIT_M ** 2
        unit = np.maximum(unit + 0.2 * rng.standard_normal(unit.shape), 0.0)
        forces = ForceInput(fz, cy * fz, -cx * fz, wh * fz, (1 - wh) * fz)
        out.append(Frame(poly, forces, CalibratedPsecrFrame(unit, np.zeros(unit.size, np.uint8), ux, uy,
                                                  sec), float(s), rx, ry, ref))
    return out


def _lookup(fld: GridField, frame: ContactFrame, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    bx, by = frame.shoe_to_contact(x, y)
    g = fld.grid
    ix = np.floor((bx - g.origin_x_m) / g.cell_size_m).astype(int)
    iy = np.floor((by - g.origin_y_m) / g.cell_size_m).astype(int)
    ok = (ix >= 0) & (ix < g.nx) & (iy >= 0) & (iy < g.ny)
    out = np.zeros(x.shape)
    out[ok] = np.where(fld.mask[iy[ok], ix[ok]], fld.values[iy[ok], ix[ok]], 0.0)
    return out


def run_case(frames: list[Frame], sigma_mode: str) -> dict[str, float]:
    est = PressureEstimator(PressureEstimatorConfig(sigma_mode=sigma_mode))
    warm_up_estimator(est)
    cop, peak_loc, peak_p, l2, ms = [], [], [], [], []
    prev_s = -1.0
    for f in frames:
        if f.stance_fraction < prev_s:
            est.reset()                                  # a new stance
        prev_s = f.stance_fraction
        t0 = time.perf_counter()
        r = est.estimate(f.polygon, f.forces, f.psecr, f.stance_fraction)
        ms.append(1e3 * (time.perf_counter() - t0))
        if not r.valid:
            continue
        frame = ContactFrame.from_polygon(f.polygon)
        p = _lookup(r.field, frame, f.ref_x, f.ref_y)
        ref = f.ref_p
        cx, cy = frame.contact_to_shoe(r.cop_x_m, r.cop_y_m)
        tx, ty = (ref * f.ref_x).sum() / ref.sum(), (ref * f.ref_y).sum() / ref.sum()
        cop.append(1e3 * math.hypot(float(cx) - tx, float(cy) - ty))
        ie, ir = int(np.argmax(p)), int(np.argmax(ref))
        peak_loc.append(1e3 * math.hypot(f.ref_x[ie] - f.ref_x[ir], f.ref_y[ie] - f.ref_y[ir]))
        peak_p.append(100.0 * (p[ie] / ref[ir] - 1.0))
        l2.append(float(np.linalg.norm(p - ref) / np.linalg.norm(ref)))
    def q(v: list[float], k: float) -> float:
        return float(np.percentile(v, k)) if v else float("nan")
    return {"frames": float(len(cop)), "cop_mm_p50": q(cop, 50), "cop_mm_p95": q(cop, 95),
            "peak_loc_mm_p50": q(peak_loc, 50), "peak_pressure_pct_p50": q(peak_p, 50),
            "peak_pressure_abs_pct_p50": q([abs(v) for v in peak_p], 50),
            "l2_rel_p50": q(l2, 50), "ms_per_frame": float(np.median(ms)) if ms else float("nan")}


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench pressure_truth") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    ap.add_argument("--stances", type=int, default=6, help="truth stances (test-split seeds)")
    a = ap.parse_args(argv)
    if a.stances < 1:
        ap.error("--stances must be >= 1")
    rng = np.random.default_rng(4)
    stances = [simulate_stance(draw_trial(2 * i + 1).stances[0]) for i in range(a.stances)]
    rows: dict[str, dict[str, float]] = {}
    for contour in CONTOURS:
        frames = [f for tr in stances for f in truth_frames(tr, contour, rng)]
        for mode in ("frame", "stance"):
            rows[f"truth/{contour}/sigma {mode}"] = run_case(frames, mode)
    sf = sigma_frames(rng)
    for mode in ("frame", "stance"):
        rows[f"sigma_varies/sigma {mode}"] = run_case(sf, mode)
    print(f"{'case':<32} {'frames':>6} {'COP p50':>8} {'COP p95':>8} {'peak mm':>8} "
          f"{'peak %':>7} {'|peak|%':>7} {'L2 rel':>7} {'ms/fr':>6}")
    for name, r in rows.items():
        print(f"{name:<32} {int(r['frames']):>6} {r['cop_mm_p50']:>8.1f} {r['cop_mm_p95']:>8.1f} "
              f"{r['peak_loc_mm_p50']:>8.1f} {r['peak_pressure_pct_p50']:>7.1f} "
              f"{r['peak_pressure_abs_pct_p50']:>7.1f} {r['l2_rel_p50']:>7.3f} "
              f"{r['ms_per_frame']:>6.2f}")
    out: dict[str, Any] = {k: {m: (round(v, 4) if math.isfinite(v) else None) for m, v in r.items()}
                           for k, r in rows.items()}
    print(json.dumps(out))
    return 0

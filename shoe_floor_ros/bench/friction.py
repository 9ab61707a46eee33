"""``shoe-floor bench friction``: accuracy vs time of the beam-spring friction model.

SFI Sec. 3.2 / Algorithm 1 on a synthetic full-contact footprint (0.24 m x 0.09 m,
heel + toe log-normal load, 700 N; :mod:`shoe_floor_ros.core.friction.synthetic`), mu = 0.5.
Sweeps (each against a converged reference computed in the same run):

1. beam size c (N ~ 50 ... 5000 beams): one frame at 60 % of capacity, solved from rest; error
   = relative L2 error of the friction traction f_f / c^2 sampled at the reference's beams
   (reference: c = 1.5 mm, E_thresh 1e-9 N); plus the slip-fraction difference;
2. E_thresh (``tolerance_rel``, relative to the mean beam load |F_f| / N) at N ~ 1500:
   max |f_f - f_ref| / max |f_ref| vs a 1e-10 reference;
3. Delta F_f (ramp mode, the paper's per-frame ramp; E_thresh 1e-8 so that the path dependence
   shows): error vs a 400-step ramp; and the stateful mode's sub-steps per frame on a sequence
   whose direction rotates (error vs 32 sub-steps);
4. relaxation omega and the collective step: sweeps and time to converge (90 % of capacity);
5. the live default (stateful mode) over a 100-frame loading sequence at N ~ 1500: ms/frame
   (median; the mean is printed too), force-balance error, and the same frames with the
   pure-Python reference (``backend="python"``: the same algorithm in Python loops) for the
   numba speed-up.

Writes ``friction_bench.csv`` and ``friction_bench.png`` to ``--out``. Last stdout line: JSON with
``ms_per_frame_1500_beams``, ``numba_speedup_vs_pure_python``, ``force_balance_rel_error`` and
more.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.core.friction.material import HARD_SOLE
from shoe_floor_ros.core.friction.network import BeamNetwork, build_network
from shoe_floor_ros.core.friction.solver import (
    FrictionResult,
    FrictionSolverConfig,
    StatefulFrictionSolver,
    solve_ramp_frame,
    warm_up,
)
from shoe_floor_ros.core.friction.synthetic import footprint_field

MU = 0.5
LOAD_N = 700.0
C_1500 = 0.0035
C_SWEEP = (0.019, 0.012, 0.008, 0.0055, 0.0035, 0.0025, 0.0019)
C_REF = 0.0015


def _net(c: float) -> BeamNetwork:
    return build_network(footprint_field(0.24, 0.09, c, LOAD_N, heel_fraction=0.55), HARD_SOLE)


def _demand(net: BeamNetwork, ratio: float) -> tuple[float, float]:
    cap = MU * net.total_normal_n
    return -ratio * cap / math.hypot(1, 0.15), -0.15 * ratio * cap / math.hypot(1, 0.15)


def _timed(fn: Any, repeat: int = 3) -> tuple[Any, float]:
    best, out = math.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def _traction_error(res: FrictionResult, ref: FrictionResult) -> float:
    """Relative L2 error of f_f / c^2 at the reference's beam centres (nearest coarse cell)."""
    n, g = res.network, res.network.grid
    lut = np.full(g.shape, -1, dtype=np.int64)
    lut[n.iy, n.ix] = np.arange(n.n_beams)
    ix = np.clip(np.floor((ref.network.x_m - g.origin_x_m) / g.cell_size_m).astype(int), 0, g.nx - 1)
    iy = np.clip(np.floor((ref.network.y_m - g.origin_y_m) / g.cell_size_m).astype(int), 0, g.ny - 1)
    j = lut[iy, ix]
    a = 1.0 / g.cell_area_m2
    tx = np.where(j >= 0, res.friction_x_n[np.maximum(j, 0)] * a, 0.0)
    ty = np.where(j >= 0, res.friction_y_n[np.maximum(j, 0)] * a, 0.0)
    ar = 1.0 / ref.network.grid.cell_area_m2
    rx, ry = ref.friction_x_n * ar, ref.friction_y_n * ar
    return float(np.sqrt(np.sum((tx - rx) ** 2 + (ty - ry) ** 2) / np.sum(rx**2 + ry**2)))


def _field_error(res: FrictionResult, ref: FrictionResult) -> float:
    d = np.hypot(res.friction_x_n - ref.friction_x_n, res.friction_y_n - ref.friction_y_n)
    return float(d.max() / max(np.hypot(ref.friction_x_n, ref.friction_y_n).max(), 1e-300))


def _balance(res: FrictionResult) -> float:
    """Solver's balance residual (before the stick-beam correction) / demand."""
    return res.residual_n / max(res.demand_n, 1e-300)


def _sum_balance(res: FrictionResult) -> float:
    """|sum f_f - F_f| / |F_f| of the returned state (the guarantee)."""
    return math.hypot(float(res.friction_x_n.sum()) - res.applied_x_n,
                      float(res.friction_y_n.sum()) - res.applied_y_n) / max(res.demand_n, 1e-300)


def _sequence(net: BeamNetwork, frames: int) -> list[tuple[float, float]]:
    """Loading / unloading sequence up to 95 % of capacity with a rotating direction."""
    cap = MU * net.total_normal_n
    out = []
    for k in range(frames):
        s = k / max(frames - 1, 1)
        mag = 0.95 * cap * math.sin(math.pi * s) ** 2
        ang = math.pi + 0.3 * math.sin(2 * math.pi * s)
        out.append((mag * math.cos(ang), mag * math.sin(ang)))
    return out


def _run_sequence(net: BeamNetwork, seq: list[tuple[float, float]], cfg: FrictionSolverConfig
                  ) -> tuple[list[FrictionResult], list[float]]:
    st = StatefulFrictionSolver(cfg)
    res, ts = [], []
    for fx, fy in seq:
        t0 = time.perf_counter()
        res.append(st.step(net, fx, fy, MU))
        ts.append(time.perf_counter() - t0)
    return res, ts


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench friction") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=Path("out/bench_friction"))
    ap.add_argument("--frames", type=int, default=100, help="frames of the live sequence")
    ap.add_argument("--reference-frames", type=int, default=6,
                    help="frames of that sequence also run with the pure-Python reference")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    warm_up()
    default = FrictionSolverConfig()
    rows: list[dict[str, Any]] = []

    # 1. beam size c
    ref_net = _net(C_REF)
    ref = solve_ramp_frame(ref_net, *_demand(ref_net, 0.6), MU,
                           replace(default, tolerance_rel=1e-8, ramp_step_n=1e9,
                                   max_iterations=5000))
    print(f"beam size sweep (60 % of capacity, from rest; reference c = {C_REF * 1e3:g} mm, "
          f"N = {ref_net.n_beams})")
    print(f"{'c_mm':>6} {'N':>6} {'ms':>8} {'sweeps':>7} {'traction_err':>12} {'slip_frac':>9} "
          f"{'d_slip':>7} {'balance':>9}")
    for c in C_SWEEP:
        net = _net(c)
        cfg = replace(default, ramp_step_n=1e9)
        res, dt = _timed(lambda net=net, cfg=cfg: solve_ramp_frame(net, *_demand(net, 0.6), MU, cfg))
        r = {"sweep": "cell_size", "c_mm": c * 1e3, "beams": net.n_beams, "ms": 1e3 * dt,
             "sweeps": res.iterations, "error": _traction_error(res, ref),
             "slip_fraction": res.slip_fraction,
             "d_slip": abs(res.slip_fraction - ref.slip_fraction), "balance": _balance(res)}
        rows.append(r)
        print(f"{c * 1e3:6.2f} {net.n_beams:6d} {r['ms']:8.3f} {res.iterations:7d} "
              f"{r['error']:12.3e} {res.slip_fraction:9.3f} {r['d_slip']:7.3f} {r['balance']:9.2e}")

    net = _net(C_1500)
    n1500 = net.n_beams
    # 2. E_thresh
    d09 = _demand(net, 0.6)
    tight = solve_ramp_frame(net, *d09, MU, replace(default, tolerance_n=1.0, tolerance_rel=1e-10,
                                                    ramp_step_n=1e9, max_iterations=20000))
    print(f"\nE_thresh sweep (N = {n1500}; tolerance relative to |F_f|/N; reference 1e-10)")
    print(f"{'tol_rel':>8} {'ms':>8} {'sweeps':>7} {'field_err':>10} {'balance':>9}")
    for tol in (1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-8):
        cfg = replace(default, tolerance_n=1.0, tolerance_rel=tol, ramp_step_n=1e9,
                      max_iterations=20000)
        res, dt = _timed(lambda cfg=cfg: solve_ramp_frame(net, *d09, MU, cfg))
        r = {"sweep": "tolerance", "tolerance_rel": tol, "beams": n1500, "ms": 1e3 * dt,
             "sweeps": res.iterations, "error": _field_error(res, tight), "balance": _balance(res)}
        rows.append(r)
        print(f"{tol:8.0e} {r['ms']:8.3f} {res.iterations:7d} {r['error']:10.3e} {r['balance']:9.2e}")

    # 3. Delta F_f (paper's per-frame ramp)
    dem = math.hypot(*d09)
    fine = solve_ramp_frame(net, *d09, MU, replace(default, ramp_step_n=dem / 400,
                                                   max_ramp_steps=400, tolerance_rel=1e-9))
    print(f"\nramp step sweep (per-frame ramp, N = {n1500}, |F_f| = {dem:.0f} N; "
          "E_thresh 1e-8; reference 400 steps)")
    print(f"{'steps':>6} {'dF_N':>8} {'ms':>8} {'sweeps':>7} {'field_err':>10}")
    for steps in (1, 2, 5, 10, 20, 50, 100):
        cfg = replace(default, ramp_step_n=dem / steps * (1 + 1e-12), max_ramp_steps=400,
                      tolerance_rel=1e-8)
        res, dt = _timed(lambda cfg=cfg: solve_ramp_frame(net, *d09, MU, cfg),
                         repeat=3 if steps <= 20 else 1)
        r = {"sweep": "ramp_steps", "steps": steps, "dF_n": dem / steps, "beams": n1500,
             "ms": 1e3 * dt, "sweeps": res.iterations, "error": _field_error(res, fine)}
        rows.append(r)
        print(f"{steps:6d} {dem / steps:8.2f} {r['ms']:8.3f} {res.iterations:7d} {r['error']:10.3e}")

    # 3b. sub-steps of the stateful mode on a sequence whose direction rotates (path dependence)
    seq = _sequence(net, args.frames)
    tight_cfg = replace(default, tolerance_rel=1e-8)
    ref_seq, _ = _run_sequence(net, seq, replace(tight_cfg, substeps=32))
    print(f"\nstateful sub-steps ({args.frames}-frame sequence, rotating direction; E_thresh 1e-8; "
          "reference 32 sub-steps)")
    print(f"{'substeps':>8} {'ms_med':>8} {'field_err_max':>13}")
    for sub in (1, 2, 4, 8):
        sres, sts = _run_sequence(net, seq, replace(tight_cfg, substeps=sub))
        err = max(_field_error(a, b) for a, b in zip(sres, ref_seq, strict=True)
                  if not b.global_slip and b.demand_n > 1.0)
        r = {"sweep": "substeps", "substeps": sub, "beams": n1500,
             "ms": 1e3 * float(np.median(sts)), "error": err}
        rows.append(r)
        print(f"{sub:8d} {r['ms']:8.3f} {err:13.3e}")

    # 4. relaxation and collective step
    d95 = _demand(net, 0.9)
    print(f"\nrelaxation sweep (N = {n1500}: one frame at 90 % of capacity from rest; and the "
          f"{args.frames}-frame stateful sequence)")
    print(f"{'omega':>6} {'collective':>10} {'ms_frame':>9} {'sweeps':>7} {'seq_ms_med':>10} "
          f"{'seq_sweeps':>10}")
    for col in (True, False):
        for om in (0.8, 1.0, 1.2, 1.3, 1.5, 1.7, 1.9):
            cfg = replace(default, relaxation=om, collective=col, ramp_step_n=1e9,
                          max_iterations=5000)
            res, dt = _timed(lambda cfg=cfg: solve_ramp_frame(net, *d95, MU, cfg))
            sres, sts = _run_sequence(net, seq, replace(cfg, max_iterations=default.max_iterations))
            r = {"sweep": "relaxation", "omega": om, "collective": col, "beams": n1500,
                 "ms": 1e3 * dt, "sweeps": res.iterations, "seq_ms": 1e3 * float(np.median(sts)),
                 "seq_sweeps": float(np.mean([x.iterations for x in sres]))}
            rows.append(r)
            print(f"{om:6.2f} {col!s:>10} {r['ms']:9.2f} {res.iterations:7d} {r['seq_ms']:10.3f} "
                  f"{r['seq_sweeps']:10.1f}")

    # 5. live default, numba vs the pure-Python reference (same frames, same algorithm)
    res_nb, ts_nb = _run_sequence(net, seq, default)
    k = min(args.reference_frames, len(seq))
    k0 = len(seq) // 3                          # frames with partial slip
    timed = seq[k0:k0 + k]
    st_nb = StatefulFrictionSolver(default)
    st_py = StatefulFrictionSolver(replace(default, backend="python"))
    t_nb = t_py = 0.0
    agree = 0.0
    for fx, fy in seq[:k0]:                     # same state for both before timing
        st_nb.step(net, fx, fy, MU)
        st_py._keys, st_py._dx, st_py._dy = st_nb._keys, st_nb._dx.copy(), st_nb._dy.copy()
        st_py._f_prev, st_py._cell_size_m = st_nb._f_prev, st_nb._cell_size_m
    for fx, fy in timed:
        t0 = time.perf_counter()
        a = st_nb.step(net, fx, fy, MU)
        t1 = time.perf_counter()
        b = st_py.step(net, fx, fy, MU)
        t2 = time.perf_counter()
        t_nb += t1 - t0
        t_py += t2 - t1
        agree = max(agree, float(np.max(np.abs(a.friction_x_n - b.friction_x_n))))
    ms = 1e3 * float(np.median(ts_nb))          # robust on a shared machine; mean also shown
    ms_mean = 1e3 * float(np.mean(ts_nb))
    speedup = t_py / max(t_nb, 1e-12)
    balance = max(_sum_balance(r) for r in res_nb if not r.global_slip and r.demand_n > 1.0)
    solver_res = max(_balance(r) for r in res_nb if not r.global_slip and r.demand_n > 1.0)
    slip_max = max(r.slip_fraction for r in res_nb if not r.global_slip)
    print(f"\nlive default (stateful, omega {default.relaxation}, E_thresh "
          f"min({default.tolerance_n:g} N, {default.tolerance_rel:g} |F_f|/N), collective "
          f"{default.collective}), N = {n1500}, "
          f"{len(seq)} frames up to 95 % of capacity (max slip fraction {slip_max:.2f})")
    print(f"  ms/frame median {ms:.3f}  mean {ms_mean:.3f}  p95 {1e3 * float(np.percentile(ts_nb, 95)):.3f}  "
          f"max {1e3 * max(ts_nb):.3f}  sweeps mean "
          f"{np.mean([r.iterations for r in res_nb]):.1f}  all converged "
          f"{all(r.converged for r in res_nb)}")
    print(f"  force balance max rel error {balance:.2e} (solver residual before the stick-beam "
          f"correction {solver_res:.2e})")
    print(f"  numba {1e3 * t_nb / k:.3f} ms/frame vs the pure-Python reference {1e3 * t_py / k:.1f} "
          f"ms/frame on {k} frames: x{speedup:.0f} (max |diff| {agree:.1e} N)")

    with (args.out / "friction_bench.csv").open("w", newline="") as fh:
        keys = sorted({k for r in rows for k in r})
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    _plot(rows, args.out / "friction_bench.png")
    print(f"\nwrote {args.out / 'friction_bench.csv'} and {args.out / 'friction_bench.png'}")
    print(json.dumps({
        "ms_per_frame_1500_beams": round(ms, 4), "mean_ms_per_frame_1500_beams": round(ms_mean, 4),
        "beams": n1500,
        "numba_speedup_vs_pure_python": round(speedup, 1),
        "force_balance_rel_error": float(f"{balance:.3e}"),
        "solver_residual_rel": float(f"{solver_res:.3e}"),
        "numba_pure_python_max_diff_n": float(f"{agree:.3e}"),
        "p95_ms_per_frame_1500_beams": round(1e3 * float(np.percentile(ts_nb, 95)), 4),
        "targets_met": bool(ms <= 2.0 and speedup >= 30.0),
    }))
    return 0


def _plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 8))
    cs = [r for r in rows if r["sweep"] == "cell_size"]
    a = ax[0, 0]
    a.loglog([r["beams"] for r in cs], [r["error"] for r in cs], "o-", label="traction error")
    a.set_xlabel("beams N")
    a.set_ylabel("rel. L2 traction error")
    b = a.twinx()
    b.loglog([r["beams"] for r in cs], [r["ms"] for r in cs], "s--", color="C1", label="ms")
    b.set_ylabel("ms per frame (from rest)")
    a.set_title("beam size c")
    for key, axi, title in (("tolerance", ax[0, 1], "E_thresh (x |F_f| / N)"),
                            ("ramp_steps", ax[1, 0], "ramp steps (Delta F_f)")):
        rr = [r for r in rows if r["sweep"] == key]
        axi.loglog([r["ms"] for r in rr], [max(r["error"], 1e-16) for r in rr], "o-")
        for r in rr:
            axi.annotate(f"{r.get('tolerance_rel', r.get('steps')):g}",
                         (r["ms"], max(r["error"], 1e-16)), fontsize=7)
        axi.set_xlabel("ms per frame")
        axi.set_ylabel("max field error (rel.)")
        axi.set_title(title)
    rl = [r for r in rows if r["sweep"] == "relaxation"]
    a = ax[1, 1]
    for col, m in ((True, "o-"), (False, "s--")):
        rr = [r for r in rl if r["collective"] == col]
        a.plot([r["omega"] for r in rr], [r["seq_ms"] for r in rr], m,
               label=f"stateful seq, collective={col}")
    a.set_xlabel("relaxation omega")
    a.set_ylabel("ms per frame (stateful sequence)")
    a.legend(fontsize=8)
    a.set_title("relaxation")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)

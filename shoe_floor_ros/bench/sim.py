"""``shoe-floor bench sim``: simulator cost vs declared effects, and each effect's knob as
error vs time (heel-contact step, wear cap, pressure grid). Last stdout line: one JSON object.

Figures: ``ms_per_simulated_second`` (no camera / with camera) = wall time of run + bag write per
simulated second, one foot; ``cost_by_effects`` for growing effect sets (the baseline is the
gait alone, measured in the same run).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.sim.bagout import write_bag
from shoe_floor_ros.sim.heel_contact import HeelSlipParams, simulate_heel_slip
from shoe_floor_ros.sim.pipeline import run_scene
from shoe_floor_ros.sim.scene import parse_scene
from shoe_floor_ros.sim.wear import WearParams, simulate_wear

SETS: list[tuple[str, dict[str, Any], list[Any]]] = [
    ("gait only", {}, []),
    ("+pressure", {}, [{"pressure": {"cell_size_m": 0.01}}]),
    ("+ft+psecr", {"ft": {}, "psecr": {}}, [{"pressure": {"cell_size_m": 0.01}}]),
    ("+friction", {"ft": {}, "psecr": {}}, [{"pressure": {"cell_size_m": 0.01}}, "friction"]),
    ("+noise+faults", {"ft": {}, "psecr": {}},
     [{"pressure": {"cell_size_m": 0.01}}, "friction", "sensor_noise", "packet_faults"]),
    ("+camera", {"ft": {}, "psecr": {}, "camera": {"noise_std": 0.0}},
     [{"pressure": {"cell_size_m": 0.01}}, "friction", "sensor_noise", "packet_faults"]),
]


def _timed(f: Any, repeat: int) -> tuple[float, Any]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def cost_by_effects(steps: int, repeat: int) -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, (label, sensors, effects) in enumerate(SETS):
            sc = parse_scene({"name": f"bench{k}", "steps": steps, "gait": {"kind": "delayed_slip"},
                              "floor": {"contaminant": "soap"}, "sensors": sensors,
                              "effects": effects}, "bench")
            run_scene(sc)    # warm-up (numba caches, imports)
            counter = [0]

            def once(sc: Any = sc, k: int = k, counter: list[int] = counter) -> Any:
                counter[0] += 1
                res = run_scene(sc)
                write_bag(res, Path(tmp) / f"b{k}_{counter[0]}")
                return res

            dt, res = _timed(once, repeat)
            sim_s = float(res.products["left"]["kinematics"].t_s[-1])
            rows.append({"effects": label, "order": res.order, "wall_s": dt,
                         "ms_per_simulated_second": 1e3 * dt / sim_s})
    return rows


def heel_knob(repeat: int) -> list[dict[str, float]]:
    ref = simulate_heel_slip(HeelSlipParams(cof_a=0.1, cm_velocity_m_s=1.81, dt_s=1e-5))
    rows = []
    for dt in (1e-5, 3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2):
        p = HeelSlipParams(cof_a=0.1, cm_velocity_m_s=1.81, dt_s=dt)
        t, r = _timed(lambda p=p: simulate_heel_slip(p), repeat)
        rows.append({"dt_s": dt, "time_ms": 1e3 * t,
                     "disp_error_m": abs(r.final_displacement_m - ref.final_displacement_m),
                     "peak_force_n": float(r.normal_force_n.max())})
    return rows


def wear_knob(repeat: int) -> list[dict[str, float]]:
    ref = simulate_wear(WearParams(sliding_distance_m=10000.0, max_wear_per_iteration_m=0.0125e-3))
    rows = []
    for cap in (0.025e-3, 0.05e-3, 0.1e-3, 0.2e-3, 0.5e-3, 1e-3, 5e-3):
        p = WearParams(sliding_distance_m=10000.0, max_wear_per_iteration_m=cap)
        t, r = _timed(lambda p=p: simulate_wear(p), repeat)
        rows.append({"cap_mm": cap * 1e3, "iterations": r.iterations, "time_ms": 1e3 * t,
                     "max_error_mm": 1e3 * float(np.abs(r.wear_m - ref.wear_m).max()),
                     "worn_area_cm2": 1e4 * r.worn_area_m2(0.1e-3)})
    return rows


def grid_knob(repeat: int) -> list[dict[str, float]]:
    def run(c: float) -> Any:
        sc = parse_scene({"name": "g", "steps": 1, "sensors": {"ft": {}},
                          "effects": [{"pressure": {"cell_size_m": c}}]}, "bench")
        return run_scene(sc).products["left"]

    def cop(p: Any) -> np.ndarray:
        ft = p["ft"].total
        m = ft[:, 2] > 50
        return np.where(m, -ft[:, 4] / np.maximum(ft[:, 2], 1e-9), 0.0)

    ref = cop(run(0.001))
    rows = []
    for c in (0.002, 0.005, 0.01, 0.02):
        t, p = _timed(lambda c=c: run(c), repeat)
        rows.append({"cell_size_mm": c * 1e3, "time_ms": 1e3 * t,
                     "cop_error_mm": 1e3 * float(np.abs(cop(p) - ref).max())})
    return rows


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench sim") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__)
    ap.add_argument("--steps", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args(argv)
    costs = cost_by_effects(a.steps, a.repeat)
    base = costs[0]["ms_per_simulated_second"]
    print("cost by declared effects (1 foot, delayed slip, run + bag write)")
    print(f"{'effects':<16}{'ms/sim s':>12}{'x gait only':>13}  stages")
    for r in costs:
        print(f"{r['effects']:<16}{r['ms_per_simulated_second']:>12.1f}"
              f"{r['ms_per_simulated_second'] / base:>13.1f}  {' -> '.join(r['order'])}")
    heel = heel_knob(a.repeat)
    print("\nheel_contact: integration step (ref dt 1e-5 s), displacement 400 ms after HS")
    print(f"{'dt_s':>10}{'time ms':>10}{'error mm':>10}{'peak F N':>10}")
    for r in heel:
        print(f"{r['dt_s']:>10.0e}{r['time_ms']:>10.2f}{1e3 * r['disp_error_m']:>10.3f}"
              f"{r['peak_force_n']:>10.0f}")
    wear = wear_knob(a.repeat)
    print("\nwear: max wear per iteration (ref cap 0.0125 mm), 10 km")
    print(f"{'cap mm':>8}{'iters':>7}{'time ms':>10}{'max err mm':>12}{'worn cm2':>10}")
    for r in wear:
        print(f"{r['cap_mm']:>8.3f}{r['iterations']:>7d}{r['time_ms']:>10.2f}"
              f"{r['max_error_mm']:>12.4f}{r['worn_area_cm2']:>10.2f}")
    grid = grid_knob(a.repeat)
    print("\npressure: grid cell size (ref 1 mm), max COP error over the stance")
    print(f"{'cell mm':>8}{'time ms':>10}{'COP err mm':>12}")
    for r in grid:
        print(f"{r['cell_size_mm']:>8.1f}{r['time_ms']:>10.1f}{r['cop_error_mm']:>12.3f}")
    no_cam = next(r for r in costs if r["effects"] == "+noise+faults")
    cam = next(r for r in costs if r["effects"] == "+camera")
    print(json.dumps({
        "ms_per_simulated_second": {"no_camera": round(no_cam["ms_per_simulated_second"], 2),
                                    "with_camera": round(cam["ms_per_simulated_second"], 2)},
        "cost_by_effects_ms_per_sim_s": {r["effects"]: round(r["ms_per_simulated_second"], 2)
                                         for r in costs},
        "heel_dt": [{k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.items()}
                    for r in heel],
        "wear_cap": [{k: (round(v, 6) if isinstance(v, float) else v) for k, v in r.items()}
                     for r in wear],
        "pressure_grid": [{k: round(v, 4) for k, v in r.items()} for r in grid],
    }))
    return 0

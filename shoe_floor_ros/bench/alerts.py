"""``shoe-floor bench alerts``: what the slip-alert knobs cost in alert delay and false alarms.

The alert an assistive device acts on trades speed for reliability: every debounce sample adds a
sample period before the device hears of a slip, and fewer samples or looser rules let noise
through as false onsets. Simulated soap walking (the committed scenes ``delayed_slip_soap`` and
``slip_and_stop_soap``, ``--steps`` stances each, camera off) at two sensor-noise levels runs
through the offline pressure + slip stages (the graph's core) for each setting of
``alerts.debounce_samples``, ``unloading_fraction`` and ``alerts.decision``, and is scored
against the simulator's truth (:mod:`shoe_floor_ros.report.scoring`):

* detected / missed true slips, false onsets (an onset where the truth has no slip: before the
  onset in the near-cone ramp, after the slip at 0.9 mu, at toe-off);
* onset delay *as seen*: the sample that completed the debounce (``decided_ns``) - the true
  start, i.e. what the device waits at best (transport comes on top: ``bench latency``); and
  the trigger stamp's delay (where the condition began);
* CPU per frame of the slip stage (the knobs cost no compute; the model does).

Baseline in the same run: the default configuration (``config/graph.yaml``). Last line: JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

SCENES = ("delayed_slip_soap", "slip_and_stop_soap")
NOISE_FORCE_STD_N = (0.5, 3.0)
DEFAULT = {"alerts.debounce_samples": 2, "unloading_fraction": 0.3, "alerts.decision": "model"}
SWEEP: tuple[dict[str, Any], ...] = (
    *({"alerts.debounce_samples": d, "unloading_fraction": u, "alerts.decision": "model"}
      for d in (1, 2, 3) for u in (0.0, 0.3)),
    {"alerts.debounce_samples": 2, "unloading_fraction": 0.3, "alerts.decision": "any"},
    {"alerts.debounce_samples": 2, "unloading_fraction": 0.3, "alerts.decision": "majority"},
)


def _scene_bag(name: str, steps: int, force_std_n: float, out: Path) -> Path:
    from shoe_floor_ros.sim.bagout import write_bag
    from shoe_floor_ros.sim.pipeline import run_scene
    from shoe_floor_ros.sim.scene import parse_scene, resolve_scene_path

    path = resolve_scene_path(name)
    data = yaml.safe_load(path.read_text())
    data["steps"] = steps
    data["sensors"].pop("camera", None)
    effects = []
    for e in data["effects"]:
        if isinstance(e, dict) and "sensor_noise" in e:
            scale = force_std_n / 0.5
            e = {"sensor_noise": {"force_std_n": force_std_n, "torque_std_n_m": 0.01 * scale,
                                  "psecr_std_n": 0.1 * scale}}
        effects.append(e)
    data["effects"] = effects
    bag = out / f"{name}_{steps}_{force_std_n:g}"
    write_bag(run_scene(parse_scene(data, str(path))), bag)
    return bag


def _truth(bag: Path) -> tuple[np.ndarray, np.ndarray]:
    from shoe_floor_ros.bag.reader import BagReader
    from shoe_floor_ros.core.timebase import stamp_to_ns

    with BagReader(bag) as rd:
        msgs = [rd.decode(m) for m in rd.messages(["/left/truth/slip"])]
    return (np.array([stamp_to_ns(m.header.stamp) for m in msgs]) / 1e9,
            np.array([bool(m.global_slip) for m in msgs]))


def _run(bag: Path, overrides: dict[str, Any]) -> tuple[list[Any], float]:
    from shoe_floor_ros.config import load_params_file
    from shoe_floor_ros.core.friction.floors import floor_overrides
    from shoe_floor_ros.offline.pipeline import Pipeline
    from shoe_floor_ros.offline.stages import build_stages
    from shoe_floor_ros.resources import config_file

    params = load_params_file(config_file("graph.yaml"))
    fqn = "/left/slip_predictor"
    params[fqn] = {**params.get(fqn, {}), **floor_overrides("soap", ["left"])[fqn], **overrides}
    stages = build_stages(params, ["left"], ["pressure", "slip"])
    pipe = Pipeline(stages)
    pipe.run_bag(bag, progress=False)
    pipe.finish(None)           # the fused detector's alerts of the record come at its end
    slip = next(s for s in stages if s.name == "slip_left")
    return slip.alerts, 1e3 * slip.proc.solve_s / max(len(slip.frames), 1)   # solve per solved frame


def _score(eps: list[Any], alerts: list[Any]) -> dict[str, Any]:
    from shoe_floor_ros.report import scoring

    seen = [{"type": a.type, "stamp_s": (a.decided_ns or a.stamp_ns) / 1e9} for a in alerts]
    trig = [{"type": a.type, "stamp_s": a.stamp_ns / 1e9} for a in alerts]
    s_seen = scoring.scores("left", eps, seen)[0]
    s_trig = scoring.scores("left", eps, trig)[0]
    return {"episodes": s_seen["true_episodes"], "detected": s_seen["detected"],
            "false_onsets": s_seen["false_onsets"],
            "seen_delay_ms_median": s_seen["onset_delay_ms_median"],
            "seen_delay_ms_max": s_seen["onset_delay_ms_max"],
            "trigger_delay_ms_median": s_trig["onset_delay_ms_median"],
            "termination_delay_ms_median": s_seen["termination_delay_ms_median"]}


def _label(cfg: dict[str, Any]) -> str:
    return (f"debounce {cfg['alerts.debounce_samples']}, unloading {cfg['unloading_fraction']:g}, "
            f"{cfg['alerts.decision']}")


def run_sweep(steps: int, sweep: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (scene, noise level, setting)."""
    from shoe_floor_ros.report import scoring

    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for name in SCENES:
            for noise in NOISE_FORCE_STD_N:
                bag = _scene_bag(name, steps, noise, Path(tmp))
                eps = scoring.episodes(*_truth(bag))
                for cfg in sweep:
                    alerts, ms = _run(bag, cfg)
                    rows.append({"scene": name, "force_noise_n": noise, **cfg,
                                 "setting": _label(cfg), **_score(eps, alerts),
                                 "slip_solve_ms_per_frame": round(ms, 3)})
    return rows


def per_setting(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Totals over scenes and noise levels: detected, episodes, false onsets, worst seen delay."""
    out: dict[str, dict[str, Any]] = {}
    for r in rows:
        s = out.setdefault(r["setting"], {"detected": 0, "episodes": 0, "false_onsets": 0,
                                          "worst_seen_delay_ms": float("nan"), "cfg": {
                                              k: r[k] for k in DEFAULT}})
        s["detected"] += r["detected"]
        s["episodes"] += r["episodes"]
        s["false_onsets"] += r["false_onsets"]
        if r["seen_delay_ms_max"] != "":
            s["worst_seen_delay_ms"] = float(np.nanmax([s["worst_seen_delay_ms"], r["seen_delay_ms_max"]]))
    return out


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench alerts") -> int:
    p = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", type=int, default=4, help="stances per scene")
    p.add_argument("--quick", action="store_true", help="default setting and debounce 1 only")
    args = p.parse_args(argv)
    sweep = [DEFAULT, SWEEP[0]] if args.quick else list(SWEEP)
    t_start = time.monotonic()
    rows = run_sweep(args.steps, sweep)
    print(f"{prog}: slip alerts vs the simulator's truth, {args.steps} stances per scene, soap COF 0.1")
    print(f"{'scene':<19} {'noise N':>7} {'setting':<36} {'found':>6} {'false':>5} {'seen p50':>9} "
          f"{'seen max':>9} {'trigger p50':>11} {'term p50':>9} {'solve ms':>8}")

    def fmt(v: Any, w: int) -> str:
        return f"{v:>{w}.1f}" if isinstance(v, float) else f"{v!s:>{w}}"

    for r in rows:
        print(f"{r['scene']:<19} {r['force_noise_n']:>7.1f} {r['setting']:<36} "
              f"{r['detected']:>3d}/{r['episodes']:<2d} {r['false_onsets']:>5d} "
              f"{fmt(r['seen_delay_ms_median'], 9)} {fmt(r['seen_delay_ms_max'], 9)} "
              f"{fmt(r['trigger_delay_ms_median'], 11)} {fmt(r['termination_delay_ms_median'], 9)} "
              f"{r['slip_solve_ms_per_frame']:>8.3f}")
    by_setting = per_setting(rows)
    print("per setting, all scenes and noise levels:")
    for label, s in by_setting.items():
        worst = s["worst_seen_delay_ms"]
        mark = "  <- default" if label == _label(DEFAULT) else ""
        print(f"  {label:<36} found {s['detected']}/{s['episodes']}, false onsets {s['false_onsets']}, "
              f"worst seen delay {worst:.0f} ms{mark}")
    d = by_setting[_label(DEFAULT)]
    fast = by_setting[_label(SWEEP[0])]
    print(f"wall time {time.monotonic() - t_start:.1f} s")
    print(json.dumps({
        "default_detected": d["detected"], "default_episodes": d["episodes"],
        "default_false_onsets": d["false_onsets"],
        "default_worst_seen_delay_ms": d["worst_seen_delay_ms"],
        "debounce1_no_unloading_false_onsets": fast["false_onsets"],
        "debounce1_no_unloading_worst_seen_delay_ms": fast["worst_seen_delay_ms"],
        "settings": len(by_setting), "runs": len(rows)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))

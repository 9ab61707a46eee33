"""``shoe-floor bench rcof``: offline RCOF + gait events over a long real recording, x real time.

The recording: the left foot of the Rajagopal et al. (2016) OpenSim walking trial
(shared/data/gait, 2000 Hz, imported with ``shoe_floor_ros.gaitdata.importer``) tiled to
``--minutes`` of walking. Measured in the same run: the vectorised offline analysis
(:func:`~shoe_floor_ros.core.rcof.offline.analyze_record`: gated RCOF, numba event state machine,
per-step summaries), the same with the 20 Hz zero-lag filter, and the baseline, the streaming
monitor of the live node fed sample by sample (pure Python per sample; best of ``--repeat`` as
the offline runs, on the first ``--stream-seconds`` and scaled to the recording's length).
Optionally (``--bag-seconds``) the whole ``analyze`` pipeline over an MCAP bag, bag decoding
included. Last stdout line: one JSON object.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.core.rcof.offline import analyze_record
from shoe_floor_ros.core.timebase import s_to_ns_array
from shoe_floor_ros.resources import gait_data_dir

DATA = gait_data_dir() / "raw" / "opensim_rajagopal_grf_walk.mot"
TARGET_X = 1000.0


def long_recording(minutes: float) -> tuple[np.ndarray, np.ndarray]:
    """(t_s, F[n,3]) of the real trial's left foot, tiled."""
    from shoe_floor_ros.gaitdata.importer import load

    rec = load(DATA)
    f = rec.feet["left"]
    dt = 1.0 / rec.sample_rate_hz
    reps = max(1, int(np.ceil(minutes * 60.0 / (len(f) * dt))))
    big = np.tile(f, (reps, 1))
    return np.arange(len(big)) * dt, big


def best_of(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return float(best)


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench rcof") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=10.0, help="length of the tiled recording")
    ap.add_argument("--repeat", type=int, default=3, help="best of N runs")
    ap.add_argument("--stream-seconds", type=float, default=30.0,
                    help="length fed to the streaming baseline (its rate is extrapolated per sample)")
    ap.add_argument("--bag-seconds", type=float, default=20.0, help="bag for the analyze pipeline (0: skip)")
    ap.add_argument("--cutoff-hz", type=float, default=20.0, help="filter cut-off for the real-data table")
    ap.add_argument("--no-real-data-table", dest="real_data_table", action="store_false",
                    help="skip the per-trial filter-effect table")
    a = ap.parse_args(argv)
    if not DATA.is_file():
        print(f"{prog}: {DATA} not found")
        return 2
    t, f = long_recording(a.minutes)
    fs = 1.0 / (t[1] - t[0])
    dur = float(t[-1] - t[0] + 1.0 / fs)
    cfg = RcofMonitorConfig()
    t_ns = s_to_ns_array(t)
    analyze_record(t_ns[:5000], f[:5000, 0], f[:5000, 1], f[:5000, 2], cfg)   # numba compile / cache
    res = analyze_record(t_ns, f[:, 0], f[:, 1], f[:, 2], cfg)
    wall_off = best_of(lambda: analyze_record(t_ns, f[:, 0], f[:, 1], f[:, 2], cfg), a.repeat)
    cfg_f = RcofMonitorConfig(offline_cutoff_hz=20.0)
    wall_filt = best_of(lambda: analyze_record(t_ns, f[:, 0], f[:, 1], f[:, 2], cfg_f), a.repeat)
    n_stream = min(len(t), int(a.stream_seconds * fs))

    def stream() -> None:
        m = RcofMonitor(cfg)
        for i in range(n_stream):
            m.update(int(t_ns[i]), f[i, 0], f[i, 1], f[i, 2])

    # best of --repeat like the offline runs; timed on the first --stream-seconds and scaled to
    # the whole recording (its cost per sample does not depend on the length)
    wall_stream = best_of(stream, a.repeat) * len(t) / n_stream
    x_off, x_filt, x_stream = dur / wall_off, dur / wall_filt, dur / wall_stream
    rows = [("offline (vectorised + numba events)", wall_off, x_off),
            ("offline + 20 Hz zero-lag filter", wall_filt, x_filt),
            ("streaming monitor (baseline, per sample)", wall_stream, x_stream)]
    out = {"x_realtime": round(x_off, 1), "x_realtime_filtered": round(x_filt, 1),
           "x_realtime_streaming": round(x_stream, 1), "speedup_vs_streaming": round(x_off / x_stream, 1),
           "samples": len(t), "duration_s": round(dur, 3), "sample_rate_hz": round(fs, 3),
           "steps": len(res.steps), "samples_per_s": round(len(t) / wall_off),
           "target_x_realtime": TARGET_X, "meets_target": bool(x_off >= TARGET_X)}
    table = _filter_table(a.cutoff_hz) if a.real_data_table else []
    if a.bag_seconds > 0:
        out.update(_bench_pipeline(t, f, fs, a.bag_seconds))
        rows.append(("analyze pipeline over an MCAP bag (decode incl.)", out["pipeline_wall_s"],
                     out["x_realtime_pipeline"]))
    print(f"RCOF benchmark: {dur:.1f} s of real walking (left foot, {fs:.0f} Hz, {len(t)} samples, "
          f"{len(res.steps)} steps)")
    print(f"{'method':52s} {'wall [s]':>10s} {'x real time':>12s}")
    for name, w, x in rows:
        print(f"{name:52s} {w:10.4f} {x:12.1f}")
    print(f"target >= {TARGET_X:.0f}x real time: {'met' if out['meets_target'] else 'NOT met'}")
    if table:
        print(f"\nfilter effect on real data ({a.cutoff_hz:g} Hz Butterworth, order 2; complete stances):")
        print(f"{'trial':30s} {'foot':5s} {'WA raw':>7s} {'WA 0lag':>7s} {'WA caus':>7s} "
              f"{'ST raw':>7s} {'ST 0lag':>7s} {'ST caus':>7s} {'dHS 0lag ms':>11s} {'dHS caus ms':>11s}")
        for r in table:
            print(f"{r['trial']:30s} {r['foot']:5s} {r['wa_raw']:7.3f} {r['wa_zero_lag']:7.3f} "
                  f"{r['wa_causal']:7.3f} {r['st_raw']:7.3f} {r['st_zero_lag']:7.3f} {r['st_causal']:7.3f} "
                  f"{r['dhs_zero_lag_ms']:11.1f} {r['dhs_causal_ms']:11.1f}")
        wa = np.array([[r["wa_raw"], r["wa_zero_lag"], r["wa_causal"]] for r in table])
        out["filter_wa_mean_raw"] = round(float(wa[:, 0].mean()), 4)
        out["filter_wa_mean_zero_lag"] = round(float(wa[:, 1].mean()), 4)
        out["filter_wa_mean_causal"] = round(float(wa[:, 2].mean()), 4)
        out["filter_wa_max_drop"] = round(float((wa[:, 0] - wa[:, 1]).max()), 4)
    print(json.dumps(out))
    return 0


def _bench_pipeline(t: np.ndarray, f: np.ndarray, fs: float, seconds: float) -> dict:
    from shoe_floor_ros.gaitdata.importer import Recording, write_bag
    from shoe_floor_ros.offline.pipeline import Pipeline
    from shoe_floor_ros.offline.stages.rcof import build

    n = min(len(t), int(seconds * fs))
    with tempfile.TemporaryDirectory() as d:
        bag = Path(d) / "bench_bag"
        write_bag(Recording(t[:n], {"left": f[:n]}, "bench"), bag)
        t0 = time.perf_counter()
        pipe = Pipeline(build({}, ["left"]))
        pipe.run_bag(bag, progress=False)
        pipe.finish(Path(d) / "out")
        wall = time.perf_counter() - t0
    return {"pipeline_wall_s": round(wall, 4), "x_realtime_pipeline": round(n / fs / wall, 1)}


def _filter_table(cutoff_hz: float) -> list[dict]:
    """Per complete stance of every shared/data/gait trial: peak RCOF in weight acceptance (WA) and
    over stance (ST), raw / zero-lag / causal, and the heel-strike shift of the filtered signal."""
    from shoe_floor_ros.gaitdata.importer import load

    rows = []
    raw_dir = DATA.parent
    for path in sorted(raw_dir.glob("*.mot")) + sorted(raw_dir.glob("*.c3d")):
        rec = load(path)
        for foot, f in sorted(rec.feet.items()):
            res = {}
            for mode, cfg in (("raw", RcofMonitorConfig()),
                              ("zero_lag", RcofMonitorConfig(offline_cutoff_hz=cutoff_hz)),
                              ("causal", RcofMonitorConfig(online_cutoff_hz=cutoff_hz))):
                fm = {"raw": "none", "zero_lag": "offline", "causal": "online"}[mode]
                res[mode] = [s for s in analyze_record(s_to_ns_array(rec.t_s), f[:, 0], f[:, 1], f[:, 2],
                                                       cfg, fm).steps
                             if not s.partial]
            for s in res["raw"]:
                def match(lst: list, s=s) -> Any:  # type: ignore[no-untyped-def]
                    return min(lst, key=lambda x: abs(x.heel_strike_ns - s.heel_strike_ns))
                z, c = match(res["zero_lag"]), match(res["causal"])
                wa = "peak_rcof_weight_acceptance"
                rows.append({"trial": path.stem[:30], "foot": foot,
                             "wa_raw": getattr(s, wa), "wa_zero_lag": getattr(z, wa),
                             "wa_causal": getattr(c, wa), "st_raw": s.peak_rcof_stance,
                             "st_zero_lag": z.peak_rcof_stance, "st_causal": c.peak_rcof_stance,
                             "dhs_zero_lag_ms": 1e-6 * (z.heel_strike_ns - s.heel_strike_ns),
                             "dhs_causal_ms": 1e-6 * (c.heel_strike_ns - s.heel_strike_ns)})
    return rows

"""``shoe-floor bench study``: trials per second of ``shoe-floor study`` on a local Dask cluster of
1 and of 2 worker processes (the ratio), and the per-trial cost of the scheduler against a plain
loop, all in one run.

Every pass (best of ``--repeat``) analyses the same trials (default: the committed bags) from
scratch (``force``: no manifest hit) with :func:`shoe_floor_ros.study.run.run_study`, i.e. with
everything a study does per trial (input hash, task, result transfer, manifest write).
Baseline: a plain loop calling the task function (:func:`~shoe_floor_ros.study.run.run_trial`)
in this process, one trial after the other. Warm-up, not timed: one trial in this process
before the loop and one on each worker after the cluster has started (imports, numba caches);
the cluster's start-up is reported apart.

- overhead per trial = (wall of 1 worker - wall of the loop) / trials: what the scheduler,
  serialisation and the study's bookkeeping add to each trial (on a busy machine this difference
  is within the noise of the trials' own time: compare with the round trip below);
- scheduler round trip: wall per no-op task of ``--noop`` tasks through the same 1-worker client.

This machine is shared (2 cores for several engineers at once): the load average before and after
is printed and in the JSON (``shared_machine``); the bench takes no idle baseline, so a 2-worker
ratio below x2 is not attributed to the other processes' load.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.resources import bags_dir, config_file
from shoe_floor_ros.study.inputs import Trial, discover
from shoe_floor_ros.study.run import machine_workers, open_client, run_study, run_trial

FEET = ("left", "right")


def _noop(i: int) -> int:
    return i


def _loop(trials: list[Trial], out: Path, params: dict[str, dict[str, Any]]) -> float:
    t0 = time.perf_counter()
    for t in trials:
        got = run_trial(str(t.path), str(out / t.trial_id), params, None, FEET)
        if got["status"] != "ok":
            raise RuntimeError(f"{t.trial_id}: {got['error']}")
    return time.perf_counter() - t0


def _cluster_pass(workers: int, trials: list[Trial], out: Path, params: dict[str, dict[str, Any]],
                  noop: int, repeat: int) -> dict[str, float]:
    t0 = time.perf_counter()
    with open_client(None, workers) as client:
        start_s = time.perf_counter() - t0
        addrs = list(client.scheduler_info(n_workers=-1)["workers"])
        warm = [client.submit(run_trial, str(trials[0].path), str(out / f"warm{k}"), params, None,
                              FEET, workers=[a], pure=False) for k, a in enumerate(addrs)]
        client.gather(warm)
        walls = []
        for _ in range(repeat):
            t1 = time.perf_counter()
            outcomes = run_study(client, trials, out / "study", params, None, FEET, force=True,
                                 progress=False)
            walls.append(time.perf_counter() - t1)
            bad = [o for o in outcomes if o.status != "ok"]
            if bad:
                raise RuntimeError(f"{bad[0].trial.trial_id}: {bad[0].error}")
        rt = float("nan")
        if noop:
            t2 = time.perf_counter()
            client.gather(client.map(_noop, range(noop), pure=False))
            rt = (time.perf_counter() - t2) / noop
    return {"start_s": start_s, "wall_s": min(walls), "noop_s": rt}


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench study") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="*", default=None,
                    help="trials (default: the committed bags)")
    ap.add_argument("--config", type=Path, default=None, help="params file (default: config/graph.yaml)")
    ap.add_argument("--noop", type=int, default=200, help="no-op tasks for the scheduler round trip")
    ap.add_argument("--repeat", type=int, default=2, help="timed passes per configuration (best kept)")
    args = ap.parse_args(argv)
    args.inputs = args.inputs or [str(bags_dir())]
    args.config = args.config or config_file("graph.yaml")

    params = load_params_file(args.config)
    trials = discover(args.inputs)
    n = len(trials)
    load0 = os.getloadavg()
    tmp = Path(tempfile.mkdtemp(prefix="bench-study-"))
    try:
        run_trial(str(trials[0].path), str(tmp / "warm"), params, None, FEET)
        loop_s = min(_loop(trials, tmp / "loop", params) for _ in range(args.repeat))
        one = _cluster_pass(1, trials, tmp / "w1", params, args.noop, args.repeat)
        two = _cluster_pass(2, trials, tmp / "w2", params, 0, args.repeat)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    load1 = os.getloadavg()

    rows = [("plain loop (this process)", loop_s, float("nan")),
            ("dask, 1 worker", one["wall_s"], one["start_s"]),
            ("dask, 2 workers", two["wall_s"], two["start_s"])]
    print(f"{n} trials ({', '.join(args.inputs)}); usable cores {machine_workers()}; "
          f"load average {load0[0]:.2f} before, {load1[0]:.2f} after (SHARED machine)")
    print(f"{'configuration':<28}{'wall [s]':>10}{'trials/s':>10}{'start-up [s]':>14}")
    for label, wall, start in rows:
        st = "" if start != start else f"{start:.2f}"
        print(f"{label:<28}{wall:>10.2f}{n / wall:>10.3f}{st:>14}")
    ratio = one["wall_s"] / two["wall_s"]
    overhead_ms = 1e3 * (one["wall_s"] - loop_s) / n
    print(f"2 workers vs 1: x{ratio:.2f} trials/s; overhead per trial (1 worker vs loop): "
          f"{overhead_ms:+.0f} ms of {1e3 * loop_s / n:.0f} ms per trial; scheduler round trip "
          f"{1e3 * one['noop_s']:.2f} ms per no-op task")
    print(json.dumps({"trials": n, "loop_trials_per_s": round(n / loop_s, 4),
                      "trials_per_s_1_worker": round(n / one["wall_s"], 4),
                      "trials_per_s_2_workers": round(n / two["wall_s"], 4),
                      "speedup_2_vs_1": round(ratio, 3), "loop_ms_per_trial": round(1e3 * loop_s / n, 1),
                      "overhead_ms_per_trial": round(overhead_ms, 1),
                      "noop_task_ms": round(1e3 * one["noop_s"], 3),
                      "cluster_start_s_1": round(one["start_s"], 2),
                      "cluster_start_s_2": round(two["start_s"], 2),
                      "usable_cores": machine_workers(), "loadavg_before": round(load0[0], 2),
                      "loadavg_after": round(load1[0], 2), "shared_machine": True}))
    return 0

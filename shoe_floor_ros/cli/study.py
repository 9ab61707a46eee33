"""``shoe-floor study INPUTS... --out DIR``: a whole study on Dask, one task per trial
(docs/study.md)."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from shoe_floor_ros.resources import config_file


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("study", help="analyse many bags / lab files on Dask into study tables and a report",
                       description="Every bag directory and lab file (.c3d, .mot, .csv) under INPUTS "
                                   "analysed as one Dask task; per-trial, per-step and per-condition "
                                   "tables (CSV and Parquet) and report.html in DIR. Resumable: a trial "
                                   "done before with the same input and config is skipped.")
    p.add_argument("inputs", nargs="+", help="bag directories, lab files, or directories of them")
    p.add_argument("--out", required=True, help="study directory (manifest, tables, report, trials/)")
    p.add_argument("--config", default=str(config_file("graph.yaml")),
                   help="params file (thresholds, models)")
    p.add_argument("--feet", nargs="*", default=["left", "right"])
    p.add_argument("--floor", choices=["dry", "soap"], default=None,
                   help="floor condition for every trial (sets the available COF, as analyze --floor)")
    p.add_argument("--scheduler", default=None,
                   help="address of an existing Dask scheduler (tcp://HOST:8786); default: a local "
                        "cluster on loopback, one single-threaded worker process per core")
    p.add_argument("--workers", type=int, default=None,
                   help="local cluster: number of worker processes (default: usable cores); with "
                        "--scheduler: wait for this many workers")
    p.add_argument("--force", action="store_true", help="reanalyse every trial (ignore the manifest)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def write_outputs(out_dir: Path, outcomes: list[Any], floor: str | None) -> dict[str, Any]:
    """The study tables (CSV + Parquet) and report.html from every trial's outcome."""
    from shoe_floor_ros.offline.stages.rcof import STEP_COLUMNS
    from shoe_floor_ros.study import tables
    from shoe_floor_ros.study.report import write_study_report

    trials = tables.trial_rows(outcomes, floor)
    steps = tables.step_rows(outcomes, floor)
    conds = tables.condition_rows(trials, steps)
    scores = tables.score_rows(outcomes, floor)
    subjects = tables.subject_rows(trials)
    tables.write_table(trials, out_dir / "trials", tables.TRIAL_COLUMNS)
    tables.write_table(steps, out_dir / "steps", ("trial_id", *tables.GROUP_KEYS, *STEP_COLUMNS))
    tables.write_table(conds, out_dir / "conditions", tables.CONDITION_COLUMNS)
    tables.write_table(scores, out_dir / "alert_scores")
    tables.write_table(subjects, out_dir / "subjects")
    report = write_study_report(out_dir, trials, steps, conds, scores, subjects)
    return {"trials": trials, "conditions": conds, "report": str(report)}


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.config import load_params_file
    from shoe_floor_ros.study.inputs import discover
    from shoe_floor_ros.study.run import open_client, plan_study, run_study

    out = Path(args.out)
    params = load_params_file(args.config) if args.config else {}
    feet = tuple(args.feet)
    try:
        trials = discover(args.inputs, exclude=out)
    except ValueError as exc:
        print(f"shoe-floor study: error: {exc}", file=sys.stderr)
        return 2
    if not trials:
        print("shoe-floor study: error: no bag or lab file under the inputs", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    plan = plan_study(trials, out, params, args.floor, feet, force=args.force)
    n_workers = 0
    if not plan.todo:       # everything done before: tables and report from the stored results
        print(f"study: {len(trials)} trials, all done before with the same inputs and config")
        outcomes = run_study(None, trials, out, params, args.floor, feet, plan=plan)
    else:
        with open_client(args.scheduler, args.workers) as client:
            n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
            print(f"study: {len(trials)} trials ({len(plan.cached)} done before) on {n_workers} Dask "
                  f"workers ({client.scheduler.address})")
            outcomes = run_study(client, trials, out, params, args.floor, feet, plan=plan,
                                 progress=not args.no_progress)
    wall = time.perf_counter() - t0
    got = write_outputs(out, outcomes, args.floor)
    failed = [o for o in outcomes if o.status != "ok"]
    cached = sum(o.cached for o in outcomes)
    ran = len(outcomes) - cached
    print(f"{'condition':<16}{'trials':>7}{'failed':>7}{'steps':>7}{'peak RCOF med':>14}{'slips':>7}"
          f"{'RCOF alerts':>12}")
    for c in got["conditions"]:
        med = "" if c["peak_rcof_median"] is None else f"{c['peak_rcof_median']:.3f}"
        print(f"{c['floor_name']:<16}{c['trials']:>7}{c['failed']:>7}{c['full_steps']:>7}{med:>14}"
              f"{c['slip_onsets']:>7}{c['rcof_alerts']:>12}")
    for o in failed:
        print(f"FAILED {o.trial.trial_id} ({o.trial.path}): {o.error}")
    print(f"study: {len(outcomes) - len(failed)} ok, {len(failed)} failed, {cached} skipped (done "
          f"before); {ran} analysed in {wall:.1f} s; wrote {out}/report.html, trials/steps/conditions"
          ".csv|.parquet")
    print(json.dumps({"trials": len(outcomes), "ok": len(outcomes) - len(failed), "failed": len(failed),
                      "skipped": cached, "analysed": ran, "wall_s": round(wall, 3), "workers": n_workers,
                      "report": got["report"]}))
    return 1 if failed else 0

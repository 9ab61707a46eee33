"""``shoe-floor analyze BAG --out DIR``: the offline pipeline over a bag (no DDS)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.offline.stages import build_stages
from shoe_floor_ros.resources import config_file


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("analyze", help="run the core pipeline over a bag offline, write CSVs/report")
    p.add_argument("bag")
    p.add_argument("--out", default=None, help="output directory (CSV files, report.html)")
    p.add_argument("--config", default=None,
                   help="params file (thresholds, models; default: the installed config/graph.yaml)")
    p.add_argument("--feet", nargs="*", default=["left", "right"])
    p.add_argument("--floor", default=None, metavar="dry|soap|MU_S,MU_K",
                   help="floor condition (available COF of the slip and RCOF models); default: "
                        "the bag's own (metadata or /floor/condition), else the params file's")
    p.add_argument("--stages", nargs="*", default=None, help="only these stages")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="worker threads of the analysis (default 1 = serial; 2: the stages in a "
                        "chain of threads, same outputs, measured no faster on 2 cores)")
    p.add_argument("--no-progress", action="store_true")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from shoe_floor_ros.offline.floor import resolve
    from shoe_floor_ros.offline.pipeline import Pipeline

    cfg = args.config or str(config_file("graph.yaml"))
    params = load_params_file(cfg)
    try:
        floor = resolve(args.floor, args.bag, params, cfg, args.feet)
    except ValueError as exc:
        print(f"shoe-floor analyze: --floor: {exc}", file=sys.stderr)
        return 2
    params = floor.params_for(params, args.feet)
    print(f"floor: {floor.describe()}")
    for line in floor.notes():
        print(f"note: {line}")
    if args.threads is not None and args.threads < 1:
        print(f"shoe-floor analyze: --threads must be >= 1, got {args.threads}", file=sys.stderr)
        return 2
    pipe = Pipeline(build_stages(params, args.feet, args.stages))
    n = pipe.run_bag(args.bag, progress=not args.no_progress, threads=args.threads)
    out = Path(args.out) if args.out else None
    summary = pipe.finish(out)
    from shoe_floor_ros.bag.reader import BagReader

    with BagReader(args.bag) as bag:  # trial / subject from `record --trial/--subject`
        who = {k: bag.custom_data[k] for k in ("trial", "subject") if k in bag.custom_data}
    print(f"analyzed {n} messages from {args.bag}" + (f"; wrote {out}" if out else "")
          + "".join(f"; {k} {v}" for k, v in who.items()))
    print(json.dumps({"messages": n, **who, **{k: v for k, v in summary.items() if v}},
                     default=str))
    return 0

"""``shoe-floor bag recover DIR``: repair a crashed or damaged recording (docs/recording.md)."""

from __future__ import annotations

import argparse
import json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bag", help="bag maintenance: `bag recover DIR` repairs a crashed recording")
    verbs = p.add_subparsers(dest="verb", metavar="VERB", required=True)
    r = verbs.add_parser("recover", help="rebuild metadata.yaml and close MCAP files from their "
                                         "intact chunks (like `ros2 bag reindex`, plus repair)")
    r.add_argument("dir", help="bag directory")
    r.set_defaults(func=run_recover)


def run_recover(args: argparse.Namespace) -> int:
    from shoe_floor_ros.bag.recover import recover

    rep = recover(args.dir)
    for f in rep.files:
        state = "rewritten (original kept as .orig)" if f.rewritten else "intact"
        print(f"{f.name}: {f.kept} messages kept, {state}")
        for p in f.problems:
            print(f"  - {p}")
    for topic, n in sorted(rep.topics.items()):
        print(f"  {topic}: {n}")
    print(f"{rep.path}: recovered {rep.kept} messages in {len(rep.files)} file(s); "
          "metadata.yaml rebuilt")
    print(json.dumps({"bag": str(rep.path), "kept": rep.kept, "topics": rep.topics,
                      "rewritten": [f.name for f in rep.files if f.rewritten],
                      "problems": sum(len(f.problems) for f in rep.files)}))
    return 0

"""``shoe-floor``: one command, one subcommand per job (``shoe-floor <cmd> --help``)."""

from __future__ import annotations

import argparse
import importlib
import sys

from shoe_floor_ros.config import ConfigError

# subcommand -> module of shoe_floor_ros.cli that defines register(subparsers)
SUBCOMMANDS = {
    "graph": "graph",
    "record": "record",
    "bag": "bag",
    "replay": "replay",
    "analyze": "analyze",
    "simulate": "simulate",
    "import": "import_cmd",
    "bench": "bench",
    "emulate": "emulate",
    "demo": "demo",
    "make-bags": "make_bags",
    "floor": "floor",
    "study": "study",
    "view": "view",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="shoe-floor",
        description="Instrumented smart shoe on a transparent floor: drivers, models, slip alerts.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for mod in SUBCOMMANDS.values():
        importlib.import_module(f"shoe_floor_ros.cli.{mod}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    # every DDS participant this command (and its children) makes gets the SHM profile that
    # carries 1 MiB camera frames without loss (docs/vision.md)
    from shoe_floor_ros.ros.fastdds_profile import ensure_profile

    ensure_profile()
    parser = build_parser()
    args, unknown = parser.parse_known_args(argv)
    if unknown:
        # options before a single-module subcommand's first positional (``make-bags --check``)
        # are not taken by its REMAINDER: hand them over; anything else is an error as before
        if hasattr(args, "rest"):
            args.rest = unknown + list(args.rest)
        else:
            parser.error(f"unrecognized arguments: {' '.join(unknown)}")
    try:
        return int(args.func(args) or 0)
    except ConfigError as exc:
        print(f"shoe-floor {args.command}: config error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:
        from shoe_floor_ros.bag.writer import BagError

        if isinstance(exc, BagError):
            print(f"shoe-floor {args.command}: bag error: {exc}", file=sys.stderr)
            return 2
        raise


if __name__ == "__main__":
    sys.exit(main())

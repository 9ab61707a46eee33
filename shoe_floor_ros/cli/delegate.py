"""Subcommands whose argument parsing lives with the code they run (``module.main(argv, prog)``)."""

from __future__ import annotations

import argparse
import importlib
import pkgutil


def available(package: str) -> list[str]:
    pkg = importlib.import_module(package)
    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__) if not m.name.startswith("_"))


def add_family(sub: argparse._SubParsersAction, name: str, help_: str, package: str,
               with_all: bool = False) -> None:
    """``shoe-floor NAME KIND [args]`` runs ``<package>.<kind>.main(args, prog)``."""
    kinds = available(package)
    p = sub.add_parser(name, help=help_,
                       description=f"{help_}. Kinds: {', '.join(kinds) or '(none yet)'}. "
                                   f"'shoe-floor {name} KIND --help' for each.")
    p.add_argument("kind", choices=kinds + (["all"] if with_all else []))
    p.add_argument("rest", nargs=argparse.REMAINDER, help="arguments of that kind")
    p.set_defaults(func=lambda a: run_family(name, package, a.kind, a.rest, kinds))


def run_family(name: str, package: str, kind: str, rest: list[str], kinds: list[str]) -> int:
    rc = 0
    for k in kinds if kind == "all" else [kind]:
        mod = importlib.import_module(f"{package}.{k}")
        rc = int(mod.main(rest, prog=f"shoe-floor {name} {k}") or 0) or rc
    return rc


def add_single(sub: argparse._SubParsersAction, name: str, help_: str, module: str) -> None:
    """``shoe-floor NAME [args]`` runs ``module.main(args, prog)`` (it parses its own arguments)."""
    p = sub.add_parser(name, help=help_, add_help=False)
    p.add_argument("rest", nargs=argparse.REMAINDER)
    p.set_defaults(func=lambda a: int(
        importlib.import_module(module).main(a.rest, prog=f"shoe-floor {name}") or 0))

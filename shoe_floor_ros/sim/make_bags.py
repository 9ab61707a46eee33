"""``shoe-floor make-bags``: regenerate the committed bags in bags/ from their scenes, bit-identically
(fixed seeds, fixed epoch, deterministic order). ``--check`` regenerates into a temporary
directory and compares byte by byte instead of overwriting."""

from __future__ import annotations

import argparse
import filecmp
import shutil
import sys
import tempfile
from pathlib import Path

from shoe_floor_ros.resources import bags_dir
from shoe_floor_ros.sim.cli import simulate_to_bag

#: committed bag name -> scene name (config/scenes/<scene>.yaml)
BAGS: dict[str, str] = {
    "normal_dry_hard": "normal_dry_hard",
    "normal_dry_soft": "normal_dry_soft",
    "delayed_slip_soap": "delayed_slip_soap",
    "slip_and_stop_soap": "slip_and_stop_soap",
    "heel_slip": "heel_slip",
    "worn_sole_dry": "worn_sole_dry",
}


def _default_out() -> Path:
    try:
        return bags_dir()
    except FileNotFoundError:
        return Path("bags")


def bag_files(d: Path) -> list[Path]:
    return sorted(p.relative_to(d) for p in d.rglob("*") if p.is_file())


def same_bag(a: Path, b: Path) -> bool:
    fa, fb = bag_files(a), bag_files(b)
    return fa == fb and all(filecmp.cmp(a / f, b / f, shallow=False) for f in fa)


def main(argv: list[str] | None = None, prog: str = "shoe-floor make-bags") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__)
    ap.add_argument("names", nargs="*", help=f"bags to make (default all: {', '.join(BAGS)})")
    ap.add_argument("--out", default=None,
                    help="directory of the bags (default: the package's bags/)")
    ap.add_argument("--check", action="store_true", help="compare with the bags in --out instead")
    a = ap.parse_args(argv)
    names = a.names or list(BAGS)
    for n in names:
        if n not in BAGS:
            print(f"{prog}: error: unknown bag {n!r} (known: {', '.join(BAGS)})", file=sys.stderr)
            return 2
    out = Path(a.out) if a.out else _default_out()
    out.mkdir(parents=True, exist_ok=True)
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        for n in names:
            dst = Path(tmp) / n
            count, dur, _ = simulate_to_bag(BAGS[n], dst)
            size = sum((dst / f).stat().st_size for f in bag_files(dst))
            if a.check:
                ok = (out / n).is_dir() and same_bag(dst, out / n)
                bad += not ok
                print(f"{n}: {'identical' if ok else 'DIFFERS'} ({count} messages, {size / 1e6:.2f} MB)")
            else:
                if (out / n).exists():
                    shutil.rmtree(out / n)
                shutil.copytree(dst, out / n)
                print(f"{out / n}: {count} messages, {dur:.2f} s, {size / 1e6:.2f} MB")
    return 1 if bad else 0

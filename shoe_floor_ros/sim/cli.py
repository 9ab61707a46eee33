"""``shoe-floor simulate SCENE -o BAG``: run a scene (name in config/scenes or a path) into a bag."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from shoe_floor_ros.bag.writer import BagError
from shoe_floor_ros.sim.scene import SceneError, load_scene


def simulate_to_bag(scene_ref: str | Path, out: str | Path) -> tuple[int, float, list[str]]:
    """(messages written, simulated seconds, stage order)."""
    from shoe_floor_ros.sim.bagout import write_bag
    from shoe_floor_ros.sim.pipeline import run_scene

    scene = load_scene(scene_ref)
    res = run_scene(scene)
    n = write_bag(res, out)
    kin = res.products[scene.feet[0]]["kinematics"]
    return n, float(kin.t_s[-1]), res.order


def main(argv: list[str] | None = None, prog: str = "shoe-floor simulate") -> int:
    ap = argparse.ArgumentParser(prog=prog, description="simulate a scene into an MCAP bag (every "
                                 "sensor topic of the declared sensors and the ground truth)")
    ap.add_argument("scene", help="scene name (config/scenes/NAME.yaml) or path to a scene YAML")
    ap.add_argument("-o", "--output", required=True, help="bag directory to create")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    try:
        n, dur, order = simulate_to_bag(a.scene, a.output)
    except (SceneError, BagError, ValueError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    print(f"{a.output}: {n} messages, {dur:.2f} s simulated, effects {' -> '.join(order)} "
          f"({time.perf_counter() - t0:.2f} s)")
    return 0

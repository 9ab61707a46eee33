"""``shoe-floor demo``: the main job on a built-in default (no hardware)."""

from shoe_floor_ros.cli.delegate import add_single


def register(sub):  # type: ignore[no-untyped-def]
    add_single(sub, "demo", "run the live graph on emulated devices, record, analyze, summarise",
               "shoe_floor_ros.demo")

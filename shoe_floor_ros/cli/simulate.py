"""``shoe-floor simulate SCENE -o BAG``."""

from shoe_floor_ros.cli.delegate import add_single


def register(sub):  # type: ignore[no-untyped-def]
    add_single(sub, "simulate", "simulate a scene (config/scenes/*.yaml) into a bag",
               "shoe_floor_ros.sim.cli")

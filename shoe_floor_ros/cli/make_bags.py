"""``shoe-floor make-bags``: regenerate bags/ bit-identically from the scenes (fixed seeds)."""

from shoe_floor_ros.cli.delegate import add_single


def register(sub):  # type: ignore[no-untyped-def]
    add_single(sub, "make-bags", "regenerate the committed bags in bags/ (fixed seeds)",
               "shoe_floor_ros.sim.make_bags")

"""``shoe-floor import FILE -o BAG``."""

from shoe_floor_ros.cli.delegate import add_single


def register(sub):  # type: ignore[no-untyped-def]
    add_single(sub, "import", "import OpenSim .mot, C3D or CSV force-plate recordings into a bag",
               "shoe_floor_ros.gaitdata.importer")

"""``shoe-floor emulate KIND``: device emulators streaming UDP on loopback."""

from shoe_floor_ros.cli.delegate import add_family


def register(sub):  # type: ignore[no-untyped-def]
    add_family(sub, "emulate", "device emulators (F/T, PSECR) streaming UDP on loopback",
               "shoe_floor_ros.emulators")

"""``shoe-floor bench KIND``: benchmarks; each prints a table and, last, one JSON line."""

from shoe_floor_ros.cli.delegate import add_family


def register(sub):  # type: ignore[no-untyped-def]
    add_family(sub, "bench", "benchmarks (accuracy vs time, latency, throughput)",
               "shoe_floor_ros.bench", with_all=True)

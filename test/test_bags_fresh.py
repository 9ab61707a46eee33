"""The committed bags are what `shoe-floor make-bags` makes from the scenes today (byte for
byte): a change to a model, the renderer or a scene that alters them must regenerate them."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_committed_bags_are_regenerated_bit_identically() -> None:
    r = subprocess.run([sys.executable, "-m", "shoe_floor_ros.cli.main", "make-bags", "--check"],
                       cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, "stale bags (run `shoe-floor make-bags`):\n" + r.stdout + r.stderr
    assert r.stdout.count("identical") >= 6

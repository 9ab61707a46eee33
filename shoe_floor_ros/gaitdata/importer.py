"""``shoe-floor import FILE -o BAG``: force-plate walking recordings -> a bag of total wrenches.

Reads OpenSim ``.mot`` (the ExternalLoads ``.xml`` next to it maps column groups to feet), C3D
(force platforms through ezc3d) and the converted CSVs of ``shared/data/gait`` (README.txt there
defines the CSV format), and writes ``/left/ft/total_wrench`` and ``/right/ft/total_wrench``
(geometry_msgs/WrenchStamped, frame ``shoe_<foot>``) so lab recordings replay through the graph and
``shoe-floor analyze``.

Conventions of the written messages:

- force = ground reaction ON the subject, in the walkway frame x = direction of progression,
  y = left, z = up (F_z > 0 in contact). It stands in for ``shoe_<foot>`` (x forward along the shoe,
  y left, z up) assuming the foot points along the progression; RCOF and gait events do not depend
  on that in-plane rotation. Torque is written as 0: plate moments are about the plate, not the
  shoe origin.
- header stamp = log time = the recording's own time base: ``start_ns + round(t * 1e9)`` with
  ``t`` seconds from the first sample of the file (C3D: analog sample index / analog rate) and
  ``start_ns = 0`` unless ``--start-ns`` / ``--start-now`` is given.
- Samples where a foot is not on any plate carry a zero wrench.

Foot attribution of C3D plates (the rule of shared/data/gait/README.txt): each plate contact
(a run of F_z > 20 N, README definitions) belongs to the foot whose foot markers (L/R + HEE, TOE,
ANK, FT*, MT*) are nearest the mean COP over 20-80 % of that stance; a contact is dropped, with a
message, when the nearer foot is not clearly nearer (distance ratio above ``AMBIGUOUS_RATIO``).
``--plate-feet FP1=left,FP2=right`` overrides the rule. A plate's contact is copied into its foot's
signal from ``PAD_S`` before heel strike to ``PAD_S`` after toe-off; overlapping plates of one foot
add. Progression direction (C3D): displacement of the pelvis markers, signed dominant horizontal
lab axis; baseline: ``FORCE_PLATFORM:ZERO`` frames subtracted when the range is valid (first >= 1,
last >= first), as in the README. OpenSim: ground X forward, Y up, Z right (x = X, y = -Z, z = Y);
if the foot placements (mean COP of each contact) move towards -X, x and y are turned by 180 degrees.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from shoe_floor_ros.gaitdata.c3d import load_c3d
from shoe_floor_ros.gaitdata.opensim import load_mot
from shoe_floor_ros.gaitdata.plates_csv import load_csv
from shoe_floor_ros.gaitdata.recording import FEET, GaitImportError, Recording, parse_plate_feet

WRENCH_TYPE = "geometry_msgs/msg/WrenchStamped"

__all__ = ["GaitImportError", "Recording", "load", "main", "write_bag"]


def load(path: str | Path, plate_feet: dict[str, str] | None = None) -> Recording:
    p = Path(path)
    if not p.is_file():
        raise GaitImportError(f"{p}: file not found")
    ext = p.suffix.lower()
    if ext in (".mot", ".sto"):
        return load_mot(p)
    if ext == ".c3d":
        return load_c3d(p, plate_feet)
    if ext == ".csv":
        return load_csv(p, plate_feet)
    raise GaitImportError(f"{p}: unknown format {ext!r} (expected .mot, .c3d or .csv)")


def write_bag(rec: Recording, out: str | Path, start_ns: int = 0) -> int:
    """Write ``/<foot>/ft/total_wrench`` for each foot of ``rec``; returns the message count."""
    from shoe_floor_ros.bag.typestore import typestore
    from shoe_floor_ros.bag.writer import BagWriter
    from shoe_floor_ros.msgconv.wrench import build_wrench_stamped, rosbags_geometry_types

    types = rosbags_geometry_types()
    store = typestore()
    stamps = start_ns + np.round(rec.t_s * 1e9).astype(np.int64)
    feet = [f for f in FEET if f in rec.feet]
    with BagWriter(out) as w:
        for foot in feet:
            w.add_topic(f"/{foot}/ft/total_wrench", WRENCH_TYPE)
        for i, ns in enumerate(stamps.tolist()):
            for foot in feet:
                msg = build_wrench_stamped(types, ns, f"shoe_{foot}", rec.feet[foot][i])
                w.write_raw(f"/{foot}/ft/total_wrench", ns, store.serialize_cdr(msg, WRENCH_TYPE))
        return w.count


def main(argv: list[str] | None = None, prog: str = "shoe-floor import") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", help="OpenSim .mot, C3D or CSV force-plate recording")
    ap.add_argument("-o", "--out", required=True, help="output bag directory (must not exist)")
    ap.add_argument("--plate-feet", default=None, help="override plate attribution: FP1=left,FP2=right")
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--start-ns", type=int, default=0, help="stamp of the first sample (default 0)")
    g.add_argument("--start-now", action="store_true", help="stamp the first sample with the current time")
    a = ap.parse_args(argv)
    try:
        rec = load(a.file, parse_plate_feet(a.plate_feet))
    except GaitImportError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    start = time.time_ns() if a.start_now else a.start_ns
    n = write_bag(rec, a.out, start)
    for ln in rec.notes:
        print(f"  {ln}")
    print(f"imported {a.file}: {len(rec.t_s)} samples at {rec.sample_rate_hz:.1f} Hz, feet "
          f"{','.join(f for f in FEET if f in rec.feet)} -> {n} messages in {a.out}")
    return 0

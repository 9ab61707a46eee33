"""The converted CSVs of shared/data/gait (README.txt there defines the format): per-channel
<name>_Fx/_Fy/_Fz; channels R / L are feet, plate channels are attributed with the foot markers
of the companion C3D (same trial name) or ``--plate-feet``."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from shoe_floor_ros.gaitdata.c3d import load_c3d
from shoe_floor_ros.gaitdata.recording import GaitImportError, Recording, assemble, plate_contacts


def companion_c3d(csv_path: Path) -> Path | None:
    stem = csv_path.stem
    for d in (csv_path.parent, csv_path.parent.parent / "raw"):
        for p in sorted(d.glob("*.c3d")):
            if p.stem == stem or p.stem.endswith("_" + stem):
                return p
    return None


def load_csv(path: Path, plate_feet: dict[str, str] | None = None) -> Recording:
    try:
        d = np.genfromtxt(path, delimiter=",", names=True)
    except ValueError as exc:
        raise GaitImportError(f"{path}: not a force-plate CSV ({exc})") from None
    names = d.dtype.names or ()
    if "t" not in names:
        raise GaitImportError(f"{path}: no 't' column (format: shared/data/gait/README.txt)")
    chans = sorted({n.rsplit("_", 1)[0] for n in names if n.endswith(("_Fx", "_Fy", "_Fz"))})
    if not chans:
        raise GaitImportError(f"{path}: no <channel>_Fx/_Fy/_Fz columns")
    t = d["t"] - d["t"][0]
    forces = {ch: np.nan_to_num(np.column_stack([d[ch + "_Fx"], d[ch + "_Fy"], d[ch + "_Fz"]]))
              for ch in chans}
    notes = []
    mapping: dict[str, str] = {"R": "right", "L": "left"}
    mapping.update(plate_feet or {})
    plate_chans = [ch for ch in chans if ch.upper() not in mapping]
    if plate_chans:
        c3d = companion_c3d(path)
        if c3d is None:
            raise GaitImportError(f"{path}: cannot attribute plates {', '.join(plate_chans)} to feet: "
                                  "no --plate-feet and no companion C3D (same trial name) with foot markers")
        rec = load_c3d(c3d, plate_feet)
        per_plate: dict[str, set[str]] = {}
        for ln in rec.notes:
            m = re.match(r"(FP\d+) contact .* -> (left|right)", ln)
            if m:
                per_plate.setdefault(m.group(1), set()).add(m.group(2))
        for ch in plate_chans:
            got = per_plate.get(ch.upper(), set())
            if len(got) == 1:
                mapping[ch.upper()] = got.pop()
            elif got:
                raise GaitImportError(f"{path}: plate {ch} holds both feet in {c3d.name}; pass --plate-feet")
        notes.append(f"plates attributed with the foot markers of {c3d.name}")
    contact_feet: dict[str, list[tuple[float, float, str]]] = {}
    for ch, f in forces.items():
        foot = mapping.get(ch.upper())
        if foot is None:
            notes.append(f"{ch}: not attributed to a foot (no contact or not in --plate-feet): ignored")
            continue
        if ch.upper() in ("R", "L"):
            contact_feet[ch] = [(-np.inf, np.inf, foot)]
        else:
            contact_feet[ch] = [(hs, to, foot) for hs, to in plate_contacts(t, f[:, 2])]
    feet = assemble(t, forces, contact_feet)
    if not feet:
        raise GaitImportError(f"{path}: no channel could be attributed to a foot")
    return Recording(t, feet, str(path), notes)

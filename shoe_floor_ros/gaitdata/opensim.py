"""OpenSim ``.mot`` / ``.sto`` force files; the ExternalLoads ``.xml`` next to the file maps column
groups to feet. Ground X forward, Y up, Z right -> x = X, y = -Z, z = Y; turned by 180 degrees
when the foot placements move towards -X (see :mod:`.importer`)."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.gaitdata.recording import FEET, GaitImportError, Recording, plate_contacts


def read_mot(path: Path) -> tuple[list[str], NDArray[np.float64]]:
    lines = path.read_text().splitlines()
    try:
        end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    except StopIteration:
        raise GaitImportError(f"{path}: not an OpenSim storage file (no 'endheader' line)") from None
    names = lines[end + 1].split()
    data = np.loadtxt(lines[end + 2:], ndmin=2)
    if data.shape[1] != len(names):
        raise GaitImportError(f"{path}: {len(names)} column names but {data.shape[1]} data columns")
    return names, data


def external_loads(mot: Path) -> dict[str, str]:
    """foot -> force identifier prefix (e.g. ``1_ground_force_v``) from the ExternalLoads .xml."""
    own = mot.with_suffix(".xml")
    cands = [own, *sorted(p for p in mot.parent.glob("*.xml") if p != own)]
    for xml in cands:
        if not xml.is_file():
            continue
        try:
            root = ET.parse(xml).getroot()
        except ET.ParseError:
            continue
        loads = root.find(".//ExternalLoads")
        if loads is None:
            continue
        datafile = (loads.findtext("datafile") or "").strip()
        if xml != mot.with_suffix(".xml") and Path(datafile).name != mot.name:
            continue
        out = {}
        for ef in loads.iter("ExternalForce"):
            body = (ef.findtext("applied_to_body") or "").strip().lower()
            ident = (ef.findtext("force_identifier") or "").strip()
            foot = "right" if body.endswith("_r") else "left" if body.endswith("_l") else None
            if foot is None:
                name = (ef.get("name") or "").lower()
                foot = name if name in FEET else None
            if foot and ident:
                out[foot] = ident
        if out:
            return out
    raise GaitImportError(f"{mot}: no OpenSim ExternalLoads .xml next to it maps its force columns to the "
                       "feet (expected calcn_r / calcn_l bodies)")


def load_mot(path: Path) -> Recording:
    names, data = read_mot(path)
    col = {n: i for i, n in enumerate(names)}
    if "time" not in col:
        raise GaitImportError(f"{path}: no 'time' column")
    t = data[:, col["time"]]
    feet, cops = {}, []
    for foot, ident in external_loads(path).items():
        try:
            X, Y, Z = (data[:, col[ident + a]] for a in "xyz")
        except KeyError as exc:
            raise GaitImportError(f"{path}: column {exc.args[0]!r} named by the ExternalLoads file "
                                  "is missing") from None
        feet[foot] = np.column_stack([X, -Z, Y])    # OpenSim ground -> x fwd, y left, z up
        p_ident = ident[:-1] + "p" if ident.endswith("v") else None
        if p_ident and p_ident + "x" in col:   # mean COP x of each contact: the foot placements
            px = data[:, col[p_ident + "x"]]
            for hs, to in plate_contacts(t, Y):
                m = (t >= hs) & (t <= to)
                cops.append((0.5 * (hs + to), float(np.mean(px[m]))))
    notes = [f"feet from ExternalLoads: {', '.join(sorted(feet))}"]
    cops.sort()
    if len(cops) >= 2 and cops[-1][1] < cops[0][1]:
        for f in feet.values():
            f[:, :2] *= -1.0
        notes.append("foot placements move towards -X: axes turned by 180 deg")
    t = t - t[0]
    return Recording(t, feet, str(path), notes)

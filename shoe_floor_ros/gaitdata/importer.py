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
import re
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.core.rcof.gait_events import GaitEventConfig, detect_stances

FEET = ("left", "right")
CONTACT_N = 20.0
AMBIGUOUS_RATIO = 0.6
PAD_S = 0.1
FOOT_MARKER = re.compile(r"^([LR])(HEE|HEEL|TOE|ANK|FT\d*|MT\d*|MET\d*)$", re.IGNORECASE)
PELVIS_MARKERS = ("SACR", "VSAC", "LPSI", "RPSI", "LASI", "RASI", "PV1", "PV2", "PV3", "PELO")
WRENCH_TYPE = "geometry_msgs/msg/WrenchStamped"


class GaitImportError(ValueError):
    """The file cannot be imported; the message says why."""


@dataclass
class Recording:
    """Per-foot forces (N, on the subject, x progression / y left / z up) on one time base."""

    t_s: NDArray[np.float64]
    feet: dict[str, NDArray[np.float64]]          # foot -> (n, 3)
    source: str
    notes: list[str] = field(default_factory=list)

    @property
    def sample_rate_hz(self) -> float:
        return float(1.0 / np.median(np.diff(self.t_s))) if len(self.t_s) > 1 else 0.0


# ------------------------------------------------------------------------------------------------
# contacts and attribution
def plate_contacts(t_s: NDArray[np.float64], fz_n: NDArray[np.float64]) -> list[tuple[float, float]]:
    """(heel strike, toe-off) of each contact: runs of F_z > 20 N, 20 ms dips merged, >= 0.10 s."""
    cfg = GaitEventConfig(contact_threshold_n=CONTACT_N, confirm_threshold_n=CONTACT_N)
    return [(s.heel_strike_s, s.toe_off_s) for s in detect_stances(t_s, fz_n, None, cfg) if s.long_enough]


def _segment_mask(t_s: NDArray[np.float64], hs: float, to: float) -> NDArray[np.bool_]:
    return (t_s >= hs - PAD_S) & (t_s <= to + PAD_S)


def assemble(t_s: NDArray[np.float64], plates: dict[str, NDArray[np.float64]],
             contact_feet: dict[str, list[tuple[float, float, str]]]) -> dict[str, NDArray[np.float64]]:
    """Sum each plate's attributed contact segments into its foot's signal."""
    out: dict[str, NDArray[np.float64]] = {}
    for name, contacts in contact_feet.items():
        for hs, to, foot in contacts:
            sig = out.setdefault(foot, np.zeros((len(t_s), 3)))
            m = _segment_mask(t_s, hs, to)
            sig[m] += plates[name][m]
    return out


def parse_plate_feet(text: str | None) -> dict[str, str]:
    if not text:
        return {}
    out = {}
    for item in text.split(","):
        k, sep, v = item.partition("=")
        if not sep or v.strip() not in FEET:
            raise GaitImportError(f"--plate-feet: expected PLATE=left|right items, got {item!r}")
        out[k.strip().upper()] = v.strip()
    return out


# ------------------------------------------------------------------------------------------------
# OpenSim .mot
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


# ------------------------------------------------------------------------------------------------
# C3D
def _lab_to_common(direction: tuple[int, int]) -> NDArray[np.float64]:
    """Rotation lab -> (x progression, y left, z up) for progression along signed lab axis."""
    axis, sign = direction
    x = np.zeros(3)
    x[axis] = sign
    z = np.array([0.0, 0.0, 1.0])
    y = np.cross(z, x)
    return np.vstack([x, y, z])


def _progression(points: NDArray[np.float64], labels: list[str]) -> tuple[int, int]:
    idx = [i for i, lb in enumerate(labels) if lb.strip().upper() in PELVIS_MARKERS]
    if not idx:
        raise GaitImportError(f"no pelvis marker ({', '.join(PELVIS_MARKERS)}) for the walking direction")
    p = points[:3, idx, :].copy()                      # (3, k, frames)
    p[:, np.all(p == 0, axis=0)] = np.nan
    with warnings_off():
        c = np.nanmean(p, axis=1)                      # (3, frames)
    ok = np.flatnonzero(np.all(np.isfinite(c), axis=0))
    if len(ok) < 2:
        raise GaitImportError("pelvis markers never visible: walking direction unknown")
    d = c[:2, ok[-1]] - c[:2, ok[0]]
    axis = int(np.argmax(np.abs(d)))
    return axis, 1 if d[axis] > 0 else -1


def _zero_baseline(params: dict, n_analog: int, ratio: int) -> slice | None:
    try:
        first, last = (int(v) for v in params["FORCE_PLATFORM"]["ZERO"]["value"][:2])
    except (KeyError, ValueError, TypeError):
        return None
    if first < 1 or last < first:
        return None
    return slice((first - 1) * ratio, min(last * ratio, n_analog))


def load_c3d(path: Path, plate_feet: dict[str, str] | None = None) -> Recording:
    try:
        import ezc3d
    except ImportError:  # pragma: no cover - ezc3d is a runtime dependency
        raise GaitImportError("ezc3d is not installed") from None
    try:
        c = ezc3d.c3d(str(path), extract_forceplat_data=True)
    except Exception as exc:  # noqa: BLE001 - ezc3d raises plain RuntimeError/IOError
        raise GaitImportError(f"{path}: not a readable C3D file ({exc})") from None
    params = c["parameters"]
    plates = c["data"]["platform"]
    if not plates:
        raise GaitImportError(f"{path}: no force platforms")
    analog_rate = float(params["ANALOG"]["RATE"]["value"][0])
    point_rate = float(params["POINT"]["RATE"]["value"][0])
    ratio = max(1, round(analog_rate / point_rate))
    labels = [str(s) for s in params["POINT"]["LABELS"]["value"]]
    points = np.asarray(c["data"]["points"], dtype=np.float64) / 1000.0   # m
    notes: list[str] = []
    try:
        direction = _progression(points, labels)
    except GaitImportError as exc:
        raise GaitImportError(f"{path}: {exc}") from None
    R = _lab_to_common(direction)
    notes.append(f"progression along {'+' if direction[1] > 0 else '-'}{'XY'[direction[0]]} (lab)")
    n = np.asarray(plates[0]["force"]).shape[1]
    t = np.arange(n) / analog_rate
    base = _zero_baseline(params, n, ratio)
    forces, cops = {}, {}
    for k, p in enumerate(plates):
        name = f"FP{k + 1}"
        f_lab = np.asarray(p["force"], dtype=np.float64).T
        if base is not None:
            f_lab = f_lab - np.nanmean(f_lab[base], axis=0)
        forces[name] = np.nan_to_num(f_lab @ R.T, nan=0.0)
        unit = str(p.get("unit_position", "mm")).lower()
        scale = 1000.0 if unit == "mm" else 1.0
        cops[name] = np.asarray(p["center_of_pressure"], dtype=np.float64).T / scale
    if base is not None:
        notes.append(f"FORCE_PLATFORM:ZERO baseline over analog samples {base.start}-{base.stop - 1} removed")
    feet_markers = {"L": [], "R": []}
    for i, lb in enumerate(labels):
        m = FOOT_MARKER.match(lb.strip())
        if m:
            feet_markers[m.group(1).upper()].append(i)
    contact_feet: dict[str, list[tuple[float, float, str]]] = {}
    for name, f in forces.items():
        contacts = plate_contacts(t, f[:, 2])
        lst = contact_feet.setdefault(name, [])
        for hs, to in contacts:
            if plate_feet and name in plate_feet:
                lst.append((hs, to, plate_feet[name]))
                continue
            if not (feet_markers["L"] and feet_markers["R"]):
                raise GaitImportError(f"{path}: cannot attribute force plates to feet: no left/right foot "
                                      "markers (L/R + HEE, TOE, ANK, FT*); pass --plate-feet FP1=left,...")
            dist = _foot_distances(t, hs, to, cops[name], points, feet_markers, ratio)
            near, far = sorted(dist, key=dist.get)  # type: ignore[arg-type]
            if not np.isfinite(dist[near]) or dist[near] > AMBIGUOUS_RATIO * dist[far]:
                notes.append(f"{name} contact {hs:.3f}-{to:.3f} s dropped: foot ambiguous "
                             f"(L {dist['L']:.3f} m, R {dist['R']:.3f} m from the COP)")
                continue
            foot = "left" if near == "L" else "right"
            lst.append((hs, to, foot))
            notes.append(f"{name} contact {hs:.3f}-{to:.3f} s -> {foot} "
                         f"(foot markers {dist[near]:.3f} m vs {dist[far]:.3f} m from the COP)")
    feet = assemble(t, forces, contact_feet)
    if not feet:
        raise GaitImportError(f"{path}: no plate contact could be attributed to a foot")
    return Recording(t, feet, str(path), notes)


def _foot_distances(t: NDArray[np.float64], hs: float, to: float, cop: NDArray[np.float64],
                    points: NDArray[np.float64], feet_markers: dict[str, list[int]],
                    ratio: int) -> dict[str, float]:
    """Per side: min over its foot markers of the mean horizontal marker-COP distance over the
    marker frames in 20-80 % of the stance (per frame, against the COP at that frame)."""
    a0, a1 = (int(v) for v in np.searchsorted(t, hs + np.array([0.2, 0.8]) * (to - hs)))
    frames = np.arange(-(-a0 // ratio), a1 // ratio + 1)
    frames = frames[frames < points.shape[2]]
    if len(frames) == 0:
        frames = np.array([min(a0 // ratio, points.shape[2] - 1)])
    c = cop[np.minimum(frames * ratio, len(cop) - 1), :2]          # (f, 2)
    dist = {}
    for side, idx in feet_markers.items():
        mk = points[:3, idx][:, :, frames].copy()                    # (3, k, f)
        mk[:, np.all(mk == 0, axis=0)] = np.nan
        dd = np.hypot(mk[0] - c[None, :, 0], mk[1] - c[None, :, 1])   # (k, f)
        with warnings_off():
            per_marker = np.nanmean(dd, axis=1)
        dist[side] = float(np.nanmin(per_marker)) if np.any(np.isfinite(per_marker)) else np.inf
    return dist


class warnings_off:  # noqa: N801 - context manager used like a function
    def __enter__(self) -> None:
        import warnings

        self._cm = warnings.catch_warnings()
        self._cm.__enter__()
        warnings.simplefilter("ignore", RuntimeWarning)

    def __exit__(self, *exc: object) -> None:
        self._cm.__exit__(*exc)


# ------------------------------------------------------------------------------------------------
# CSV (shared/data/gait/csv format)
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


# ------------------------------------------------------------------------------------------------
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

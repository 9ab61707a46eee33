"""C3D force platforms (ezc3d), with plate contacts attributed to feet by the foot markers
nearest the stance's mean COP; progression from the pelvis markers (see :mod:`.importer`)."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.gaitdata.recording import GaitImportError, Recording, assemble, plate_contacts

AMBIGUOUS_RATIO = 0.6
FOOT_MARKER = re.compile(r"^([LR])(HEE|HEEL|TOE|ANK|FT\d*|MT\d*|MET\d*)$", re.IGNORECASE)
PELVIS_MARKERS = ("SACR", "VSAC", "LPSI", "RPSI", "LASI", "RASI", "PV1", "PV2", "PV3", "PELO")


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
    feet_markers: dict[str, list[int]] = {"L": [], "R": []}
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

    def __exit__(self, *exc: Any) -> None:
        self._cm.__exit__(*exc)

"""Time series the device emulators stream: F/T wrenches per sensor (sensor frame) and PSECR unit
forces, from a CSV, a bag, or a built-in synthetic gait.

CSV (F/T): header ``t_s`` then ``<sensor>_<ch>`` for sensor in hindfoot/forefoot and ch in
fx_n fy_n fz_n tx_nm ty_nm tz_nm (sensor frame). CSV (PSECR): ``t_s`` then ``unit00_n`` ..
``unit31_n``. Bags: ``/<foot>/ft/<sensor>/wrench`` (WrenchStamped) and ``/<foot>/psecr/readings``
(PsecrReadings: the raw values when present, else the forces), timed by header stamps.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shoe_floor_ros.core.ft.driver import SENSORS, FtDriverConfig
from shoe_floor_ros.core.ft.wrench_transform import SensorPose
from shoe_floor_ros.core.psecr.layout import PsecrLayout, default_layout
from shoe_floor_ros.core.timebase import stamp_to_ns

CHANNELS = ("fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm")


@dataclass
class Series:
    """Samples ``values[name]`` (N, k) at times ``t_s`` (N,), increasing, starting at 0."""

    t_s: np.ndarray
    values: dict[str, np.ndarray]
    is_raw: bool = False  # PSECR: values are raw ADC counts, not forces

    @property
    def duration_s(self) -> float:
        return float(self.t_s[-1]) if self.t_s.size else 0.0

    def at(self, t_s: float, name: str) -> np.ndarray:
        v = self.values[name]
        i = int(np.searchsorted(self.t_s, t_s))
        if i <= 0:
            return v[0]
        if i >= self.t_s.size:
            return v[-1]
        t0, t1 = self.t_s[i - 1], self.t_s[i]
        a = (t_s - t0) / (t1 - t0) if t1 > t0 else 0.0
        return v[i - 1] * (1 - a) + v[i] * a


def _g(s: np.ndarray, mu: float, sig: float) -> np.ndarray:
    return np.exp(-0.5 * ((s - mu) / sig) ** 2)


def synthetic_gait(duration_s: float = 11.0, dt_s: float = 0.001, cycle_s: float = 1.1,
                   stance_s: float = 0.65, weight_n: float = 700.0, foot: str = "left",
                   cfg: FtDriverConfig | None = None) -> tuple[Series, Series]:
    """A walking gait (SFI Sec. 5 normal walking): double-hump normal force, braking then
    propulsive shear (F_x < 0 after heel strike), COP rolling heel -> toe. Returns the F/T series
    (sensor frames, poses from ``cfg``) and the PSECR unit-force series (layout of ``foot``)."""
    cfg = cfg or FtDriverConfig(foot=foot)
    t = np.arange(0.0, duration_s + dt_s / 2, dt_s)
    s = (t % cycle_s) / stance_s
    on = (s >= 0) & (s <= 1)
    fz = np.where(on, weight_n * (1.15 * _g(s, 0.25, 0.12) + 1.08 * _g(s, 0.76, 0.12)
                                  + 0.75 * np.sin(np.pi * np.clip(s, 0, 1)) ** 2 * 0.6), 0.0)
    fz *= np.where(on, np.clip(np.minimum(s, 1 - s) / 0.04, 0, 1), 0.0)  # smooth contact edges
    fx = np.where(on, -0.18 * weight_n * np.sin(2 * np.pi * s) * np.sin(np.pi * s), 0.0)
    fy = np.where(on, 0.03 * weight_n * np.sin(np.pi * s), 0.0)
    x_cop = 0.03 + 0.20 * np.clip(s, 0, 1)
    y_cop = (0.006 if foot == "left" else -0.006) * np.sin(np.pi * np.clip(s, 0, 1))
    poses = {n: SensorPose(tuple(cfg.sensor(n).position_m), tuple(cfg.sensor(n).rpy_rad))  # type: ignore[arg-type]
             for n in SENSORS}
    xh, xf = poses["hindfoot"].position_m[0], poses["forefoot"].position_m[0]
    share = np.clip((x_cop - xh) / (xf - xh), 0.0, 1.0)
    ft: dict[str, np.ndarray] = {}
    for name, frac in (("hindfoot", 1 - share), ("forefoot", share)):
        p = poses[name]
        c = np.stack([np.clip(x_cop, p.position_m[0] - 0.03, p.position_m[0] + 0.03), y_cop,
                      np.zeros_like(t)], axis=1)
        f = np.stack([fx * frac, fy * frac, fz * frac], axis=1)
        shoe = np.concatenate([f, np.cross(c, f)], axis=1)
        ft[name] = np.array([p.from_shoe(w) for w in shoe])
    lay = default_layout(foot)
    ux, uy = np.asarray(lay.x_m), np.asarray(lay.y_m)
    w = _g(ux[None, :] - x_cop[:, None], 0.0, 0.035) * _g(uy[None, :] - y_cop[:, None], 0.0, 0.04)
    w /= np.maximum(w.sum(axis=1, keepdims=True), 1e-12)
    psecr = 0.5 * fz[:, None] * w
    return Series(t, ft), Series(t, {"force_n": psecr})


def load_csv(path: str | Path, kind: str, n_units: int = 32) -> Series:
    data = np.genfromtxt(path, delimiter=",", names=True)
    names = data.dtype.names or ()
    if "t_s" not in names:
        raise ValueError(f"{path}: CSV needs a 't_s' column, has {names}")
    t = np.asarray(data["t_s"], float)
    t = t - t[0]
    if kind == "ft":
        vals = {}
        for s in SENSORS:
            cols = [f"{s}_{c}" for c in CHANNELS]
            if all(c in names for c in cols):
                vals[s] = np.stack([np.asarray(data[c], float) for c in cols], axis=1)
        if not vals:
            raise ValueError(f"{path}: no '<sensor>_fx_n' ... columns for hindfoot/forefoot")
        return Series(t, vals)
    cols = [f"unit{i:02d}_n" for i in range(n_units)]
    missing = [c for c in cols if c not in names]
    if missing:
        raise ValueError(f"{path}: missing PSECR columns {missing[:3]}...")
    return Series(t, {"force_n": np.stack([np.asarray(data[c], float) for c in cols], axis=1)})


def load_bag(path: str | Path, kind: str, foot: str) -> Series:
    from shoe_floor_ros.bag.reader import BagReader

    with BagReader(path) as bag:
        if kind == "ft":
            per: dict[str, tuple[list[int], list[list[float]]]] = {}
            for s in SENSORS:
                topic = f"/{foot}/ft/{s}/wrench"
                ts, ws = [], []
                for m in bag.messages([topic]):
                    msg = bag.decode(m)
                    f, q = msg.wrench.force, msg.wrench.torque
                    ts.append(stamp_to_ns(msg.header.stamp))
                    ws.append([f.x, f.y, f.z, q.x, q.y, q.z])
                if ts:
                    per[s] = (ts, ws)
            if not per:
                raise ValueError(f"{path}: no /{foot}/ft/<sensor>/wrench messages")
            t0 = min(v[0][0] for v in per.values())
            ref = max(per.values(), key=lambda v: len(v[0]))
            t = (np.asarray(ref[0]) - t0) * 1e-9
            vals = {}
            for s, (ts, ws) in per.items():
                tt = (np.asarray(ts) - t0) * 1e-9
                arr = np.asarray(ws)
                vals[s] = np.stack([np.interp(t, tt, arr[:, k]) for k in range(6)], axis=1)
            return Series(t, vals)
        topic = f"/{foot}/psecr/readings"
        ts, vs, raw = [], [], True
        for m in bag.messages([topic]):
            msg = bag.decode(m)
            r = np.asarray(msg.raw, float)
            raw = raw and r.size > 0
            ts.append(stamp_to_ns(msg.header.stamp))
            vs.append(r if raw else np.asarray(msg.force_n, float))
        if not ts:
            raise ValueError(f"{path}: no {topic} messages")
        t = (np.asarray(ts) - ts[0]) * 1e-9
        return Series(t, {"raw" if raw else "force_n": np.asarray(vs)}, is_raw=raw)


def psecr_layout_for(foot: str) -> PsecrLayout:
    return default_layout(foot)

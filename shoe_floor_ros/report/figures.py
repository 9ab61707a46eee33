"""The report's figures, after SFI: RCOF vs stance (Fig. 9), GRF (Fig. 12), pressure maps
at stance points (Fig. 8), deformation and friction just before / after slip onset (Fig. 11),
and an alert timeline against ground truth. Matplotlib with the Agg backend (no display)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

ALERT_STYLE = {"partial_slip": ("#e69f00", "^"), "onset": ("#d55e00", "v"),
               "termination": ("#009e73", "o")}


def _save(fig: plt.Figure, path: Path) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path.name


def rcof_vs_stance(path: Path, foot: str, t_s: np.ndarray, rcof: np.ndarray, valid: np.ndarray,
                   stance_pct: np.ndarray, in_stance: np.ndarray, available_cof: float | None,
                   alerts: Sequence[dict], cof_label: str | None = None) -> str:
    """RCOF over stance %, one line per step, available COF, alerts marked (SFI Fig. 9)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    starts = np.flatnonzero(np.diff(np.r_[0, in_stance.astype(int)]) == 1)
    ends = np.flatnonzero(np.diff(np.r_[in_stance.astype(int), 0]) == -1)
    for k, (a, b) in enumerate(zip(starts, ends)):
        sl = slice(a, b + 1)
        ok = valid[sl].astype(bool)
        ax.plot(stance_pct[sl][ok], rcof[sl][ok], lw=1, label=f"step {k}" if k < 8 else None)
    if available_cof is not None and np.isfinite(available_cof):
        ax.axhline(available_cof, color="k", ls="--", lw=1,
                   label=cof_label or f"available COF {available_cof:.2f}")
    for al in alerts:
        i = int(np.searchsorted(t_s, al["stamp_s"]).clip(0, len(t_s) - 1))
        color, marker = ALERT_STYLE.get(al["type"], ("k", "x"))
        ax.plot(stance_pct[i], rcof[i] if valid[i] else 0.0, marker, color=color, ms=8,
                label=al["type"] if al["type"] not in ax.get_legend_handles_labels()[1] else None)
    ax.set_xlabel("stance [%]")
    ax.set_ylabel("RCOF")
    ax.set_xlim(0, 100)
    ax.set_title(f"{foot}: RCOF over stance (valid samples only)")
    ax.legend(fontsize=7, ncol=3)
    return _save(fig, path)


def grf(path: Path, foot: str, t_s: np.ndarray, fx: np.ndarray, fy: np.ndarray, fz: np.ndarray) -> str:
    """Ground reaction force components over time (SFI Fig. 12)."""
    fig, ax = plt.subplots(figsize=(8, 3.5))
    t = t_s - t_s[0] if len(t_s) else t_s
    ax.plot(t, fz, label="F_z (normal)")
    ax.plot(t, fx, label="F_x (anteroposterior)")
    ax.plot(t, fy, label="F_y (mediolateral)")
    ax.set_xlabel("time from first sample [s]")
    ax.set_ylabel("force on the shoe [N]")
    ax.set_title(f"{foot}: ground reaction force (shoe frame)")
    ax.legend(fontsize=8)
    return _save(fig, path)


def pressure_maps(path: Path, foot: str, fields: Sequence[tuple[float, np.ndarray, tuple]]) -> str:
    """Pressure maps at chosen stance points (SFI Fig. 8): (stance %, p[ny,nx] Pa, extent)."""
    fig, axes = plt.subplots(1, len(fields), figsize=(3.2 * len(fields), 4.5), squeeze=False)
    for ax, (pct, p, extent) in zip(axes[0], fields):
        im = ax.imshow(p.T / 1e3, origin="lower", extent=extent, aspect="equal", cmap="viridis")
        ax.set_title(f"S = {pct:.0f} %")
        ax.set_xlabel("y [m]")
        ax.set_ylabel("x (contact frame) [m]")
        fig.colorbar(im, ax=ax, label="kPa", shrink=0.8)
    fig.suptitle(f"{foot}: normal pressure (log-normal x Legendre model)")
    return _save(fig, path)


def friction_before_after(path: Path, foot: str, panels: Sequence[tuple[str, dict]]) -> str:
    """Deflection magnitude and stick/slip map just before and after slip onset (Fig. 11)."""
    fig, axes = plt.subplots(2, len(panels), figsize=(3.4 * len(panels), 7), squeeze=False)
    for j, (label, f) in enumerate(panels):
        ext = f["extent"]
        d = np.hypot(f["dx"], f["dy"]) * 1e3
        d = np.where(f["mask"], d, np.nan)
        im = axes[0, j].imshow(d.T, origin="lower", extent=ext, cmap="magma")
        axes[0, j].set_title(f"{label}\ndeflection [mm]")
        fig.colorbar(im, ax=axes[0, j], shrink=0.8)
        s = np.where(f["mask"], f["stick"].astype(float), np.nan)
        axes[1, j].imshow(s.T, origin="lower", extent=ext, cmap="coolwarm_r", vmin=0, vmax=1)
        axes[1, j].set_title(f"stick (blue) / slip (red), slip {100 * f['slip_fraction']:.0f} %")
        for ax in axes[:, j]:
            ax.set_xlabel("y [m]")
            ax.set_ylabel("x [m]")
    fig.suptitle(f"{foot}: beam-spring friction model around slip onset")
    return _save(fig, path)


def alert_timeline(path: Path, feet: Sequence[str], alerts: Sequence[dict],
                   truth: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]], t0_s: float) -> str:
    """Alerts over time per foot; ground-truth contact and global slip shaded when known."""
    fig, ax = plt.subplots(figsize=(9, 1.2 + 0.9 * len(feet)))
    for k, foot in enumerate(feet):
        if foot in truth:
            t, contact, slip = truth[foot]
            tt = t - t0_s
            ax.fill_between(tt, k - 0.4, k + 0.4, where=contact, color="#dddddd", step="mid",
                            label="truth: contact" if k == 0 else None)
            ax.fill_between(tt, k - 0.4, k + 0.4, where=slip, color="#f4a582", step="mid",
                            label="truth: global slip" if k == 0 else None)
        for al in (a for a in alerts if a["foot"] == foot):
            color, marker = ALERT_STYLE.get(al["type"], ("k", "x"))
            label = f"{al['type']} ({al['source']})"
            shown = ax.get_legend_handles_labels()[1]
            ax.plot(al["stamp_s"] - t0_s, k, marker, color=color, ms=9,
                    label=label if label not in shown else None)
    ax.set_yticks(range(len(feet)), list(feet))
    ax.set_xlabel("time [s]")
    ax.set_title("slip alerts against ground truth")
    ax.legend(fontsize=7, ncol=4, loc="upper right")
    return _save(fig, path)

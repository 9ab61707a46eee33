"""A force-plate walking recording on one time base, and the contact / foot-attribution helpers
the format readers share (contacts: runs of F_z > 20 N, shared/data/gait/README.txt)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.core.rcof.gait_events import GaitEventConfig, detect_stances
from shoe_floor_ros.core.timebase import s_to_ns_array

FEET = ("left", "right")
CONTACT_N = 20.0
PAD_S = 0.1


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
def plate_contacts(t_s: NDArray[np.float64], fz_n: NDArray[np.float64]) -> list[tuple[float, float]]:
    """(heel strike, toe-off) of each contact: runs of F_z > 20 N, 20 ms dips merged, >= 0.10 s."""
    cfg = GaitEventConfig(contact_threshold_n=CONTACT_N, confirm_threshold_n=CONTACT_N)
    return [(s.heel_strike_ns / 1e9, s.toe_off_ns / 1e9)
            for s in detect_stances(s_to_ns_array(t_s), fz_n, None, cfg) if s.long_enough]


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

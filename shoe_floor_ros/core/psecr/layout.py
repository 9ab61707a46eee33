"""PSECR unit layout in the shoe frame: (x, y) per unit and its transverse section C_x
(SFI Sec. 3.1, Fig. 4: a section holds n_x = 1, 2, 3 or 4 units).

The default is a 32-unit layout for a 0.26 m left sole (x forward from the heel tip, y to the
left, so the medial side is -y): 12 sections, 11 units under the heel, 4 at the midfoot (lateral
side, where the arch touches), 12 under the metatarsal heads, 5 under the toes. The right sole is
the mirror image (y -> -y). ``config/psecr_layout.yaml`` holds the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

SOLE_LENGTH_M = 0.26
# (x of the section [m], y of each unit [m], left sole)
_SECTIONS: tuple[tuple[float, tuple[float, ...]], ...] = (
    (0.020, (-0.012, 0.012)),
    (0.040, (-0.020, 0.000, 0.020)),
    (0.060, (-0.022, 0.000, 0.022)),
    (0.080, (-0.022, 0.000, 0.022)),
    (0.100, (0.020,)),
    (0.120, (0.024,)),
    (0.140, (0.010, 0.030)),
    (0.165, (-0.036, -0.012, 0.012, 0.034)),
    (0.190, (-0.040, -0.014, 0.012, 0.036)),
    (0.212, (-0.040, -0.015, 0.010, 0.032)),
    (0.235, (-0.030, -0.005, 0.018)),
    (0.252, (-0.022, 0.000)),
)


@dataclass(frozen=True)
class PsecrLayout:
    x_m: tuple[float, ...]
    y_m: tuple[float, ...]
    section_index: tuple[int, ...]

    def __post_init__(self) -> None:
        n = len(self.x_m)
        if not (len(self.y_m) == n == len(self.section_index)) or n == 0:
            raise ValueError("layout needs x_m, y_m, section_index of one common non-zero length")
        if not (np.all(np.isfinite(self.x_m)) and np.all(np.isfinite(self.y_m))):
            raise ValueError("layout positions must be finite")
        counts = np.bincount(np.asarray(self.section_index, int))
        if np.any(counts[counts > 0] > 4):
            raise ValueError("a transverse section holds at most 4 units (SFI Sec. 3.1)")

    @property
    def n_units(self) -> int:
        return len(self.x_m)

    def mirrored(self) -> PsecrLayout:
        return PsecrLayout(self.x_m, tuple(-y for y in self.y_m), self.section_index)


def default_layout(foot: str = "left") -> PsecrLayout:
    xs, ys, sec = [], [], []
    for i, (x, yy) in enumerate(_SECTIONS):
        for y in yy:
            xs.append(x)
            ys.append(y)
            sec.append(i)
    lay = PsecrLayout(tuple(xs), tuple(ys), tuple(sec))
    return lay.mirrored() if foot == "right" else lay


def load_layout(path: str | Path, foot: str = "left") -> PsecrLayout:
    """Read a layout YAML (``units: [{x_m, y_m, section}, ...]`` for the left sole)."""
    data = yaml.safe_load(Path(path).read_text())
    units = data["units"]
    lay = PsecrLayout(tuple(float(u["x_m"]) for u in units), tuple(float(u["y_m"]) for u in units),
                      tuple(int(u["section"]) for u in units))
    return lay.mirrored() if foot == "right" else lay


def layout_yaml(lay: PsecrLayout) -> str:
    units = [{"x_m": x, "y_m": y, "section": s}
             for x, y, s in zip(lay.x_m, lay.y_m, lay.section_index)]
    head = ("# 32 PSECR units of the left sole in shoe_left (x forward from the heel tip, y left) [m];\n"
            "# section = transverse section index (SFI Sec. 3.1). The right sole mirrors y.\n"
            "# Generated from shoe_floor_ros.core.psecr.layout.default_layout().\n")
    body = yaml.safe_dump({"sole_length_m": SOLE_LENGTH_M, "units": units}, sort_keys=False,
                          default_flow_style=None)
    return head + str(body)

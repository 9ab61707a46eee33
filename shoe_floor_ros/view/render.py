"""Colour images of the contact-patch fields for the viewer: pressure, friction traction,
stick/slip (NumPy + OpenCV; no rclpy, no Foxglove).

Every image covers the same fixed window of the ``<foot>_contact`` frame (docs/topics.md,
"Frames": origin at the rear tip of the contact patch, x forward, y left) at a fixed scale, so
images of successive samples are comparable: x runs to the right, y up (the foot seen from
above, toe to the right). Colour scales are fixed too (not per frame) and drawn with their unit
beside the map: pressure in kPa (``PressureField.pressure_pa``, SFI Sec. 3.1), friction as
the tangential traction of each beam, |f_f| / cell area in kPa (``FrictionField.friction_*_n``,
Sec. 3.2), and stick / slip per beam as three categories.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from shoe_floor_ros.core import checks
from shoe_floor_ros.core.interfaces import GridSpec

RGB = NDArray[np.uint8]
BACKGROUND = (72, 72, 72)          # no contact / outside the grid
TEXT = (235, 235, 235)
STICK = (46, 160, 67)              # green
SLIP = (220, 50, 47)               # red
FONT = cv2.FONT_HERSHEY_SIMPLEX


@dataclass(frozen=True)
class RenderScale:
    """The fixed window, resolution and colour limits of every rendered image."""

    x_min_m: float = -0.02
    x_max_m: float = 0.30
    y_min_m: float = -0.07
    y_max_m: float = 0.07
    px_per_m: float = 2000.0
    pressure_max_kpa: float = 500.0
    friction_max_kpa: float = 50.0

    def __post_init__(self) -> None:
        if not (self.x_max_m > self.x_min_m and self.y_max_m > self.y_min_m):
            raise ValueError(f"empty render window x {self.x_min_m}..{self.x_max_m}, "
                             f"y {self.y_min_m}..{self.y_max_m}")
        checks.positive(self, "px_per_m", "pressure_max_kpa", "friction_max_kpa")

    @property
    def map_size(self) -> tuple[int, int]:
        """(width, height) of the map area in pixels."""
        return (round((self.x_max_m - self.x_min_m) * self.px_per_m),
                round((self.y_max_m - self.y_min_m) * self.px_per_m))


TOP = 28        # title strip
BOTTOM = 26     # x axis labels
SIDE = 150      # colour bar / legend


class FieldRenderer:
    """Renders per-cell grid values into the fixed window; static parts are drawn once."""

    def __init__(self, scale: RenderScale | None = None) -> None:
        self.scale = scale or RenderScale()
        w, h = self.scale.map_size
        self.width, self.height = w + SIDE, h + TOP + BOTTOM
        # contact-frame coordinates of every map pixel centre (row 0 = y max)
        s = self.scale
        self._px_x = s.x_min_m + (np.arange(w) + 0.5) / s.px_per_m
        self._px_y = s.y_max_m - (np.arange(h) + 0.5) / s.px_per_m
        self._frames = {
            "pressure": self._base_with_bar("pressure [kPa]", s.pressure_max_kpa, cv2.COLORMAP_VIRIDIS),
            "friction": self._base_with_bar("traction [kPa]", s.friction_max_kpa, cv2.COLORMAP_INFERNO),
            "stick_slip": self._base_with_legend(),
        }
        self._lut = {"pressure": _lut(cv2.COLORMAP_VIRIDIS), "friction": _lut(cv2.COLORMAP_INFERNO)}

    # ---- per frame ----------------------------------------------------------------------------

    def pressure(self, grid: GridSpec, pressure_pa: NDArray[np.float64], mask: NDArray[np.bool_],
                 title: str) -> RGB:
        """Pressure map [kPa], fixed scale 0..``pressure_max_kpa`` (values above are clipped)."""
        return self._scalar("pressure", grid, pressure_pa / 1e3, mask, self.scale.pressure_max_kpa,
                            title)

    def friction(self, grid: GridSpec, friction_x_n: NDArray[np.float64],
                 friction_y_n: NDArray[np.float64], mask: NDArray[np.bool_], title: str) -> RGB:
        """Tangential traction |f_f| / cell area [kPa], fixed scale 0..``friction_max_kpa``."""
        traction_kpa = np.hypot(friction_x_n, friction_y_n) / grid.cell_area_m2 / 1e3
        return self._scalar("friction", grid, traction_kpa, mask, self.scale.friction_max_kpa, title)

    def stick_slip(self, grid: GridSpec, stick: NDArray[np.bool_], mask: NDArray[np.bool_],
                   title: str) -> RGB:
        """Categories per beam: stick (green), slip (red), no contact (background)."""
        cat = np.where(mask, np.where(stick, 1, 2), 0).astype(np.uint8)
        palette = np.array([BACKGROUND, STICK, SLIP], dtype=np.uint8)
        return self._compose("stick_slip", grid, cat, palette, title)

    def _scalar(self, kind: str, grid: GridSpec, values: NDArray[np.float64],
                mask: NDArray[np.bool_], vmax: float, title: str) -> RGB:
        v = np.nan_to_num(np.asarray(values, dtype=float), nan=0.0, posinf=vmax, neginf=0.0)
        idx = np.clip(np.rint(v / vmax * 255.0), 0, 255).astype(np.uint16) + 1   # 0 = no contact
        idx[~np.asarray(mask, dtype=bool)] = 0
        return self._compose(kind, grid, idx, self._lut[kind], title)

    def _compose(self, kind: str, grid: GridSpec, cell_index: NDArray[Any], palette: RGB,
                 title: str) -> RGB:
        """Pixels of the map area take ``palette[cell_index[cell]]`` of the cell under them."""
        img = self._frames[kind].copy()
        w, h = self.scale.map_size
        cells = np.asarray(cell_index).reshape(grid.ny, grid.nx) if grid.nx * grid.ny else None
        if cells is not None:
            ix = np.floor((self._px_x - grid.origin_x_m) / grid.cell_size_m).astype(np.int64)
            iy = np.floor((self._px_y - grid.origin_y_m) / grid.cell_size_m).astype(np.int64)
            okx, oky = (ix >= 0) & (ix < grid.nx), (iy >= 0) & (iy < grid.ny)
            if okx.any() and oky.any():
                cols, rows = np.nonzero(okx)[0], np.nonzero(oky)[0]
                sub = cells[np.ix_(iy[rows], ix[cols])]
                img[TOP + rows[0]:TOP + rows[-1] + 1, cols[0]:cols[-1] + 1] = palette[sub]
        self._axes(img, w, h)
        cv2.putText(img, title, (6, 19), FONT, 0.5, TEXT, 1, cv2.LINE_AA)
        return img

    # ---- static parts ---------------------------------------------------------------------------

    def _blank(self) -> RGB:
        img = np.zeros((self.height, self.width, 3), dtype=np.uint8)
        w, h = self.scale.map_size
        img[TOP:TOP + h, :w] = BACKGROUND
        return img

    def _axes(self, img: RGB, w: int, h: int) -> None:
        """5 cm ticks on x (labelled in cm) and y = 0, over the map."""
        s = self.scale
        for x_cm in range(int(np.ceil(s.x_min_m * 20)) * 5, int(s.x_max_m * 100) + 1, 5):
            px = round((x_cm / 100 - s.x_min_m) * s.px_per_m)
            cv2.line(img, (px, TOP + h), (px, TOP + h + 5), TEXT, 1)
            cv2.putText(img, str(x_cm), (px - 8, TOP + h + 18), FONT, 0.4, TEXT, 1, cv2.LINE_AA)
        y0 = TOP + round(s.y_max_m * s.px_per_m)
        if TOP <= y0 < TOP + h:
            cv2.line(img, (0, y0), (6, y0), TEXT, 1)
        cv2.putText(img, "x [cm]", (w + 16, TOP + h + 18), FONT, 0.4, TEXT, 1, cv2.LINE_AA)

    def _base_with_bar(self, label: str, vmax: float, cmap: int) -> RGB:
        img = self._blank()
        w, h = self.scale.map_size
        x0, x1 = w + 16, w + 40
        lut = _lut(cmap)
        ramp = np.linspace(256, 1, h).astype(np.int64)             # top = vmax
        img[TOP:TOP + h, x0:x1] = lut[ramp][:, None, :]
        for frac in (0.0, 0.25, 0.5, 0.75, 1.0):
            py = TOP + round((1 - frac) * (h - 1))
            cv2.line(img, (x1, py), (x1 + 4, py), TEXT, 1)
            cv2.putText(img, f"{frac * vmax:g}", (x1 + 7, py + 4), FONT, 0.4, TEXT, 1, cv2.LINE_AA)
        cv2.putText(img, label, (w + 8, 19), FONT, 0.45, TEXT, 1, cv2.LINE_AA)
        return img

    def _base_with_legend(self) -> RGB:
        img = self._blank()
        w, _ = self.scale.map_size
        for i, (name, colour) in enumerate((("stick", STICK), ("slip", SLIP),
                                            ("no contact", BACKGROUND))):
            y = TOP + 10 + 26 * i
            cv2.rectangle(img, (w + 16, y), (w + 34, y + 16), colour, -1)
            cv2.rectangle(img, (w + 16, y), (w + 34, y + 16), TEXT, 1)
            cv2.putText(img, name, (w + 40, y + 13), FONT, 0.45, TEXT, 1, cv2.LINE_AA)
        return img


def _lut(cmap: int) -> RGB:
    """Palette of 257 RGB colours: index 0 = no contact, 1..256 = the colour map's 0..255."""
    ramp = cv2.applyColorMap(np.arange(256, dtype=np.uint8).reshape(-1, 1), cmap)[:, 0, ::-1]
    return np.vstack([np.array([BACKGROUND], dtype=np.uint8), ramp]).astype(np.uint8)

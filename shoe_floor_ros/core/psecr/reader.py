"""The PSECR reader's logic without rclpy: frame -> sequence-checked, time-mapped, calibrated
unit forces with saturated / dead flags and the unit layout (SFI Sec. 2, Sec. 3.1)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from shoe_floor_ros.core.psecr import protocol
from shoe_floor_ros.core.psecr.calibration import (
    DEFAULT_CURVE_FORCE_N,
    DEFAULT_CURVE_RAW,
    STATUS_DEAD,
    STATUS_SATURATED,
    PsecrCalibration,
)
from shoe_floor_ros.core.psecr.layout import PsecrLayout, default_layout, load_layout
from shoe_floor_ros.core.stream.clock_sync import ClockSync
from shoe_floor_ros.core.stream.errors import ProtocolError
from shoe_floor_ros.core.stream.sequence import SequenceTracker
from shoe_floor_ros.resources import resource


@dataclass
class PsecrReaderConfig:
    """psecr_reader parameters."""

    foot: str = "left"
    bind_host: str = "127.0.0.1"
    listen_port: int = 50200
    allowed_sources: tuple[str, ...] = ("127.0.0.1",)
    n_units: int = protocol.N_UNITS
    layout_file: str = ""  # "" = built-in layout (config/psecr_layout.yaml holds the same)
    curve_raw: tuple[float, ...] = DEFAULT_CURVE_RAW
    curve_force_n: tuple[float, ...] = DEFAULT_CURVE_FORCE_N
    unit_gain: tuple[float, ...] = (1.0,) * protocol.N_UNITS
    unit_offset_raw: tuple[float, ...] = (100.0,) * protocol.N_UNITS
    saturation_raw: float = 4000.0
    dead_raw_max: float = 5.0
    dead_units: tuple[int, ...] = (-1,)
    stale_timeout_s: float = 0.05
    diagnostics_period_s: float = 0.5

    def __post_init__(self) -> None:
        if self.foot not in ("left", "right"):
            raise ValueError(f"foot must be 'left' or 'right', got {self.foot!r}")

    def calibration(self) -> PsecrCalibration:
        return PsecrCalibration(self.n_units, tuple(self.curve_raw), tuple(self.curve_force_n),
                                tuple(self.unit_gain), tuple(self.unit_offset_raw),
                                float(self.saturation_raw), float(self.dead_raw_max), tuple(self.dead_units))

    def layout(self) -> PsecrLayout:
        if not self.layout_file:
            lay = default_layout(self.foot)
        else:
            path = Path(self.layout_file)
            if not path.is_absolute() and not path.exists():
                path = resource(self.layout_file)   # "config/psecr_layout.yaml": the installed one
            lay = load_layout(path, self.foot)
        if lay.n_units != self.n_units:
            raise ValueError(f"layout has {lay.n_units} units, n_units is {self.n_units}")
        return lay


@dataclass(frozen=True)
class PsecrOutput:
    stamp_ns: int
    receive_ns: int
    sequence: int
    raw: np.ndarray
    force_n: np.ndarray
    status: np.ndarray


class PsecrReaderCore:
    def __init__(self, cfg: PsecrReaderConfig) -> None:
        self.cfg = cfg
        self.calibration = cfg.calibration()
        self.layout = cfg.layout()
        self.seq = SequenceTracker()
        self.clock = ClockSync()
        self.malformed: Counter[str] = Counter()
        self.published = 0
        self.saturated_frames = 0
        self.last_receive_ns: int | None = None
        self.last_device_ns: int | None = None
        self.last: PsecrOutput | None = None

    def process(self, data: bytes, receive_ns: int) -> PsecrOutput | None:
        try:
            frame = protocol.decode(data, self.cfg.n_units)
        except ProtocolError as exc:
            self.malformed[exc.reason] += 1
            return None
        if self.last_device_ns is not None and frame.device_time_ns < self.last_device_ns - 500_000_000:
            self.seq.expect_restart()  # the array rebooted: its clock went back
        res = self.seq.observe(frame.sequence)
        if not res.accepted:
            return None
        self.last_device_ns = frame.device_time_ns
        raw = np.asarray(frame.raw, float)
        force, status = self.calibration.apply(raw)
        if np.any(status & STATUS_SATURATED):
            self.saturated_frames += 1
        stamp = self.clock.update(frame.device_time_ns, receive_ns)
        out = PsecrOutput(stamp, receive_ns, frame.sequence, raw, force, status)
        self.last_receive_ns = receive_ns
        self.last = out
        self.published += 1
        return out

    def stale(self, now_ns: int) -> bool:
        return self.last_receive_ns is None or now_ns - self.last_receive_ns > self.cfg.stale_timeout_s * 1e9

    def unit_counts(self) -> tuple[int, int]:
        """(saturated, dead) units in the newest frame."""
        if self.last is None:
            return 0, 0
        st = self.last.status
        return int(np.count_nonzero(st & STATUS_SATURATED)), int(np.count_nonzero(st & STATUS_DEAD))

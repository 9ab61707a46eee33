"""Online device-clock -> host-clock mapping, robust to network jitter.

Network and scheduling delay only ever add to the arrival time, so for each datagram
``d = host_receive_ns - device_ns = offset + delay`` with ``delay >= 0``: the offset is the lower
envelope of ``d``. The estimator keeps the minimum of ``d`` per block of ``block_s`` device seconds
over the last ``n_blocks`` blocks and fits a line through those minima (offset + drift, the device
crystal's ppm error), so a burst of late packets never moves the estimate and drift is followed.
Before two blocks are complete the running minimum is used. A jump of ``d`` beyond ``reset_s`` from
the prediction (device reboot, clock step) restarts the estimate. The mapped stamp is clamped to
the receive time: a sample cannot have been taken after it arrived.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class ClockSync:
    def __init__(self, block_s: float = 0.25, n_blocks: int = 16, reset_s: float = 0.5) -> None:
        self.block_ns = int(block_s * 1e9)
        self.n_blocks = n_blocks
        self.reset_ns = int(reset_s * 1e9)
        self.resets = 0
        self._clear()

    def _clear(self) -> None:
        self._blocks: deque[tuple[float, float]] = deque(maxlen=self.n_blocks)  # (t_dev_s, dmin_ns rel)
        self._d0: int | None = None         # reference offset (ns), keeps the fit well conditioned
        self._t0: int | None = None         # device time origin (ns)
        self._block_start: int | None = None
        self._block_min: float = float("inf")
        self._block_t: float = 0.0
        self._run_min: float = float("inf")
        self._last_t: float = 0.0
        self._fit: tuple[float, float] | None = None  # (slope, intercept) of dmin vs t_dev_s

    @property
    def ready(self) -> bool:
        return self._d0 is not None

    def _predict_rel(self, t_s: float) -> float:
        if self._fit is not None:
            return self._fit[0] * t_s + self._fit[1]
        return self._run_min

    def update(self, device_ns: int, host_ns: int) -> int:
        """Feed one arrival; returns the sample's host-clock stamp [ns]."""
        d = host_ns - device_ns
        if self._d0 is not None and self._t0 is not None:
            t_s = (device_ns - self._t0) * 1e-9
            if abs((d - self._d0) - self._predict_rel(t_s)) > self.reset_ns or device_ns < self._t0:
                self.resets += 1
                self._clear()
        if self._d0 is None:
            self._d0, self._t0, self._block_start = d, device_ns, device_ns
        assert self._t0 is not None and self._block_start is not None
        rel = float(d - self._d0)
        t_s = (device_ns - self._t0) * 1e-9
        if device_ns - self._block_start >= self.block_ns:
            self._blocks.append((self._block_t, self._block_min))
            self._block_start, self._block_min = device_ns, float("inf")
            if len(self._blocks) >= 2:
                ts, ds = np.array(self._blocks).T
                slope, intercept = np.polyfit(ts, ds, 1)
                self._fit = (float(slope), float(intercept))
        if rel < self._block_min:
            self._block_min, self._block_t = rel, t_s
        self._run_min = min(self._run_min, rel)
        self._last_t = t_s
        return min(host_ns, self.to_host_ns(device_ns))

    def to_host_ns(self, device_ns: int) -> int:
        if self._d0 is None or self._t0 is None:
            raise RuntimeError("clock sync has no data yet")
        return device_ns + self._d0 + round(self._predict_rel((device_ns - self._t0) * 1e-9))

    @property
    def offset_s(self) -> float:
        """Current host - device offset [s] (0 before any data)."""
        if self._d0 is None:
            return 0.0
        return (self._d0 + self._predict_rel(self._last_t)) * 1e-9

    @property
    def drift_ppm(self) -> float:
        return 0.0 if self._fit is None else self._fit[0] * 1e-3  # ns/s -> ppm

"""Low-pass filtering of the total wrench before RCOF: causal online, zero-lag offline.

Butterworth low-pass in second-order sections (scipy.signal). Online: a causal ``sosfilt`` whose
state is carried sample to sample (it delays and smooths the heel-strike impact transient);
offline: ``sosfiltfilt`` (forward-backward, zero phase, squared magnitude response). The effect on
the early-stance RCOF of real recordings is measured in docs/rcof.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray


def _signal() -> Any:
    """scipy.signal, imported on first use (it costs ~0.6 s of node start-up when unused)."""
    from scipy import signal

    return signal


def design_lowpass(cutoff_hz: float, sample_rate_hz: float, order: int = 2) -> NDArray[np.float64]:
    """Butterworth low-pass as second-order sections; raises ValueError on a bad design."""
    if not (cutoff_hz > 0.0 and sample_rate_hz > 0.0):
        raise ValueError(f"cutoff {cutoff_hz} Hz and sample rate {sample_rate_hz} Hz must be > 0")
    if cutoff_hz >= 0.5 * sample_rate_hz:
        raise ValueError(f"cutoff {cutoff_hz} Hz must be below Nyquist ({0.5 * sample_rate_hz} Hz)")
    if order < 1:
        raise ValueError(f"filter order must be >= 1, got {order}")
    sos: NDArray[np.float64] = _signal().butter(order, cutoff_hz, btype="low", fs=sample_rate_hz,
                                                output="sos")
    return sos


class CausalLowpass:
    """Streaming Butterworth over ``n_channels`` channels (state carried between samples).

    The state is initialised to the steady state of the first sample (no start-up transient) and
    :meth:`reset` re-initialises it, e.g. after a gap in the data.
    """

    def __init__(self, cutoff_hz: float, sample_rate_hz: float, order: int = 2, n_channels: int = 3) -> None:
        self.sos = design_lowpass(cutoff_hz, sample_rate_hz, order)
        self._sig = _signal()
        self._zi_unit = self._sig.sosfilt_zi(self.sos)  # (n_sections, 2)
        self._zi: NDArray[np.float64] | None = None
        self.n_channels = n_channels

    def reset(self) -> None:
        self._zi = None

    def __call__(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Filter one sample (shape ``(n_channels,)``); non-finite input must be dropped first."""
        x = np.asarray(x, dtype=np.float64).reshape(self.n_channels, 1)
        if self._zi is None:
            self._zi = self._zi_unit[:, None, :] * x[None, :, :]
        y: NDArray[np.float64]
        y, self._zi = self._sig.sosfilt(self.sos, x, axis=1, zi=self._zi)
        return y[:, 0]

    def filter_block(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Filter a block of samples, shape ``(n, n_channels)``, continuing the state."""
        x = np.asarray(x, dtype=np.float64)
        if len(x) == 0:
            return x.copy()
        if self._zi is None:
            self._zi = self._zi_unit[:, None, :] * x[0][None, :, None]
        y: NDArray[np.float64]
        y, self._zi = self._sig.sosfilt(self.sos, x.T, axis=1, zi=self._zi)
        return y.T


def causal_lowpass(x: NDArray[np.float64], sample_rate_hz: float, cutoff_hz: float,
                   order: int = 2) -> NDArray[np.float64]:
    """Causal filter of a whole record (same result as :class:`CausalLowpass` sample by sample)."""
    x = np.asarray(x, dtype=np.float64)
    return CausalLowpass(cutoff_hz, sample_rate_hz, order, x.shape[1]).filter_block(x)


def zero_lag_lowpass(x: NDArray[np.float64], sample_rate_hz: float, cutoff_hz: float,
                     order: int = 2) -> NDArray[np.float64]:
    """Zero-phase (forward-backward) Butterworth along axis 0 (offline only)."""
    x = np.asarray(x, dtype=np.float64)
    sos = design_lowpass(cutoff_hz, sample_rate_hz, order)
    padlen = min(3 * (2 * len(sos) + 1), max(len(x) - 1, 0))
    if len(x) < 2:
        return x.copy()
    y: NDArray[np.float64] = _signal().sosfiltfilt(sos, x, axis=0, padlen=padlen)
    return y


def estimate_sample_rate_hz(stamp_ns: NDArray[np.int64]) -> float:
    """Sample rate from the median sample interval (robust to a few gaps); 0 if unknown."""
    t = np.asarray(stamp_ns, dtype=np.int64)
    if len(t) < 2:
        return 0.0
    dt = np.diff(t) * 1e-9
    dt = dt[dt > 0]
    if len(dt) == 0:
        return 0.0
    return float(1.0 / np.median(dt))

"""Values shared between the core's domains and the processors: stamped samples, wrenches.

Stamps are host-clock nanoseconds (docs/topics.md "Clocks"); seconds appear only at the edges
(CSV files, plots, log lines).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Generic, TypeVar

T = TypeVar("T")


@dataclass(frozen=True)
class Stamped(Generic[T]):
    """A value with the header stamp of the sample it belongs to [ns]."""

    stamp_ns: int
    value: T


@dataclass(frozen=True)
class StampedWrench:
    """A wrench sample (``geometry_msgs/WrenchStamped``): force [N], torque [N m], its frame."""

    stamp_ns: int
    fx_n: float
    fy_n: float
    fz_n: float
    tx_nm: float = 0.0
    ty_nm: float = 0.0
    tz_nm: float = 0.0

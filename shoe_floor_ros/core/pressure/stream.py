"""Per-foot streaming pressure estimation: sync -> contour choice -> estimator (node and stage).

The live node (``nodes/pressure_estimator.py``) and the offline stage
(``offline/stages/pressure.py``) both feed converted messages into :class:`FootPressure`, so the
same code, with the same synchronisation policy (:mod:`.sync`), runs in both.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from shoe_floor_ros.core.interfaces import CalibratedPsecrFrame, ContactPolygon, ForceInput
from shoe_floor_ros.core.pressure.estimator import (
    PressureEstimate,
    PressureEstimator,
    PressureEstimatorConfig,
    PressureFlags,
)
from shoe_floor_ros.core.pressure.stance_contour import (
    SoleOutlineConfig,
    StancePhaseConfig,
    StancePhaseTracker,
    stance_contour,
)
from shoe_floor_ros.core.pressure.sync import Matched, StampSync, SyncConfig

_BAD_INPUT = int(PressureFlags.BAD_INPUT)


@dataclass
class PressureStreamConfig:
    """All ``pressure_estimator`` parameters (nested groups become ``group.field``)."""

    estimator: PressureEstimatorConfig = field(default_factory=PressureEstimatorConfig)
    sync: SyncConfig = field(default_factory=SyncConfig)
    outline: SoleOutlineConfig = field(default_factory=SoleOutlineConfig)
    stance: StancePhaseConfig = field(default_factory=StancePhaseConfig)
    use_vision_contour: bool = True     # False: always the stance-model contour


@dataclass
class Wrench3:
    """The parts of a wrench the estimator needs: F_z [N], M_x, M_y [N m]."""

    fz_n: float
    mx_nm: float = 0.0
    my_nm: float = 0.0


class FootPressure:
    """One foot: synchronise, pick the contour, estimate. Returns (stamp_ns, estimate) pairs."""

    def __init__(self, cfg: PressureStreamConfig | None = None) -> None:
        self.cfg = cfg or PressureStreamConfig()
        self.sync = StampSync(self.cfg.sync)
        self.estimator = PressureEstimator(self.cfg.estimator)
        self.tracker = StancePhaseTracker(self.cfg.stance)
        self.published = 0
        self.bad_frames = 0
        self.no_contact = 0
        self.stance_contours = 0

    def add_psecr(self, stamp_ns: int, frame: CalibratedPsecrFrame) -> list[tuple[int, PressureEstimate]]:
        return self._run(self.sync.add_psecr(stamp_ns, frame))

    def add_wrench(self, stream: str, stamp_ns: int,
                   w: Wrench3) -> list[tuple[int, PressureEstimate]]:
        """``stream``: ``total`` (shoe frame), ``fore`` or ``hind`` (sensor frames, F_z used)."""
        return self._run(self.sync.add(stream, stamp_ns, w))

    def add_contour(self, stamp_ns: int,
                    polygon: ContactPolygon) -> list[tuple[int, PressureEstimate]]:
        if not self.cfg.use_vision_contour:
            return []
        return self._run(self.sync.add("contour", stamp_ns, polygon))

    def _run(self, matched: list[Matched]) -> list[tuple[int, PressureEstimate]]:
        return [(m.stamp_ns, self.process(m)) for m in matched]

    def process(self, m: Matched) -> PressureEstimate:
        tot: Wrench3 = m.partners["total"]
        fore: Wrench3 = m.partners["fore"]
        hind: Wrench3 = m.partners["hind"]
        forces = ForceInput(tot.fz_n, tot.mx_nm, tot.my_nm, hind.fz_n, fore.fz_n)
        s = self.tracker.update(m.stamp_ns, tot.fz_n)
        poly: Any = m.contour
        if poly is None or not poly.valid:
            poly = stance_contour(self.cfg.outline, s if s is not None else 0.5)
            self.stance_contours += 1
        est = self.estimator.estimate(poly, forces, m.psecr, s)
        self.published += 1
        if not est.valid:
            if est.flags & _BAD_INPUT:
                self.bad_frames += 1
            else:
                self.no_contact += 1
        return est

    def counters(self) -> dict[str, Any]:
        c = self.sync.counters
        return {"published": self.published, "bad_frames": self.bad_frames,
                "no_contact": self.no_contact, "stance_contours": self.stance_contours,
                "matched": c.matched, "unmatched": c.unmatched, "late": c.late,
                "overflow": c.overflow, "resets": c.resets, "pending": self.sync.pending}


__all__ = ["FootPressure", "PressureStreamConfig", "Wrench3"]

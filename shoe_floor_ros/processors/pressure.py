"""Pressure processor: PSECR + wrenches (+ vision contour) -> ``pressure/field`` of one foot.

SFI Sec. 3.1 through :class:`~shoe_floor_ros.core.pressure.stream.FootPressure`: inputs are
matched by header stamp within ``sync.window_s`` (:mod:`shoe_floor_ros.core.pressure.sync`); one
PressureField (frame ``<foot>_contact``, stamp = the PSECR stamp) per matched PSECR frame. Bad
frames are published with ``valid = false``, ``FLAG_BAD_INPUT`` and zeros.
"""

from __future__ import annotations

import time
from typing import Any

from shoe_floor_ros.core.interfaces import GridField, Stamped, StampedWrench
from shoe_floor_ros.core.pressure.estimator import PressureEstimate
from shoe_floor_ros.core.pressure.stream import FootPressure, PressureStreamConfig, Wrench3
from shoe_floor_ros.core.pressure.synthetic import warm_up_estimator
from shoe_floor_ros.msgconv.pressure import (
    build_pressure_field,
    published_field,
    rclpy_pressure_types,
    rosbags_pressure_types,
)
from shoe_floor_ros.processors.base import Health, Output, Processor
from shoe_floor_ros.processors.values import (
    decode_contour,
    decode_psecr,
    decode_wrench,
)

#: wrench input topic -> the FootPressure stream it feeds
WRENCH_STREAMS = {"ft/total_wrench": "total", "ft/forefoot/wrench": "fore",
                  "ft/hindfoot/wrench": "hind"}
OUTPUT = "pressure/field"


class PressureProcessor(Processor):
    node_name = "pressure_estimator"
    diag_name = "pressure"
    config_class = PressureStreamConfig

    def __init__(self, cfg: PressureStreamConfig, foot: str, live: bool = True) -> None:
        super().__init__(cfg, foot, live)
        self.cfg = cfg
        self.core = FootPressure(cfg)
        warm_up_estimator(self.core.estimator)   # no first-frame compile stall (numba kernels)
        self.types = rclpy_pressure_types() if live else rosbags_pressure_types()
        self.frame = f"{foot}_contact"
        self.decoders = {"psecr/readings": decode_psecr,
                         **{t: decode_wrench for t in WRENCH_STREAMS},
                         "contact/contour": decode_contour}
        self.outputs = (OUTPUT,)
        self.fields = 0
        self.valid_fields = 0
        #: time in :meth:`step`, every input (filing, matching, the estimate): ``ms_per_frame``
        self.compute_s = 0.0

    def step(self, topic: str, value: Any, now_ns: int | None) -> list[Output]:
        t0 = time.perf_counter()
        if topic == "psecr/readings":
            results = self.core.add_psecr(value.stamp_ns, value.value)
        elif topic == "contact/contour":
            results = self.core.add_contour(value.stamp_ns, value.value)
        else:
            w: StampedWrench = value
            results = self.core.add_wrench(WRENCH_STREAMS[topic], w.stamp_ns,
                                           Wrench3(w.fz_n, w.tx_nm, w.ty_nm))
        self.compute_s += time.perf_counter() - t0
        if results:
            self.fields += len(results)
            self.valid_fields += sum(1 for _, e in results if e.valid)
        return [(OUTPUT, Stamped(stamp, est)) for stamp, est in results]

    def encode(self, topic: str, out: Stamped[PressureEstimate], now_ns: int | None) -> Any:
        return build_pressure_field(self.types, out.value, out.stamp_ns, self.frame)

    def handoff(self, topic: str, out: Stamped[PressureEstimate]) -> Stamped[GridField | None]:
        return Stamped(out.stamp_ns, published_field(out.value))

    def health(self) -> Health:
        c = self.core.counters()
        h = Health({**c, "malformed": self.malformed.count,
                    "ms_per_frame": 1e3 * self.compute_s / max(self.fields, 1)})
        if (c["bad_frames"] or self.malformed.count or c["unmatched"] or c["late"]
                or c["overflow"] or c["resets"]):
            h.warning = (f"{c['bad_frames']} bad frames, {self.malformed.count} malformed, "
                         f"{c['unmatched']} unmatched, {c['late']} late, "
                         f"{c['overflow']} overflowed, {c['resets']} resets (stamps jumped back)")
        return h

    def banner(self) -> str:
        return (f"foot={self.foot} cell_size_m={self.cfg.estimator.cell_size_m:g} "
                f"legendre_order={self.cfg.estimator.legendre_order} ready")

"""Offline twin of ``slip_predictor``: the same :class:`SlipPredictor` core per foot.

Consumes ``/<foot>/pressure/field`` (a PressureField message, decoded from the bag or emitted by
the pressure stage, or a core :class:`~shoe_floor_ros.core.grid.GridField`),
``/<foot>/ft/total_wrench`` and, when present, ``/<foot>/contact/dots``. Emits
``/<foot>/friction/field`` and ``/<foot>/slip/alerts`` as rosbags messages (what the live node
publishes; alert header.stamp = trigger stamp offline). Writes ``friction_<foot>.csv``: one
row per solved frame (``FRAME_COLUMNS``). (``alerts.csv``, every emitter's alerts, is written by
the report module's ``AlertsCsv`` from the ``slip/alerts`` this stage emits.)

Parameters: the ``/<foot>/slip_predictor`` entry of the params file.
"""

from __future__ import annotations

import csv
import time
from pathlib import Path
from typing import Any

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.friction.alerts import Alert
from shoe_floor_ros.core.friction.predictor import (
    SlipPredictor,
    SlipPredictorConfig,
    StampPairer,
    VisionLatch,
)
from shoe_floor_ros.core.friction.solver import FrictionResult
from shoe_floor_ros.core.grid import GridField
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.friction import (
    build_friction_field,
    build_slip_alert,
    rosbags_friction_types,
    vision_slip_fraction,
)
from shoe_floor_ros.msgconv.pressure import field_from_msg
from shoe_floor_ros.msgconv.wrench import wrench_force, wrench_stamp_ns
from shoe_floor_ros.offline.pipeline import Envelope, Stage

FRAME_COLUMNS = ("stamp_s", "beam_count", "slip_fraction", "global_slip", "mu", "demand_n",
                 "capacity_n", "iterations", "residual_n", "converged", "max_deflection_m",
                 "solve_ms")


def predictor_config(params: dict[str, dict[str, Any]], foot: str) -> SlipPredictorConfig:
    cfg = config_from_dict(SlipPredictorConfig, node_params(params, f"/{foot}/slip_predictor"))
    cfg.foot = cfg.foot or foot
    return cfg


class SlipStage(Stage):
    name = "slip"

    def __init__(self, foot: str, cfg: SlipPredictorConfig) -> None:
        super().__init__()
        self.name = f"slip_{foot}"
        self.foot = foot
        self.core = SlipPredictor(cfg)
        self.pairer = StampPairer(int(cfg.pair_tolerance_s * 1e9))
        self.types: Any = None
        self.inputs = tuple(f"/{foot}/{t}" for t in
                            ("pressure/field", "ft/total_wrench", "contact/dots"))
        self.outputs = (f"/{foot}/friction/field", f"/{foot}/slip/alerts")
        self.alerts: list[Alert] = []
        self.frames: list[list[Any]] = []
        self.malformed = 0
        self.compute_s = 0.0
        self.vision = VisionLatch()

    def on_message(self, env: Envelope) -> None:
        rel = env.topic.split("/", 2)[2]
        msg = env.payload
        try:
            if rel == "pressure/field":
                if isinstance(msg, GridField):
                    # a core object carries no stamp of its own: the log time is the sample's
                    pairs = self.pairer.add_field(env.log_time_ns, msg)
                else:
                    fld = field_from_msg(msg) if msg.valid else None
                    pairs = self.pairer.add_field(stamp_to_ns(msg.header.stamp), fld)
            elif rel == "ft/total_wrench":
                pairs = self.pairer.add_wrench(wrench_stamp_ns(msg), *wrench_force(msg))
            else:
                self.vision.add(stamp_to_ns(msg.header.stamp), vision_slip_fraction(msg))
                return
        except (AttributeError, TypeError, ValueError):
            self.malformed += 1
            return
        for stamp, fld, w in pairs:
            vis = self.vision.at(stamp)
            t0 = time.perf_counter()
            res, alerts = self.core.update(stamp, fld, w.fx_n, w.fy_n, w.fz_n, vis)
            dt = time.perf_counter() - t0
            self.compute_s += dt
            if res is not None:
                self.frames.append(self._row(stamp, res, dt))
            self._emit(env.log_time_ns, stamp, res, fld, alerts)

    def _emit(self, log_ns: int, stamp: int, res: FrictionResult | None, fld: GridField | None,
              alerts: list[Alert]) -> None:
        if self.types is None:
            self.types = rosbags_friction_types()
        self.emit(self.outputs[0], log_ns, build_friction_field(
            self.types, res, stamp, f"{self.foot}_contact", None if fld is None else fld.grid))
        for a in alerts:
            self.alerts.append(a)
            self.emit(self.outputs[1], log_ns,
                      build_slip_alert(self.types, a, a.stamp_ns, f"shoe_{self.foot}"))

    @staticmethod
    def _row(stamp: int, r: FrictionResult, dt: float) -> list[Any]:
        return [f"{stamp / 1e9:.6f}", r.beam_count, f"{r.slip_fraction:.4f}", int(r.global_slip),
                f"{r.mu:.4g}", f"{r.demand_n:.4f}", f"{r.capacity_n:.4f}", r.iterations,
                f"{r.residual_n:.3e}", int(r.converged), f"{r.max_deflection_m():.4e}",
                f"{1e3 * dt:.3f}"]

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None:
            with (out_dir / f"friction_{self.foot}.csv").open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(FRAME_COLUMNS)
                w.writerows(self.frames)
        c = self.core.counters
        return {"frames": len(self.frames), "alerts": len(self.alerts), "bad_input": c.bad_input,
                "unconverged": c.unconverged, "malformed": self.malformed,
                "ms_per_frame": round(1e3 * self.compute_s / max(len(self.frames), 1), 3)}


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    return [SlipStage(foot, predictor_config(params, foot)) for foot in feet]

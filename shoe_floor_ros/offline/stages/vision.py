"""Offline twin of ``contour_extractor``: :class:`~shoe_floor_ros.processors.vision.VisionProcessor`
through the generic :class:`~shoe_floor_ros.offline.processor_stage.ProcessorStage`.

Consumes ``/camera/image_raw``, ``/camera/image_compressed`` and ``/camera/camera_info`` and
emits ``/<foot>/contact/contour`` and ``/<foot>/contact/dots`` (to the pressure and slip stages
as the contour polygon and the slip fraction, no message in between). The foot is the one whose
``/<foot>/contour_extractor`` has parameters in the params file (its ``foot``, ``camera.*``,
``vision.*`` and ``layout.*`` are used), else the first foot. Writes ``vision_<foot>.csv`` (one
row per frame: ``COLUMNS``). Undecodable frames are counted, dropped.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from shoe_floor_ros.config import config_from_dict, node_params
from shoe_floor_ros.core.vision.pipeline import (
    DOT_LOST,
    DOT_SLIP,
    DOT_STICK,
    ContourExtractorConfig,
    FrameResult,
)
from shoe_floor_ros.offline.pipeline import Stage
from shoe_floor_ros.offline.processor_stage import ProcessorStage
from shoe_floor_ros.processors.vision import CONTOUR, VisionProcessor

COLUMNS = ("t_s", "valid", "reason", "contour_valid", "area_m2", "length_m", "dots", "stick", "slip",
           "lost", "slip_area_fraction", "landmarks", "process_ms")


def extractor_config(params: dict[str, dict[str, Any]], foot: str) -> ContourExtractorConfig:
    return config_from_dict(ContourExtractorConfig, node_params(params, f"/{foot}/contour_extractor"))


class VisionStage(ProcessorStage):
    proc: VisionProcessor

    def __init__(self, foot: str, cfg: ContourExtractorConfig) -> None:
        super().__init__(VisionProcessor(cfg, foot, live=False), name="vision")
        self.rows: list[list[Any]] = []

    def record(self, topic: str, out: FrameResult) -> None:
        if topic != CONTOUR:
            return
        res, st = out, out.state
        self.rows.append([f"{res.stamp_ns / 1e9:.6f}", int(res.valid), res.reason,
                          int(res.contour.valid), f"{res.contour.area_m2:.6e}",
                          f"{res.contour.length_m:.5f}", len(st), int((st == DOT_STICK).sum()),
                          int((st == DOT_SLIP).sum()), int((st == DOT_LOST).sum()),
                          f"{res.slip_area_fraction:.4f}", res.landmarks_found,
                          f"{1e3 * res.process_s:.3f}"])

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        if out_dir is not None and self.rows:
            with (out_dir / f"vision_{self.foot}.csv").open("w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(COLUMNS)
                w.writerows(self.rows)
        p = self.proc
        if not p.frames and not p.malformed.count:
            return {}
        ms = [float(r[-1]) for r in self.rows]
        return {"foot": self.foot, "frames": p.frames, "valid_frames": p.frames - p.invalid,
                "dropped": p.malformed.count, "rescaled": p.rescaled,
                "mean_process_ms": sum(ms) / len(ms) if ms else 0.0,
                "errors": p.malformed.first_errors[:3]}


def build(params: dict[str, dict[str, Any]], feet: list[str]) -> list[Stage]:
    if not feet:
        return []
    configured = [f for f in feet if any(k.endswith(f"/{f}/contour_extractor") for k in params)]
    foot = configured[0] if configured else feet[0]
    return [VisionStage(foot, extractor_config(params, foot))]

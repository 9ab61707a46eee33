"""``alerts.csv``: every alert emitter's alerts of every foot, one row each, in trigger-stamp order.

Consumes ``/<foot>/slip/alerts`` (slip predictor) and ``/<foot>/rcof/alerts`` (RCOF monitor) as
emitted by the earlier stages (or recorded in the bag when those stages do not run), so the RCOF
monitor's alerts are there also when no pressure field exists (an imported force-plate trial).
Columns ``ALERT_COLUMNS``, the same for both emitters: ``stamp_s`` = the triggering sample's
stamp (s), ``emitter`` (slip_predictor, fused, rcof_monitor), ``source`` = the deciding
evidence, ``evidence`` = every agreeing one.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from shoe_floor_ros.core.friction.alerts import SOURCE_NAMES
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.friction import ALERT_TYPE_NAMES
from shoe_floor_ros.offline.pipeline import Envelope, Stage

ALERT_COLUMNS = ("stamp_s", "type", "emitter", "source", "foot", "evidence", "rcof", "rcof_valid",
                 "available_cof", "slip_fraction", "confidence", "sequence")
EMITTERS = {"slip/alerts": "slip_predictor", "rcof/alerts": "rcof_monitor"}


def _evidence_names(mask: int) -> str:
    return "+".join(n for b, n in sorted(SOURCE_NAMES.items()) if mask & b)


def alert_row(msg: Any, foot: str, emitter: str) -> dict[str, Any]:
    """One ``alerts.csv`` row of a SlipAlert message (either emitter's: the same columns)."""
    source = SOURCE_NAMES.get(int(msg.source), str(msg.source))
    if source == "fused":           # the fused wrench detector's alerts share slip/alerts
        emitter = "fused"
    return {"stamp_s": f"{stamp_to_ns(msg.trigger_stamp) / 1e9:.6f}",
            "type": ALERT_TYPE_NAMES.get(int(msg.type), str(msg.type)), "emitter": emitter,
            "source": source, "foot": foot,
            "evidence": _evidence_names(int(msg.evidence_mask)), "rcof": f"{float(msg.rcof):.4f}",
            "rcof_valid": int(bool(msg.rcof_valid)), "available_cof": f"{float(msg.available_cof):.4g}",
            "slip_fraction": f"{float(msg.slip_fraction):.4f}",
            "confidence": f"{float(msg.confidence):.3f}", "sequence": int(msg.sequence)}


def _order(r: dict[str, Any]) -> tuple[float, str, str, int]:
    return float(r["stamp_s"]), r["foot"], r["emitter"], int(r["sequence"])


class AlertsCsv(Stage):
    """Every emitter's alerts of every foot into one ``alerts.csv``, in trigger-stamp order."""

    name = "alerts"

    def __init__(self, feet: list[str] | tuple[str, ...]) -> None:
        super().__init__()
        self.inputs = tuple(f"/{f}/{t}" for f in feet for t in EMITTERS)
        self.rows: list[dict[str, Any]] = []
        self.malformed = 0

    def on_message(self, env: Envelope) -> None:
        foot, rel = env.topic.split("/", 2)[1:]
        try:
            self.rows.append(alert_row(env.payload, foot, EMITTERS[rel]))
        except (AttributeError, TypeError, ValueError):
            self.malformed += 1

    def records(self) -> list[dict[str, Any]]:
        """The rows in order with numbers as numbers (what the report tabulates and scores)."""
        out = []
        for r in sorted(self.rows, key=_order):
            rec: dict[str, Any] = dict(r)
            for k in ("stamp_s", "rcof", "available_cof", "slip_fraction", "confidence"):
                rec[k] = float(r[k])
            out.append(rec)
        return out

    def finish(self, out_dir: Path | None) -> dict[str, Any]:
        self.rows.sort(key=_order)
        if out_dir is not None:
            with (out_dir / "alerts.csv").open("w", newline="") as fh:
                w = csv.DictWriter(fh, ALERT_COLUMNS)
                w.writeheader()
                w.writerows(self.rows)
        counts: dict[str, int] = {"malformed": self.malformed} if self.malformed else {}
        for r in self.rows:
            k = f"{r['foot']}_{r['emitter']}_{r['type']}"
            counts[k] = counts.get(k, 0) + 1
        return counts



def build(params: dict[str, dict[str, Any]], feet: list[str] | tuple[str, ...]) -> list[Stage]:
    return [AlertsCsv(feet)]

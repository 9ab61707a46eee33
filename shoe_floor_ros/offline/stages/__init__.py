"""Offline stages, in pipeline order. Each module defines ``build(params, feet) -> list[Stage]``.

``params`` maps node FQN patterns to flat parameter dicts (see
:func:`shoe_floor_ros.config.load_params_file`), so offline runs use the live graph's settings
(use :func:`shoe_floor_ros.config.node_params` with the node's FQN, e.g. ``/left/rcof_monitor``).
"""

from __future__ import annotations

import importlib
from typing import Any

# Order matters: a stage sees the outputs of the stages before it.
STAGE_MODULES: list[str] = ["rcof", "vision", "pressure", "slip", "report"]


def build_stages(params: dict[str, dict[str, Any]], feet: list[str],
                 only: list[str] | None = None) -> list[Any]:
    """The stages of ``STAGE_MODULES`` (or of the modules in ``only``), in pipeline order."""
    stages: list[Any] = []
    for mod in STAGE_MODULES:
        if only and mod not in only:
            continue
        stages += importlib.import_module(f"shoe_floor_ros.offline.stages.{mod}").build(params, feet)
    return stages

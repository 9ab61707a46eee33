"""Offline stages, in pipeline order. Each module defines ``build(params, feet) -> list[Stage]``.

``params`` maps node FQN patterns to flat parameter dicts (see
:func:`shoe_floor_ros.config.load_params_file`), so offline runs use the live graph's settings
(use :func:`shoe_floor_ros.config.node_params` with the node's FQN, e.g. ``/left/rcof_monitor``).
"""

# Order matters: a stage sees the outputs of the stages before it.
STAGE_MODULES: list[str] = ["rcof", "vision", "pressure", "slip", "alerts", "report"]

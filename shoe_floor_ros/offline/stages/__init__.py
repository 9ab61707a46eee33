"""Offline stages, in pipeline order. Each module defines ``build(params, feet) -> list[Stage]``.

``params`` is the flat parameter dict per node FQN from the params file (see
:func:`shoe_floor_ros.config.load_params_file`), so offline runs use the live graph's settings.
"""

# order matters: a stage sees the outputs of the stages before it
STAGE_MODULES: list[str] = []

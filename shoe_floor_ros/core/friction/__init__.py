"""Friction / slip distribution: the beam-spring network of SFI Sec. 3.2, Algorithm 1.

- :mod:`.material` — sole material (Gent Shore A -> E), bending stiffness k_b = 3EI/h^3.
- :mod:`.network` — beams from a pressure :class:`~shoe_floor_ros.core.grid.GridField`.
- :mod:`.solver_numba`, :mod:`.solver_python` — the same projected Gauss-Seidel kernel (numba
  and plain Python loops); :mod:`.solver` drives them (per-frame ramp or stateful mode).
- :mod:`.alerts` — partial-slip / onset / termination alerts with hysteresis and debounce.

See ``docs/friction.md`` for the formulation and its guarantees.
"""

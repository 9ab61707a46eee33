"""Normal-load distribution model of SFI Sec. 3.1 (log-normal x Legendre), numpy only.

- :mod:`.contact_frame` -- contact frame B and the contour branches y+(x), y-(x)
- :mod:`.lognormal`     -- the longitudinal log-normal terms (Eq. 1)
- :mod:`.legendre`      -- the lateral Legendre shape and its constrained fit (Eq. 2-3)
- :mod:`.model`         -- the forward model: parameters -> pressure on a grid [Pa]
- :mod:`.estimator`     -- the fit from PSECR + F/T + contour
- :mod:`.stance_contour`-- a sole outline clipped by the stance phase (no vision contour)
"""

from shoe_floor_ros.core.pressure.model import (
    PressureModelParams,
    default_grid,
    evaluate_pressure,
    field_cop,
    field_total_force_n,
)

__all__ = ["PressureModelParams", "default_grid", "evaluate_pressure", "field_cop",
           "field_total_force_n"]

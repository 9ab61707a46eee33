"""Sole material and floor friction (SFI Sec. 2-3.2, Table 1; WEAR Gent relation).

Beam bending stiffness of a square c x c cantilever of height h (SFI Sec. 3.2):
k_b = 3 E I / h^3 with I = c^4 / 12.  Young's modulus from Shore A hardness by Gent's relation
(WEAR, read in MODELS Sec. 5): E[MPa] = 0.0981 (56 + 7.62 S) / (0.138 (254 - 2.54 S)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def shore_a_to_youngs_pa(shore_a: float) -> float:
    """Gent's relation (WEAR): Young's modulus [Pa] from Shore A hardness (valid 0 < S < 100)."""
    s = float(shore_a)
    if not (math.isfinite(s) and 0.0 < s < 100.0):
        raise ValueError(f"Shore A hardness must be in (0, 100), got {shore_a}")
    e_mpa = 0.0981 * (56.0 + 7.62 * s) / (0.138 * (254.0 - 2.54 * s))
    return e_mpa * 1e6


def beam_bending_stiffness_n_per_m(youngs_pa: float, cell_size_m: float, height_m: float) -> float:
    """k_b = 3 E I / h^3, I = c^4 / 12 (SFI Sec. 3.2)."""
    inertia_m4 = cell_size_m ** 4 / 12.0
    return 3.0 * youngs_pa * inertia_m4 / height_m ** 3


@dataclass(frozen=True)
class SoleMaterial:
    """Outsole layer modelled by the beams: Young's modulus and thickness h (beam height)."""

    youngs_pa: float
    thickness_m: float
    name: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.youngs_pa) and self.youngs_pa > 0):
            raise ValueError(f"youngs_pa must be > 0, got {self.youngs_pa}")
        if not (math.isfinite(self.thickness_m) and self.thickness_m > 0):
            raise ValueError(f"thickness_m must be > 0, got {self.thickness_m}")

    @staticmethod
    def from_shore_a(shore_a: float, thickness_m: float, name: str = "") -> SoleMaterial:
        return SoleMaterial(shore_a_to_youngs_pa(shore_a), thickness_m, name)

    def bending_stiffness_n_per_m(self, cell_size_m: float) -> float:
        return beam_bending_stiffness_n_per_m(self.youngs_pa, cell_size_m, self.thickness_m)


#: SFI Sec. 2: hard sole 5 mm polyurethane Shore 70A; soft sole 10 mm neoprene Shore 30A.
HARD_SOLE = SoleMaterial.from_shore_a(70.0, 0.005, "hard (PU 70A, 5 mm)")
SOFT_SOLE = SoleMaterial.from_shore_a(30.0, 0.010, "soft (neoprene 30A, 10 mm)")


@dataclass(frozen=True)
class FloorFriction:
    """Static and dynamic (kinetic) COF of a sole/floor pair (SFI Table 1)."""

    mu_static: float
    mu_dynamic: float
    name: str = ""

    def __post_init__(self) -> None:
        for v in (self.mu_static, self.mu_dynamic):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"friction coefficients must be > 0, got {v}")


#: SFI Table 1 (confirmed by the text): dry 1.05 / 0.75, soap 0.55 / 0.1.
DRY = FloorFriction(1.05, 0.75, "dry")
SOAP = FloorFriction(0.55, 0.10, "soap")

"""Lateral Legendre shape of the normal-load model (SFI Sec. 3.1, Eq. 2-3).

g(u) = sum_{i=0..N} a_i P_i(u), u = -1 + 2 (y - y-(x)) / (y+(x) - y-(x)), with a_0 = 1 (the mean of
g over u in [-1, 1] is a_0, so g is the section's pressure relative to its mean) and zero load at
both contour edges: g(1) = g(-1) = 0. The free coefficients a_1..a_N are fitted to the normalised
PSECR readings of the section by least squares in the null space of the edge constraints, with a
small Tikhonov term on the deviation from the zero-edge parabola g0 = 1 - P_2 (= 1.5 (1 - u^2)):
the solution is unique for any number of units. n_x = 1 (or fewer rows than free unknowns) is
under-determined: the answer is then the minimum-norm deviation from g0 that fits the rows (to
within the regularisation), and a section without data gets g0 itself.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.polynomial import legendre as npleg

MAX_ORDER = 5


@dataclass(frozen=True)
class EdgeConstraints:
    """a = a_p + Z z for the free coefficients a_1..a_N (N = order) meeting g(+-1) = 0."""

    order: int
    particular: np.ndarray     # (N,)   g0 = 1 - P_2 (order >= 2); min-norm LSQ for order 1
    null_basis: np.ndarray     # (N, k) orthonormal basis of their null space
    consistent: bool           # False for order 1 (a_0 = 1 cannot vanish at both edges)


@cache
def edge_constraints(order: int) -> EdgeConstraints:
    if not 1 <= order <= MAX_ORDER:
        raise ValueError(f"legendre order must be 1..{MAX_ORDER}, got {order}")
    i = np.arange(1, order + 1)
    C = np.vstack([np.ones(order), (-1.0) ** i])          # P_i(1) = 1, P_i(-1) = (-1)^i
    d = np.array([-1.0, -1.0])                             # minus a_0 P_0(+-1)
    a_p = np.linalg.pinv(C) @ d
    if order >= 2:
        a_p = np.zeros(order)
        a_p[1] = -1.0                                      # a_2 = -1: the parabola 1 - P_2
    _, s, vt = np.linalg.svd(C)
    rank = int(np.sum(s > 1e-12))
    Z = vt[rank:].T.copy()
    consistent = bool(np.allclose(C @ a_p, d))
    return EdgeConstraints(order, a_p, Z, consistent)


def default_coefficients(order: int) -> np.ndarray:
    """a_0..a_N with no data: the zero-edge parabola 1 - P_2 (order 1: the constant 1)."""
    return np.concatenate([[1.0], edge_constraints(order).particular])


def fit_sections(u: np.ndarray, f: np.ndarray, valid: np.ndarray, order: int,
                 regularisation: float = 1e-4,
                 vander: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Fit a_0..a_N for many sections at once.

    ``u``, ``f``, ``valid``: (n_sections, max_units) unit positions u_j, normalised readings
    f_j = F_sj / (S_Cx K) and a mask of the rows to use (padding and bad units False).
    ``vander``: ``legvander(u, order)`` if already computed.
    Returns ``(coefficients (n_sections, N+1), underdetermined (n_sections,) bool)``.
    """
    ec = edge_constraints(order)
    n_sec = u.shape[0]
    coeffs = np.tile(default_coefficients(order), (n_sec, 1))
    n_valid = valid.sum(axis=1) if n_sec else np.zeros(0, int)
    k = ec.null_basis.shape[1]
    under = n_valid < k
    if k == 0 or n_sec == 0:
        return coeffs, under
    w = valid.astype(float)
    full = npleg.legvander(u, order) if vander is None else vander
    V = full[..., 1:] * w[..., None]                                  # (S, J, N)
    b = (np.where(valid, f, 0.0) - 1.0) * w                          # minus a_0 P_0
    A = V @ ec.null_basis                                            # (S, J, k)
    rhs = b - V @ ec.particular                                      # (S, J)
    G = np.swapaxes(A, 1, 2) @ A + regularisation * np.eye(k)       # (S, k, k), SPD
    h = np.einsum("sjk,sj->sk", A, rhs)
    z = np.linalg.solve(G, h[..., None])[..., 0]
    coeffs[:, 1:] = ec.particular + z @ ec.null_basis.T
    return coeffs, under


def fit_section_lstsq(u: np.ndarray, f: np.ndarray, order: int,
                      regularisation: float = 1e-4) -> np.ndarray:
    """Reference solver for one section with numpy.linalg.lstsq on the stacked system."""
    ec = edge_constraints(order)
    k = ec.null_basis.shape[1]
    if k == 0:
        return default_coefficients(order)
    V = npleg.legvander(np.asarray(u, float), order)[:, 1:]
    A = np.vstack([V @ ec.null_basis, np.sqrt(regularisation) * np.eye(k)])
    rhs = np.concatenate([np.asarray(f, float) - 1.0 - V @ ec.particular, np.zeros(k)])
    z = np.linalg.lstsq(A, rhs, rcond=None)[0]
    return np.concatenate([[1.0], ec.particular + ec.null_basis @ z])


def evaluate_shape(u: np.ndarray, coefficients: np.ndarray) -> np.ndarray:
    """g(u) = sum a_i P_i(u) with per-column coefficients.

    ``u``: (ny, nx); ``coefficients``: (nx, N+1) (one set per grid column) or (N+1,).
    """
    c = np.asarray(coefficients, float)
    order = c.shape[-1] - 1
    V = npleg.legvander(u, order)                                    # (ny, nx, N+1)
    if c.ndim == 1:
        out: np.ndarray = V @ c
        return out
    field: np.ndarray = np.einsum("yxi,xi->yx", V, c)
    return field

"""Driver of the beam-spring friction solver: per-frame ramp (the paper) or stateful (live).

SFI Sec. 3.2, Algorithm 1; the kernel is in :mod:`.solver_numba` (default) and its pure-Python
reference :mod:`.solver_python` (backend ``"python"``: the network and the state around it in
NumPy, the solver in Python loops). Guarantees of the returned state (docs/friction.md, MODELS
Sec. 3), whatever the mode:

- global slip exactly when |F_f| >= mu sum f_z^i (and |F_f| > 0): decided before solving, so
  it never depends on convergence; every beam then slips with f_f^i = mu f_z^i F_f / |F_f|;
- otherwise sum_i f_f^i = F_f: exact by construction of the sole position U up to what the
  cone projection of not fully converged beams removes (``residual_n``), which is put back on
  the stick beams within their cone margin, so the balance holds to round-off;
- |f_f^i| <= mu f_z^i for every beam (projected), slipping beams on the cone;
- bounded work (``max_iterations`` sweeps per increment, ``max_ramp_steps`` increments) and
  finite output for f_z = 0 beams, zero resultant, tiny mu, one-beam patches.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field

import numpy as np

from shoe_floor_ros.core.friction import frame_numba, solver_numba, solver_python
from shoe_floor_ros.core.friction.material import SoleMaterial
from shoe_floor_ros.core.friction.network import BeamNetwork, build_network
from shoe_floor_ros.core.interfaces import GridField, GridSpec

BACKENDS = {"numba": solver_numba, "python": solver_python}


@dataclass
class FrictionSolverConfig:
    """Accuracy / time knobs (bench: ``shoe-floor bench friction``)."""

    relaxation: float = 1.3          # over-relaxation omega of the Gauss-Seidel step, (0, 2)
    tolerance_n: float = 1e-5        # E_thresh: stop when max_i K_i |dp^i| of a sweep <= this [N]
    tolerance_rel: float = 1e-4      # ... or <= this x the mean beam load max(|F_f|, 1e-3 cap) / N
    max_iterations: int = 300        # sweeps per load increment
    ramp_step_n: float = 5.0         # ramp mode: Delta F_f [N]
    max_ramp_steps: int = 200        # ramp mode: cap on increments per frame
    substeps: int = 1                # stateful mode: increments from the previous to this F_f
    collective: bool = True          # collective (rigid-mode) step after each sweep
    backend: str = "numba"           # "numba" or "python" (the pure-Python reference)

    def __post_init__(self) -> None:
        if not (0.0 < self.relaxation < 2.0):
            raise ValueError(f"relaxation must be in (0, 2), got {self.relaxation}")
        if not (self.tolerance_n > 0 and math.isfinite(self.tolerance_n)):
            raise ValueError(f"tolerance_n must be > 0, got {self.tolerance_n}")
        if not (self.tolerance_rel > 0 and math.isfinite(self.tolerance_rel)):
            raise ValueError(f"tolerance_rel must be > 0, got {self.tolerance_rel}")
        for name in ("max_iterations", "max_ramp_steps", "substeps"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
        if not (self.ramp_step_n > 0 and math.isfinite(self.ramp_step_n)):
            raise ValueError(f"ramp_step_n must be > 0, got {self.ramp_step_n}")
        if self.backend not in BACKENDS:
            renamed = " ('numpy' was renamed 'python')" if self.backend == "numpy" else ""
            raise ValueError(f"backend must be one of {sorted(BACKENDS)}, got "
                             f"{self.backend!r}{renamed}")

    def tolerance_for(self, demand_n: float, capacity_n: float, n_beams: int) -> float:
        """Effective E_thresh [N]: the tighter of the absolute and the load-relative one."""
        scale = max(demand_n, 1e-3 * capacity_n) / max(n_beams, 1)
        return max(min(self.tolerance_n, self.tolerance_rel * scale), 1e-14)


@dataclass
class FrictionResult:
    """Converged state of one frame; per-beam arrays follow ``network``'s beam order."""

    network: BeamNetwork
    friction_x_n: np.ndarray     # f_f^i, force of the floor on the shoe at beam i [N]
    friction_y_n: np.ndarray
    deflection_x_m: np.ndarray   # delta^i = root - tip [m] (opposite to f_f for a stuck patch)
    deflection_y_m: np.ndarray
    stick: np.ndarray            # bool: |f_f^i| strictly inside the cone
    global_slip: bool
    applied_x_n: float           # F_f demand
    applied_y_n: float
    capacity_n: float            # mu sum f_z
    mu: float
    iterations: int              # sweeps, all increments
    residual_n: float            # solver's balance residual before the stick-beam correction
                                 # (global slip: |F_f| - capacity)
    converged: bool
    #: the summaries below, when the compiled step took them with the state (else from the
    #: arrays on demand; the same values bit for bit): stick beams, sum f_z of the slipping
    #: beams, max |delta^i|
    stick_count: int | None = field(default=None, repr=False, compare=False)
    slip_normal_n: float | None = field(default=None, repr=False, compare=False)
    max_deflection: float | None = field(default=None, repr=False, compare=False)

    @property
    def beam_count(self) -> int:
        return self.network.n_beams

    @property
    def slip_fraction(self) -> float:
        n = self.stick.size
        if not n:
            return 0.0
        stuck = self.stick.sum() if self.stick_count is None else self.stick_count
        return float(1.0 - stuck / n)

    @property
    def stick_fraction(self) -> float:
        return 1.0 - self.slip_fraction

    @property
    def slip_load_fraction(self) -> float:
        """Share of the normal load sum f_z carried by slipping beams (0 without load)."""
        total = self.network.total_normal_n
        if self.stick.size == 0 or not total > 0.0:
            return 1.0 if self.global_slip else 0.0
        slipping = (self.network.fz_n[~self.stick].sum() if self.slip_normal_n is None
                    else self.slip_normal_n)
        return float(slipping / total)

    @property
    def demand_n(self) -> float:
        return math.hypot(self.applied_x_n, self.applied_y_n)

    def max_deflection_m(self) -> float:
        if self.stick.size == 0:
            return 0.0
        if self.max_deflection is not None:
            return self.max_deflection
        return float(np.max(np.hypot(self.deflection_x_m, self.deflection_y_m)))


CAPACITY_REL_TOL = 1e-9  # the pressure field's total matches the measured F_z to this (docs/friction.md)


def is_global_slip(demand_n: float, capacity_n: float) -> bool:
    """Global slip exactly when |F_f| >= mu sum f_z (a zero demand never slips).

    "Exactly" up to ``CAPACITY_REL_TOL``: sum f_z is the estimated field, normalised to the
    measured F_z only to rounding, so a demand of exactly mu F_z (Coulomb sliding) would
    otherwise flip between stick and slip on the last bits."""
    return demand_n > 0.0 and demand_n >= capacity_n * (1.0 - CAPACITY_REL_TOL)


def _check_inputs(net: BeamNetwork, fx: float, fy: float, mu: float) -> None:
    if not (math.isfinite(fx) and math.isfinite(fy)):
        raise ValueError(f"friction demand is not finite: ({fx}, {fy})")
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"mu must be > 0, got {mu}")
    if net.n_beams == 0:
        raise ValueError("empty beam network (no contact)")
    if not net.kb_n_per_m > 0:
        raise ValueError("bending stiffness must be > 0")


def _global_slip_state(net: BeamNetwork, fx: float, fy: float, mu: float,
                       iterations: int = 0) -> FrictionResult:
    demand = math.hypot(fx, fy)
    cap = mu * net.fz_n
    ex, ey = fx / demand, fy / demand
    ffx, ffy = cap * ex, cap * ey
    # the bending force saturates (SFI Sec. 3.2): k_b delta^i = -f_f^i
    return FrictionResult(net, ffx, ffy, -ffx / net.kb_n_per_m, -ffy / net.kb_n_per_m,
                          np.zeros(net.n_beams, dtype=bool), True, fx, fy, float(cap.sum()), mu,
                          iterations, max(0.0, demand - float(cap.sum())), True)


def _neighbour_sum(net: BeamNetwork, v: np.ndarray) -> np.ndarray:
    """sum_j (v^j - v^i) over each beam's neighbours."""
    counts = np.diff(net.nb_indptr)
    owner = np.repeat(np.arange(net.n_beams), counts)
    out = np.zeros(net.n_beams)
    np.add.at(out, owner, v[net.nb_index] - v[owner])
    return out


def _state_from_tips(net: BeamNetwork, px: np.ndarray, py: np.ndarray, fx: float, fy: float,
                     mu: float, iterations: int, err_n: float, tol_n: float,
                     converged: bool) -> FrictionResult:
    n, kb, ke = net.n_beams, net.kb_n_per_m, net.ke_n_per_m
    ux = px.sum() / n - fx / (n * kb)
    uy = py.sum() / n - fy / (n * kb)
    dxm, dym = ux - px, uy - py
    rx = kb * dxm + ke * _neighbour_sum(net, px)
    ry = kb * dym + ke * _neighbour_sum(net, py)
    cap = mu * net.fz_n
    rn = np.hypot(rx, ry)
    scale = np.where(rn > cap, cap / np.where(rn > 0, rn, 1.0), 1.0)
    ffx, ffy = -rx * scale, -ry * scale
    stick = rn < cap - 10.0 * tol_n
    dx_n, dy_n = fx - float(ffx.sum()), fy - float(ffy.sum())
    margin = np.where(stick, cap - np.hypot(ffx, ffy), 0.0)
    ffx, ffy, residual = _rebalance(ffx, ffy, dx_n, dy_n, margin, float(margin.sum()))
    return FrictionResult(net, ffx, ffy, dxm, dym, stick, False, fx, fy, float(cap.sum()), mu,
                          iterations, residual, converged)


def _rebalances(residual: float, total_margin: float) -> bool:
    """Whether :func:`_rebalance` corrects: a residual to put back, within half the margin."""
    return residual > 0.0 and 2.0 * residual <= total_margin


def _rebalance(ffx: np.ndarray, ffy: np.ndarray, dx_n: float, dy_n: float, margin: np.ndarray,
               total_margin: float) -> tuple[np.ndarray, np.ndarray, float]:
    """What the cone projection of not fully converged beams took off the balance
    (``dx_n, dy_n`` = F_f - sum f_f) goes back onto the stick beams in proportion to their
    ``margin`` to the cone (at most half of it), so sum f_f = F_f holds to round-off and the cone
    still holds. Returns the friction and the residual |F_f - sum f_f| before it."""
    residual = math.hypot(dx_n, dy_n)
    if _rebalances(residual, total_margin):
        w = margin / total_margin
        ffx = ffx + dx_n * w
        ffy = ffy + dy_n * w
    return ffx, ffy, residual


def solve_ramp_frame(net: BeamNetwork, fx_n: float, fy_n: float, mu: float,
                     cfg: FrictionSolverConfig | None = None) -> FrictionResult:
    """The paper's per-frame mode: from an undeformed patch, ramp F_f in steps Delta F_f."""
    cfg = cfg or FrictionSolverConfig()
    _check_inputs(net, fx_n, fy_n, mu)
    demand = math.hypot(fx_n, fy_n)
    if is_global_slip(demand, mu * net.total_normal_n):
        return _global_slip_state(net, fx_n, fy_n, mu)
    n_steps = min(cfg.max_ramp_steps, max(1, math.ceil(demand / cfg.ramp_step_n)))
    px = np.zeros(net.n_beams)
    py = np.zeros(net.n_beams)
    kern = BACKENDS[cfg.backend]
    tol = cfg.tolerance_for(demand, mu * net.total_normal_n, net.n_beams)
    it, err, unconv, _skipped = kern.solve_ramp(
        px, py, net.fz_n, net.nb_indptr, net.nb_index, net.kb_n_per_m, net.ke_n_per_m, 0.0, 0.0,
        fx_n, fy_n, n_steps, mu, cfg.relaxation, tol, cfg.max_iterations, cfg.collective)
    return _state_from_tips(net, px, py, fx_n, fy_n, mu, int(it), float(err), tol, unconv == 0)


class StatefulFrictionSolver:
    """Live mode: carries each beam's deflection from frame to frame (MODELS Sec. 3 reading).

    Beams are matched by their cell key in the contact frame; a beam entering contact starts
    undeformed (delta = 0), a beam leaving is dropped. Each frame is one load increment (or
    ``substeps``) from the previous frame's F_f, starting from the carried deflections.
    """

    def __init__(self, cfg: FrictionSolverConfig | None = None) -> None:
        self.cfg = cfg or FrictionSolverConfig()
        self.reset()

    def reset(self) -> None:
        self._keys = np.zeros(0, dtype=np.int64)
        self._dx = np.zeros(0)
        self._dy = np.zeros(0)
        self._f_prev = (0.0, 0.0)
        self._cell_size_m = 0.0

    def _carried(self, net: BeamNetwork) -> tuple[np.ndarray, np.ndarray]:
        keys = net.keys()
        dx = np.zeros(net.n_beams)
        dy = np.zeros(net.n_beams)
        if self._keys.size and abs(net.grid.cell_size_m - self._cell_size_m) < 1e-12:
            pos = np.searchsorted(self._keys, keys)
            pos = np.clip(pos, 0, self._keys.size - 1)
            hit = self._keys[pos] == keys
            dx[hit] = self._dx[pos[hit]]
            dy[hit] = self._dy[pos[hit]]
        return dx, dy

    def _store(self, res: FrictionResult) -> None:
        keys = res.network.keys()
        order = np.argsort(keys, kind="stable")
        self._keys = keys[order]
        self._dx = res.deflection_x_m[order].copy()
        self._dy = res.deflection_y_m[order].copy()
        self._f_prev = (res.applied_x_n, res.applied_y_n)
        self._cell_size_m = res.network.grid.cell_size_m

    def step(self, net: BeamNetwork, fx_n: float, fy_n: float, mu: float) -> FrictionResult:
        cfg = self.cfg
        _check_inputs(net, fx_n, fy_n, mu)
        demand = math.hypot(fx_n, fy_n)
        if is_global_slip(demand, mu * net.total_normal_n):
            res = _global_slip_state(net, fx_n, fy_n, mu)
            self._store(res)
            return res
        f0x, f0y = self._f_prev
        tol = cfg.tolerance_for(demand, mu * net.total_normal_n, net.n_beams)
        if cfg.backend == "numba":
            return self._step_compiled(net, fx_n, fy_n, mu, tol)
        dx, dy = self._carried(net)
        px, py = -dx, -dy                      # root at 0: tip = root - delta
        kern = BACKENDS[cfg.backend]
        it, err, unconv, _skipped = kern.solve_ramp(
            px, py, net.fz_n, net.nb_indptr, net.nb_index, net.kb_n_per_m, net.ke_n_per_m, f0x,
            f0y, fx_n, fy_n, cfg.substeps, mu, cfg.relaxation, tol, cfg.max_iterations,
            cfg.collective)
        res = _state_from_tips(net, px, py, fx_n, fy_n, mu, int(it), float(err), tol,
                               unconv == 0)
        self._store(res)
        return res

    def _step_compiled(self, net: BeamNetwork, fx_n: float, fy_n: float, mu: float,
                       tol: float) -> FrictionResult:
        """:meth:`step` after the global-slip test, in one compiled call (:mod:`.frame_numba`:
        carry, increments, state from the tips, stored state, the balance-corrected friction);
        whether the correction applies is decided here as :func:`_rebalance` does, with
        CPython's ``math.hypot`` (libm's differs from it in the last bit)."""
        cfg = self.cfg
        c = net.grid.cell_size_m
        carry = bool(self._keys.size) and abs(c - self._cell_size_m) < 1e-12
        (ffx, ffy, dxm, dym, stick, cap, dx_n, dy_n, _margin, total_margin, it, _err, unconv,
         keys, sdx, sdy, bfx, bfy, n_stick, slip_fz, max_def) = frame_numba.stateful_step(
            net.fz_n, net.nb_indptr, net.nb_index, net.x_m, net.y_m, c, net.kb_n_per_m,
            net.ke_n_per_m, self._keys, self._dx, self._dy, carry, self._f_prev[0],
            self._f_prev[1], fx_n, fy_n, cfg.substeps, mu, cfg.relaxation, tol,
            cfg.max_iterations, cfg.collective)
        self._keys, self._dx, self._dy = keys, sdx, sdy
        self._f_prev = (fx_n, fy_n)
        self._cell_size_m = c
        residual = math.hypot(dx_n, dy_n)
        if _rebalances(residual, total_margin):
            ffx, ffy = bfx, bfy
        return FrictionResult(net, ffx, ffy, dxm, dym, stick, False, fx_n, fy_n, float(cap), mu,
                              int(it), residual, unconv == 0, int(n_stick), float(slip_fz),
                              float(max_def))


def warm_up(backend: str = "numba") -> None:
    """Compile / load the kernel now (a live node calls this before it reports ready, so the
    first stance frames are not lost to JIT compilation)."""
    kern = BACKENDS[backend]
    px = np.zeros(2)
    py = np.zeros(2)
    indptr = np.array([0, 1, 2], dtype=np.int64)
    nbr = np.array([1, 0], dtype=np.int64)
    kern.solve_ramp(px, py, np.ones(2), indptr, nbr, 1.0, 1.0, 0.0, 0.0, 0.5, 0.0, 2, 0.5, 1.0,
                    1e-9, 5, True)
    if backend == "numba":   # the per-frame kernels too, as a predictor calls them
        field = GridField(GridSpec(0.0, 0.0, 0.01, 2, 1), np.ones((1, 2)), np.ones((1, 2), bool))
        net = build_network(field, SoleMaterial(5e6, 0.005), 1.0, None, backend)
        solver = StatefulFrictionSolver(FrictionSolverConfig(backend=backend))
        for f in (1e-6, 2e-6):
            solver.step(net, f, 0.0, 0.5)

"""Consistency checks (SFI Fig. 8 pattern): from a field of the estimator's
own family (log-normal x Legendre, sections at the estimator's positions) the estimator recovers
the COP within a few mm and the peak locations within one cell at S = 12 % (single heel peak),
46 % (double heel/toe peak) and 92 % (single toe peak). The total force is not checked: the
estimator rescales its field to the measured F_z, so such a check cannot fail. Fields outside
the family: ``test_pressure_vs_truth.py`` and ``shoe-floor bench pressure_truth``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.core.interfaces import GridField
from shoe_floor_ros.core.pressure import field_cop
from shoe_floor_ros.core.pressure.estimator import (
    PressureEstimator,
    PressureEstimatorConfig,
    PressureFlags,
)
from shoe_floor_ros.core.pressure.synthetic import synthetic_case
from shoe_floor_ros.core.timebase import stamp_to_ns
from shoe_floor_ros.msgconv.pressure import field_from_msg
from shoe_floor_ros.offline.pipeline import Pipeline
from shoe_floor_ros.offline.stages.pressure import build

COP_TOL_M = 0.003


def peaks(f: GridField, split_x_m: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """(x, y) of the highest cell behind and ahead of ``split_x_m``."""
    xs, ys = f.grid.centres()
    out = []
    for sel in (xs < split_x_m, xs >= split_x_m):
        v = np.where(sel & f.mask, f.values, -1.0)
        i = np.unravel_index(np.argmax(v), v.shape)
        out.append((float(xs[i]), float(ys[i])))
    return out[0], out[1]


def longitudinal_peak(f: GridField, lo: float, hi: float) -> float:
    xs = f.grid.centres()[0][0]
    col = np.where((xs >= lo) & (xs < hi), f.values.sum(axis=0), -1.0)
    return float(xs[np.argmax(col)])


@pytest.mark.parametrize("stance", [0.12, 0.46, 0.92])
@pytest.mark.parametrize("tie", [False, True])
def test_consistency_recovers_cop_and_peaks(stance: float, tie: bool) -> None:
    case = synthetic_case(stance, tied=tie)
    est = PressureEstimator(PressureEstimatorConfig(tie_peaks=tie))
    r = est.estimate(case.polygon, case.forces, case.psecr, stance, grid=case.truth.grid)
    assert r.valid
    assert np.all(np.isfinite(r.field.values))
    tx, ty = field_cop(case.truth)
    assert np.hypot(r.cop_x_m - tx, r.cop_y_m - ty) < COP_TOL_M
    c = case.truth.grid.cell_size_m
    l_s = case.polygon.length_m
    # longitudinal peaks of the field (column loads), behind and ahead of mid-contact
    if case.heel_peak_x_m is not None:
        assert abs(longitudinal_peak(r.field, 0, l_s / 2)
                   - longitudinal_peak(case.truth, 0, l_s / 2)) <= c
    if case.toe_peak_x_m is not None:
        assert abs(longitudinal_peak(r.field, l_s / 2, l_s)
                   - longitudinal_peak(case.truth, l_s / 2, l_s)) <= c
    # the pressure peaks (cells) within one cell in x; in y the lateral peak rests on the 2-4
    # units of the nearest sections (n_x = 2 sections are under-determined): within 3 cells
    (hx, hy), (fx, fy) = peaks(r.field, l_s / 2)
    (thx, thy), (tfx, tfy) = peaks(case.truth, l_s / 2)
    if case.heel_peak_x_m is not None:
        assert abs(hx - thx) <= c + 1e-12 and abs(hy - thy) <= 3 * c + 1e-12
    if case.toe_peak_x_m is not None:
        assert abs(fx - tfx) <= c + 1e-12 and abs(fy - tfy) <= 3 * c + 1e-12
    # the fitted longitudinal parameters are the truth's
    if case.heel_peak_x_m is not None:
        assert r.params.heel_mu == pytest.approx(case.params.heel_mu, abs=0.02)
    if case.toe_peak_x_m is not None:
        assert r.params.toe_mu == pytest.approx(case.params.toe_mu, abs=0.02)
    if tie:
        assert r.params.heel_mu == pytest.approx(r.params.toe_mu, abs=1e-12)


def test_fig8_pattern_single_double_single() -> None:
    """Heel-only at 12 %, both heel and toe at 46 %, toe-only at 92 % (local maxima of f_nx)."""
    counts = []
    for stance in (0.12, 0.46, 0.92):
        case = synthetic_case(stance)
        r = PressureEstimator().estimate(case.polygon, case.forces, case.psecr, stance,
                                         grid=case.truth.grid)
        col = r.field.values.sum(axis=0)
        inner = col[1:-1]
        is_max = (inner > col[:-2]) & (inner >= col[2:]) & (inner > 0.2 * col.max())
        counts.append(int(is_max.sum()))
    assert counts == [1, 2, 1]


def test_noisy_readings_keep_cop_within_a_few_mm() -> None:
    rng = np.random.default_rng(7)
    for stance in (0.12, 0.46, 0.92):
        case = synthetic_case(stance, noise_rel=0.1, rng=rng)
        r = PressureEstimator().estimate(case.polygon, case.forces, case.psecr, stance,
                                         grid=case.truth.grid)
        tx, ty = field_cop(case.truth)
        assert r.valid and np.hypot(r.cop_x_m - tx, r.cop_y_m - ty) < 0.005


def test_a_stance_sequence_with_warm_start() -> None:
    """Frames through a stance, one estimator (warm-started): COP error stays small."""
    est = PressureEstimator()
    errs = []
    for stance in np.linspace(0.06, 0.94, 12):
        case = synthetic_case(float(stance))
        r = est.estimate(case.polygon, case.forces, case.psecr, float(stance),
                         grid=case.truth.grid)
        tx, _ = field_cop(case.truth)
        errs.append(abs(r.cop_x_m - tx))
    assert max(errs) < COP_TOL_M


BAG = Path(__file__).resolve().parents[1] / "bags" / "normal_dry_hard"


@pytest.mark.skipif(not BAG.exists(), reason="committed simulator bag missing")
def test_simulator_bag_against_its_truth() -> None:
    """The offline stage over a simulated walking bag (sensor noise, the simulator's own stance
    timing) against the bag's ``truth/pressure``: total = measured F_z, and in flat-foot frames
    (both contacts span the whole sole) the COP and the heel peak column agree."""
    got: dict[int, object] = {}

    class Sink:
        name, inputs, outputs = "sink", ("/left/pressure/field",), ()

        def bind(self, bus): ...

        def on_message(self, env):
            got[stamp_to_ns(env.payload.header.stamp)] = env.payload

        def finish(self, out_dir):
            return {}

    Pipeline([*build({}, ["left"]), Sink()]).run_bag(BAG, progress=False)
    with BagReader(BAG) as r:
        truth = {stamp_to_ns(d.header.stamp): d for d in
                 (r.decode(m) for m in r.messages(["/left/truth/pressure"]))}
    flat = 0
    for t, e in got.items():
        tr = truth.get(t)
        f = field_from_msg(e)
        assert np.all(np.isfinite(f.values))
        if tr is None or not (e.valid and tr.valid):
            continue
        if abs(e.contact_length_m - 0.27) < 1e-9 and abs(tr.contact_length_m - 0.27) < 1e-9:
            flat += 1
            ft = field_from_msg(tr)
            assert abs(e.cop_x_m - tr.cop_x_m) < 0.002
            half = 0.135
            assert abs(longitudinal_peak(f, 0, half) - longitudinal_peak(ft, 0, half)) <= 2 * 0.005
    assert flat >= 20


@pytest.mark.parametrize("stance", [0.12, 0.46, 0.92])
def test_with_the_driver_psecr_layout(stance: float) -> None:
    """The same recovery with the PSECR driver's 32-unit layout (sections with n_x = 1..4)."""
    from shoe_floor_ros.core.psecr.layout import default_layout

    case = synthetic_case(stance, layout=default_layout("left"))
    r = PressureEstimator().estimate(case.polygon, case.forces, case.psecr, stance,
                                     grid=case.truth.grid)
    assert r.valid
    assert r.flags & PressureFlags.UNDERDETERMINED           # its n_x = 1 sections
    tx, ty = field_cop(case.truth)
    assert np.hypot(r.cop_x_m - tx, r.cop_y_m - ty) < COP_TOL_M
    l_s, c = case.polygon.length_m, case.truth.grid.cell_size_m
    for lo, hi, present in ((0, l_s / 2, case.heel_peak_x_m), (l_s / 2, l_s, case.toe_peak_x_m)):
        if present is not None:
            assert abs(longitudinal_peak(r.field, lo, hi) - longitudinal_peak(case.truth, lo, hi)) <= c

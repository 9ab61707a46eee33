"""The fused wrench detector over a whole record in one compiled call (offline analysis).

Statement for statement the state machine of
:class:`~shoe_floor_ros.core.friction.fused.FusedSlipDetector` (its plain-Python reference, the
live path: one sample per call), run over arrays of samples from a fresh detector. Causal: each
sample's decision uses only the samples before it, as live. The RCOF of each sample,
|F_t| / F_z with CPython's ``math.hypot``, comes in precomputed (:func:`rcof_column`), so every
number is the reference's bit for bit (``test/test_fused_batch.py``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from shoe_floor_ros.core.friction.alerts import (
    ONSET,
    PARTIAL_SLIP,
    SOURCE_FUSED,
    TERMINATION,
    Alert,
)
from shoe_floor_ros.core.friction.fused import FusedSlipDetector

ONSET_CODE, PARTIAL_CODE, TERMINATION_CODE = 1, 2, 3


def rcof_column(fx_n: np.ndarray, fy_n: np.ndarray, fz_n: np.ndarray,
                gate_n: float) -> np.ndarray:
    """|F_t| / F_z per sample as the reference computes it (0 where F_z < ``gate_n`` or not
    finite: those samples never use it)."""
    out = np.zeros(len(fz_n))
    for i, (x, y, z) in enumerate(zip(fx_n.tolist(), fy_n.tolist(), fz_n.tolist(), strict=True)):
        if z >= gate_n and math.isfinite(x) and math.isfinite(y) and math.isfinite(z):
            out[i] = math.hypot(x, y) / z
    return out


@njit(cache=True, nogil=True)
def _median_upper(a: np.ndarray, n: int) -> float:
    """``sorted(a[:n])[n // 2]``."""
    s = np.sort(a[:n])
    mid: float = s[n // 2]
    return mid


@njit(cache=True, nogil=True)
def _bend(rs: np.ndarray, lo: int, n: int) -> float:
    """max |r_i - chord_i| over the inner samples of the window ``rs[lo:lo + n]`` (0 if none)."""
    best = 0.0
    first = True
    r0 = rs[lo]
    r1 = rs[lo + n - 1]
    for i in range(1, n - 1):
        v = abs(rs[lo + i] - (r0 + (r1 - r0) * i / (n - 1)))
        if first or v > best:
            best = v
            first = False
    return best


@njit(cache=True, nogil=True)
def _window_stats(win_r: np.ndarray, win_f: np.ndarray, wn: int, window: int
                  ) -> tuple[int, int, float, float, float, float]:
    """(first index, count, sum of r, sum of F_z, max F_z, min F_z) over the last ``window``
    samples of ``win_r[:wn]`` / ``win_f[:wn]`` (the detector's Coulomb-cone window)."""
    lo = wn - min(window, wn)
    sr = 0.0
    sf = 0.0
    fmax = win_f[lo]
    fmin = win_f[lo]
    for i in range(lo, wn):
        sr += win_r[i]
        sf += win_f[i]
        fmax = max(fmax, win_f[i])
        fmin = min(fmin, win_f[i])
    return lo, wn - lo, sr, sf, fmax, fmin


@njit(cache=True, nogil=True)
def fused_batch(stamps: np.ndarray, fx: np.ndarray, fy: np.ndarray, fz: np.ndarray,
                rc: np.ndarray, prm: np.ndarray, iprm: np.ndarray, gate: np.ndarray,
                mu_hat: float) -> tuple[Any, ...]:
    """The record's alerts and the detector's final state.

    ``prm`` = (gate_n, margin, margin_learned, flat_tol, rise_tol, curv_tol, drop_min,
    fz_change_min, term_drop, partial_ratio, learn_rate, unloading_fraction, gate_threshold);
    ``iprm`` = (window, debounce, term_debounce, learn_min_samples, use_coulomb, use_drop, learn,
    early_ns). Returns (alert kind codes, trigger stamps, trigger RCOFs, decision stamps,
    available COFs, slip fractions, samples, bad input, learned, mu_hat, sliding)."""
    gate_n, margin0, margin_l, flat_tol, rise_tol, curv_tol = prm[0], prm[1], prm[2], prm[3], \
        prm[4], prm[5]
    drop_min, fz_change_min, term_drop, partial_ratio = prm[6], prm[7], prm[8], prm[9]
    learn_rate, unl_frac, gate_thr = prm[10], prm[11], prm[12]
    window, debounce, term_debounce, learn_min = iprm[0], iprm[1], iprm[2], iprm[3]
    use_coulomb, use_drop, learn, early_ns = iprm[4] != 0, iprm[5] != 0, iprm[6] != 0, iprm[7]
    n = stamps.shape[0]
    wmax = max(2, window)
    win_r = np.zeros(wmax)
    win_f = np.zeros(wmax)
    wn = 0
    slide = np.zeros(n + wmax)
    sn = 0
    kinds = np.zeros(n, dtype=np.int64)
    a_stamp = np.zeros(n, dtype=np.int64)
    a_r = np.zeros(n)
    a_dec = np.zeros(n, dtype=np.int64)
    a_mu = np.zeros(n)
    a_sf = np.zeros(n)
    na = 0
    samples = 0
    bad = 0
    learned = 0
    have_last = False
    last_ns = 0
    # stance state (_reset_stance)
    sliding = False
    partial = False
    run = 0
    run_ns, run_r, have_run = 0, 0.0, False
    term_run = 0
    term_ns, term_r, have_term = 0, 0.0, False
    peak = 0.0
    have_contact = False
    contact_ns = 0
    fz_peak = 0.0
    r_max = 0.0
    x = np.zeros(12)
    for k in range(n):
        st = stamps[k]
        f_x, f_y, f_z = fx[k], fy[k], fz[k]
        if not (np.isfinite(f_x) and np.isfinite(f_y) and np.isfinite(f_z)) or (
                have_last and st <= last_ns):
            bad += 1
            continue
        have_last = True
        last_ns = st
        samples += 1
        if f_z < gate_n:
            if sliding:
                kinds[na], a_stamp[na], a_r[na], a_dec[na], a_mu[na], a_sf[na] = \
                    TERMINATION_CODE, st, 0.0, st, mu_hat, 0.0
                na += 1
                # _finish_slide
                if learn and sn >= learn_min:
                    med = _median_upper(slide, sn)
                    if med > 0 and np.isfinite(med):
                        mu_hat = (1.0 - learn_rate) * mu_hat + learn_rate * med
                        learned += 1
                sn = 0
            sliding = False
            partial = False
            run = 0
            have_run = False
            term_run = 0
            have_term = False
            sn = 0
            wn = 0
            peak = 0.0
            have_contact = False
            fz_peak = 0.0
            r_max = 0.0
            continue
        r = rc[k]
        if not have_contact:
            have_contact = True
            contact_ns = st
        early = st - contact_ns < early_ns
        if wn < wmax:
            win_r[wn] = r
            win_f[wn] = f_z
            wn += 1
        else:
            for i in range(wmax - 1):
                win_r[i] = win_r[i + 1]
                win_f[i] = win_f[i + 1]
            win_r[wmax - 1] = r
            win_f[wmax - 1] = f_z
        peak = max(peak, f_z)
        unloading = f_z < unl_frac * peak
        if sliding:
            slide[sn] = r
            sn += 1
            ref = _median_upper(slide, sn)
            if r < (1.0 - term_drop) * ref:
                if term_run == 0:
                    term_ns, term_r, have_term = st, r, True
                term_run += 1
                if term_run >= term_debounce and have_term:
                    sn = max(sn - term_run, 0)
                    kinds[na], a_stamp[na], a_r[na], a_dec[na], a_mu[na], a_sf[na] = \
                        TERMINATION_CODE, term_ns, term_r, st, mu_hat, 0.0
                    na += 1
                    if learn and sn >= learn_min:
                        med = _median_upper(slide, sn)
                        if med > 0 and np.isfinite(med):
                            mu_hat = (1.0 - learn_rate) * mu_hat + learn_rate * med
                            learned += 1
                    sn = 0
                    sliding = False
                    term_run = 0
                    wn = 0
            else:
                term_run = 0
            continue
        # evidence(r, fz, early)
        margin = margin_l if learned else margin0
        e_r = r >= (1.0 - margin) * mu_hat
        e_c = False
        e_d = False
        need = max(2, window if use_coulomb else 2)
        if wn < need:
            e_c = not use_coulomb
        else:
            e_d = (use_drop and win_r[wn - 2] >= (1.0 - margin) * mu_hat
                   and win_r[wn - 2] - win_r[wn - 1] >= drop_min * win_r[wn - 2]
                   and (not early or win_f[wn - 1] >= win_f[wn - 2]))
            if not use_coulomb:
                e_c = True
            else:
                lo, m_n, sr, sf, fmax, fmin = _window_stats(win_r, win_f, wn, window)
                m = sr / m_n
                fm = sf / m_n
                if m > 0 and fm > 0 and (fmax - fmin) >= fz_change_min * fm:
                    slope = (win_r[wn - 1] - win_r[lo]) / m
                    bend = _bend(win_r, lo, m_n) / m
                    if not bend > curv_tol:
                        if early:
                            e_c = -flat_tol <= slope <= rise_tol
                        else:
                            e_c = abs(slope) <= flat_tol
        cand = e_r and (e_c or e_d) and not unloading
        if cand and gate.shape[0] > 0:
            # features(r, fz, stamp, early, e_c, e_d)
            lo, m_n, sr, sf, fmax, fmin = _window_stats(win_r, win_f, wn, window)
            m = max(sr / m_n, 1e-9)
            fm = max(sf / m_n, 1e-9)
            bend = _bend(win_r, lo, m_n) / m
            c_ns = contact_ns if contact_ns != 0 else st
            x[0] = r / mu_hat
            x[1] = (win_r[wn - 1] - win_r[lo]) / m
            x[2] = bend
            x[3] = (fmax - fmin) / fm
            x[4] = (win_f[wn - 1] - win_f[lo]) / fm
            x[5] = 1.0 if early else 0.0
            x[6] = (st - c_ns) * 1e-9
            x[7] = f_z / max(fz_peak, 1e-9)
            x[8] = r / r_max if r_max > 0 else 1.0
            x[9] = 1.0 if e_c else 0.0
            x[10] = 1.0 if e_d else 0.0
            x[11] = 1.0 if learned > 0 else 0.0
            s = 0.0
            for i in range(12):
                s += gate[i + 1] * x[i]
            z = gate[0] + s
            p = 1.0 / (1.0 + math.exp(-max(-50.0, min(50.0, z))))
            cand = p >= gate_thr
        fz_peak = max(fz_peak, f_z)
        r_max = max(r_max, r)
        if cand:
            if run == 0:
                run_ns, run_r, have_run = st, r, True
            run += 1
            if run >= debounce and have_run:
                kinds[na], a_stamp[na], a_r[na], a_dec[na], a_mu[na], a_sf[na] = \
                    ONSET_CODE, run_ns, run_r, st, mu_hat, 1.0
                na += 1
                sliding = True
                for i in range(wn):
                    slide[i] = win_r[i]
                sn = wn
                run = 0
                partial = False
                continue
        else:
            run = 0
        if not partial and not unloading and r >= partial_ratio * mu_hat:
            partial = True
            kinds[na], a_stamp[na], a_r[na], a_dec[na], a_mu[na], a_sf[na] = \
                PARTIAL_CODE, st, r, st, mu_hat, 0.0
            na += 1
        elif partial and r < 0.8 * partial_ratio * mu_hat:
            partial = False
    return (kinds[:na].copy(), a_stamp[:na].copy(), a_r[:na].copy(), a_dec[:na].copy(),
            a_mu[:na].copy(), a_sf[:na].copy(), samples, bad, learned, mu_hat, sliding)


_KINDS = {ONSET_CODE: ONSET, PARTIAL_CODE: PARTIAL_SLIP, TERMINATION_CODE: TERMINATION}


def detect_record(det: FusedSlipDetector, stamps_ns: np.ndarray, fx_n: np.ndarray,
                  fy_n: np.ndarray, fz_n: np.ndarray) -> list[Alert]:
    """The alerts ``det`` (fresh: no sample fed yet) gives for these samples fed one by one, in
    one compiled pass; ``det``'s counters, ``mu_hat``, ``sequence`` and ``sliding`` end as after
    feeding them (its window state does not: feed it nothing more)."""
    c = det.cfg
    if det.counters.samples or det.counters.bad_input or det.sequence:
        raise ValueError("detect_record needs a fresh detector")
    if det.on_candidate is not None:
        raise ValueError("detect_record does not call on_candidate (gate fitting): feed the "
                         "samples one by one with FusedSlipDetector.update")
    prm = np.array([c.gate_n, c.margin, c.margin_learned, c.flat_tol, c.rise_tol, c.curv_tol,
                    c.drop_min, c.fz_change_min, c.term_drop, c.partial_ratio, c.learn_rate,
                    c.unloading_fraction, c.gate_threshold], dtype=np.float64)
    iprm = np.array([c.window, c.debounce, c.term_debounce, c.learn_min_samples,
                     int(c.use_coulomb), int(c.use_drop), int(c.learn), int(c.early_s * 1e9)],
                    dtype=np.int64)
    st = np.ascontiguousarray(stamps_ns, dtype=np.int64)
    fx, fy, fz = (np.ascontiguousarray(a, dtype=np.float64) for a in (fx_n, fy_n, fz_n))
    (kinds, a_st, a_r, a_dec, a_mu, a_sf, samples, bad, learned, mu_hat,
     sliding) = fused_batch(st, fx, fy, fz, rcof_column(fx, fy, fz, c.gate_n), prm, iprm,
                            np.array(c.gate, dtype=np.float64), float(det.mu_hat))
    out = []
    for k, s, r, d, mu, sf in zip(kinds.tolist(), a_st.tolist(), a_r.tolist(), a_dec.tolist(),
                                  a_mu.tolist(), a_sf.tolist(), strict=True):
        det.sequence += 1
        out.append(Alert(_KINDS[k], s, det.foot, SOURCE_FUSED, SOURCE_FUSED, r, True, mu, sf, 1.0,
                         det.sequence, d))
    det.counters.samples += int(samples)
    det.counters.bad_input += int(bad)
    det.counters.learned += int(learned)
    det.mu_hat = float(mu_hat)
    det.sliding = bool(sliding)
    return out

"""``shoe-floor bench detection``: slip alerts scored against the independent truth model
(docs/validation.md).

Population: ``--trials`` trials x ``--stances`` stances of :mod:`shoe_floor_ros.sim.truth`
(default 64 x 4 = 256 stances), split by trial seed into tuning (even) and test (odd). Every knob
of the fused detector is chosen on the tuning split (grid below); every figure printed is from
the test split. Emitters, all at 100 Hz from the noisy total wrench:

- ``rcof``: the RCOF monitor (core.rcof.monitor) with ``available_cof`` = the configured
  mu_kinetic (the COF a sliding foot reaches), one sample, no margin: as deployed;
- ``model``: the beam-spring slip predictor (core.friction.predictor, decision ``model``) with
  mu_static = mu_dynamic = the configured mu_kinetic (how config FLOORS sets soap), fed the
  truth's own pressure field (an upper bound on what the estimator allows; ``--no-model`` skips
  it, it is the slow one);
- ``fused``: core.friction.fused (RCOF with a margin against an online COF estimate + Coulomb
  signature + debounce + a logistic gate over the candidate's features, fit on the tuning split
  after the knobs and kept only if the tuning split's objective improves); ablation rows drop
  one piece each (``fused -gate``: the tuned knobs without the gate);
- vision: n/a (no camera in the population; the camera path is in the consistency scenes).

Degradation: recall / false onsets per COF-mismatch bin (configured / true - 1) and with the
wrench noise scaled x0, x1, x3, x10. Plot: ``--plot`` (PNG). Last stdout line: JSON of the
fused decision on the test split (``recall_onset``, ``false_onsets_per_100_stances``,
``onset_delay_ms_p95``, ``termination_delay_ms_p95``, ``partial_lead_ms_p50`` ...).
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from shoe_floor_ros.core.friction.fused import FusedConfig, FusedSlipDetector
from shoe_floor_ros.core.interfaces import GridField, GridSpec
from shoe_floor_ros.core.rcof.monitor import RcofMonitor, RcofMonitorConfig
from shoe_floor_ros.sim.truth.events import slip_events
from shoe_floor_ros.sim.truth.population import Trial, population
from shoe_floor_ros.sim.truth.scoring import (
    ONSET,
    PARTIAL,
    TERMINATION,
    Emitted,
    Score,
    TrueEvent,
    score,
)
from shoe_floor_ros.sim.truth.signals import TrialSignals, trial_signals
from shoe_floor_ros.sim.truth.stance import StanceTruth, simulate_stance

TARGETS = {"recall_onset": 0.95, "false_onsets_per_100_stances": 1.0, "onset_delay_ms_p95": 30.0}
GRID: dict[str, tuple[Any, ...]] = {   # coordinate descent over these, from FusedConfig()
    "margin": (0.1, 0.15, 0.2, 0.25, 0.3, 0.35),
    "margin_learned": (0.03, 0.06, 0.1, 0.15, 0.2),
    "flat_tol": (0.02, 0.03, 0.045, 0.06, 0.08, 0.1),
    "rise_tol": (0.05, 0.1, 0.2, 0.3),
    "curv_tol": (0.02, 0.03, 0.04, 0.06, 0.1),
    "fz_change_min": (0.0, 0.02, 0.05),
    "window": (2, 3, 4, 5),
    "drop_min": (0.06, 0.1, 0.15, 0.99),
    "debounce": (1, 2),
    "early_s": (0.15, 0.25, 0.35),
}
PASSES = 2
TERM_GRID = (0.1, 0.15, 0.2, 0.3)


@dataclass
class SimTrial:
    trial: Trial
    stances: list[StanceTruth]
    events: list[TrueEvent]
    signals: TrialSignals


def simulate_trial(trial: Trial, noise_scale: float = 1.0) -> SimTrial:
    stances = [simulate_stance(p) for p in trial.stances]
    sig = trial_signals(stances, noise_scale, trial.seed)
    events: list[TrueEvent] = []
    for tr, hs in zip(stances, sig.heel_strike_ns):
        end_ns = hs + int(tr.params.stance_s * 1e9)
        for e in slip_events(tr).events:
            events.append(TrueEvent(hs + int(e.onset_s * 1e9), hs + int(e.end_s * 1e9), end_ns,
                                    e.phase))
    return SimTrial(trial, stances, events, sig)


def with_noise(st: SimTrial, noise_scale: float) -> SimTrial:
    return dataclasses.replace(st, signals=trial_signals(st.stances, noise_scale, st.trial.seed))


# --- emitters: trial -> alerts -------------------------------------------------------------

def run_fused(st: SimTrial, cfg: FusedConfig) -> list[Emitted]:
    c = dataclasses.replace(cfg, mu_static=st.trial.configured_mu_static,
                            mu_kinetic=st.trial.configured_mu_kinetic)
    det = FusedSlipDetector("left", c)
    out: list[Emitted] = []
    w = st.signals.wrench
    for k, ns in enumerate(st.signals.stamp_ns):
        for a in det.update(int(ns), float(w[k, 0]), float(w[k, 1]), float(w[k, 2])):
            out.append(Emitted(a.type, a.decided_ns))
    return out


def _fused_with(cfg: FusedConfig, st: SimTrial) -> list[Emitted]:
    return run_fused(st, cfg)


def run_rcof(st: SimTrial) -> list[Emitted]:
    mon = RcofMonitor(RcofMonitorConfig(available_cof=st.trial.configured_mu_kinetic))
    out: list[Emitted] = []
    w = st.signals.wrench
    for k, ns in enumerate(st.signals.stamp_ns):
        o = mon.update(int(ns), float(w[k, 0]), float(w[k, 1]), float(w[k, 2]))
        if o.alert is not None:
            out.append(Emitted(ONSET, int(ns)))
    return out


def truth_field(tr: StanceTruth, i: int) -> GridField | None:
    el = tr.elements
    c = math.sqrt(el.area_m2)
    g = GridSpec(0.0, -0.06, c, round(tr.params.shape.length_m / c), round(0.12 / c))
    ix = np.floor(el.x_m / c).astype(int)
    iy = np.floor((el.y_m + 0.06) / c).astype(int)
    vals = np.zeros(g.shape)
    vals[iy, ix] = tr.element_normal_n[i] / el.area_m2
    mask = vals > 0
    return GridField(g, vals, mask) if mask.any() else None


def run_model(st: SimTrial) -> list[Emitted]:
    from shoe_floor_ros.core.friction.alerts import ONSET as M_ONSET
    from shoe_floor_ros.core.friction.alerts import PARTIAL_SLIP
    from shoe_floor_ros.core.friction.alerts import TERMINATION as M_TERM
    from shoe_floor_ros.core.friction.predictor import SlipPredictor, SlipPredictorConfig

    mu = st.trial.configured_mu_kinetic       # as config FLOORS does for soap: both = mu_dyn
    pred = SlipPredictor(SlipPredictorConfig(mu_static=mu, mu_dynamic=mu))
    kinds = {M_ONSET: ONSET, M_TERM: TERMINATION, PARTIAL_SLIP: PARTIAL}
    out: list[Emitted] = []
    w = st.signals.wrench
    owner = np.full(len(st.signals.stamp_ns), -1)
    for j, sl in enumerate(st.signals.stance_slices):
        owner[sl] = j
    for k, ns in enumerate(st.signals.stamp_ns):
        j = int(owner[k])
        fld = None
        if j >= 0:
            fld = truth_field(st.stances[j], k - st.signals.stance_slices[j].start)
        _, alerts = pred.update(int(ns), fld, float(w[k, 0]), float(w[k, 1]), float(w[k, 2]))
        out += [Emitted(kinds[a.type], a.decided_ns) for a in alerts]
    return out


def score_all(trials: list[SimTrial], run: Callable[[SimTrial], list[Emitted]],
              keep: Callable[[SimTrial], bool] = lambda s: True) -> Score:
    total = Score()
    for st in trials:
        if keep(st):
            total.add(score(st.events, run(st), st.signals.heel_strike_ns))
    return total


# --- tuning ----------------------------------------------------------------------------------

def _key(s: Score) -> tuple[float, ...]:
    """Tuning objective: configurations meeting the false-onset target first, ranked by recall;
    otherwise by hits - false onsets (a false alarm costs as much as a missed slip); then the
    onset delay p95."""
    feasible = s.false_per_100 <= TARGETS["false_onsets_per_100_stances"]
    p95 = s.pct("onset_delay_ms", 95)
    return (1.0 if feasible else 0.0, s.recall if feasible else float(s.hits - s.false_onsets),
            -(p95 if math.isfinite(p95) else 1e9))


def tune(tuning: list[SimTrial], base: FusedConfig, grid: dict[str, tuple[Any, ...]] = GRID,
         passes: int = PASSES) -> tuple[FusedConfig, int]:
    """Coordinate descent on the tuning split: each knob in turn set to its best value (by
    :func:`_key`: false onsets <= the target first, then recall, then onset delay p95)."""
    cfg = base
    best = _key(score_all(tuning, functools.partial(_fused_with, cfg)))
    n = 1
    for _ in range(passes):
        for name, values in grid.items():
            for v in values:
                if getattr(cfg, name) == v:
                    continue
                cand = dataclasses.replace(cfg, **{name: v})
                k = _key(score_all(tuning, functools.partial(_fused_with, cand)))
                n += 1
                if k > best:
                    best, cfg = k, cand
    best_t: tuple[float, FusedConfig] | None = None
    for td in TERM_GRID:
        c2 = dataclasses.replace(cfg, term_drop=td)
        s = score_all(tuning, functools.partial(_fused_with, c2))
        p95 = s.pct("term_delay_ms", 95)
        cost = (p95 if math.isfinite(p95) else 1e9) + 50.0 * s.term_missed
        if best_t is None or cost < best_t[0]:
            best_t = (cost, c2)
    assert best_t is not None
    return best_t[1], n + len(TERM_GRID)


# --- logistic gate ---------------------------------------------------------------------------

GATE_THRESHOLDS = (0.2, 0.3, 0.4, 0.5, 0.6, 0.7)
GATE_ROUNDS = 2
GATE_L2 = 1.0


def _candidates(st: SimTrial, cfg: FusedConfig) -> tuple[list[list[float]], list[int]]:
    """Every onset candidate of one trial (features) and whether an alert there would hit a
    true onset (decided within [onset - 30 ms, onset + 100 ms], the scoring window)."""
    c = dataclasses.replace(cfg, mu_static=st.trial.configured_mu_static,
                            mu_kinetic=st.trial.configured_mu_kinetic)
    det = FusedSlipDetector("left", c)
    xs: list[list[float]] = []
    ts: list[int] = []

    def keep(ns: int, x: list[float]) -> None:
        xs.append(x)
        ts.append(ns)

    det.on_candidate = keep
    w = st.signals.wrench
    for k, ns in enumerate(st.signals.stamp_ns):
        det.update(int(ns), float(w[k, 0]), float(w[k, 1]), float(w[k, 2]))
    on = np.array([e.onset_ns for e in st.events], dtype=np.int64)
    ys = [int(bool(np.any((on >= t - 100_000_000) & (on <= t + 30_000_000)))) for t in ts]
    return xs, ys


def fit_logistic(x: np.ndarray, y: np.ndarray, l2: float = GATE_L2) -> np.ndarray:
    """L2-regularised logistic regression (scipy L-BFGS on standardised features), returned
    as raw-feature weights (bias first)."""
    from scipy.optimize import minimize
    from scipy.special import expit

    mu, sd = x.mean(axis=0), x.std(axis=0)
    sd[sd < 1e-9] = 1.0
    z = np.c_[np.ones(len(x)), (x - mu) / sd]

    def loss(w: np.ndarray) -> tuple[float, np.ndarray]:
        p = expit(z @ w)
        eps = 1e-12
        f = -np.mean(y * np.log(p + eps) + (1 - y) * np.log(1 - p + eps)) + l2 * np.sum(w[1:] ** 2) / len(x)
        g = z.T @ (p - y) / len(x)
        g[1:] += 2 * l2 * w[1:] / len(x)
        return float(f), g

    w = minimize(loss, np.zeros(z.shape[1]), jac=True, method="L-BFGS-B").x
    raw = w[1:] / sd
    return np.r_[w[0] - np.sum(raw * mu), raw]


def fit_gate(tuning: list[SimTrial], cfg: FusedConfig) -> tuple[FusedConfig, dict[str, Any]]:
    """The logistic gate on the tuning split: candidates of the current detector (gated by the
    previous round's fit, so the rejected candidates' successors are seen too), a fit, then the
    threshold by :func:`_key`. Kept only if the tuning split's key improves on no gate."""
    base_key = _key(score_all(tuning, functools.partial(_fused_with, cfg)))
    xs: list[list[float]] = []
    ys: list[int] = []
    cur = cfg
    best: tuple[tuple[float, ...], FusedConfig] = (base_key, cfg)
    for _ in range(GATE_ROUNDS):
        for st in tuning:
            x, y = _candidates(st, cur)
            xs += x
            ys += y
        w = fit_logistic(np.asarray(xs, dtype=float), np.asarray(ys, dtype=float))
        for thr in GATE_THRESHOLDS:
            cand = dataclasses.replace(cfg, gate=tuple(float(v) for v in w), gate_threshold=thr)
            k = _key(score_all(tuning, functools.partial(_fused_with, cand)))
            if k > best[0]:
                best = (k, cand)
        cur = dataclasses.replace(cfg, gate=tuple(float(v) for v in w), gate_threshold=0.5)
    info = {"candidates": len(ys), "positive": int(sum(ys)), "kept": best[1] is not cfg,
            "tuning_key_no_gate": base_key, "tuning_key": best[0]}
    return best[1], info


# --- main ------------------------------------------------------------------------------------

def _fmt(v: float, nd: int = 1) -> str:
    return "n/a" if not math.isfinite(v) else f"{v:.{nd}f}"


def _row(name: str, s: Score) -> str:
    d = s.summary()
    return (f"{name:<24} {_fmt(d['recall_onset'], 3):>7} {_fmt(d['false_onsets_per_100_stances']):>8}"
            f" {_fmt(d['onset_delay_ms_p50']):>7} {_fmt(d['onset_delay_ms_p95']):>7}"
            f" {_fmt(d['termination_delay_ms_p50']):>7} {_fmt(d['termination_delay_ms_p95']):>7}"
            f" {int(d['termination_missed']):>5} {_fmt(d['partial_lead_ms_p50']):>7}"
            f" {_fmt(d['partial_warned_share'], 2):>6}")


HEADER = (f"{'emitter (test split)':<24} {'recall':>7} {'FO/100':>8} {'on p50':>7} {'on p95':>7}"
          f" {'end p50':>7} {'end p95':>7} {'endX':>5} {'lead50':>7} {'warned':>6}")


def _plot(path: str, noise_rows: dict[str, list[tuple[float, Score]]],
          mis_rows: dict[str, list[tuple[str, Score]]]) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(10, 7))
    for name, nrows in noise_rows.items():
        xs = [x for x, _ in nrows]
        ax[0, 0].plot(xs, [s.recall for _, s in nrows], "o-", label=name)
        ax[1, 0].plot(xs, [s.false_per_100 for _, s in nrows], "o-", label=name)
    for name, mrows in mis_rows.items():
        pos = list(range(len(mrows)))
        ax[0, 1].plot(pos, [s.recall for _, s in mrows], "o-", label=name)
        ax[1, 1].plot(pos, [s.false_per_100 for _, s in mrows], "o-", label=name)
        ax[0, 1].set_xticks(pos, [b for b, _ in mrows])
        ax[1, 1].set_xticks(pos, [b for b, _ in mrows])
    ax[0, 0].set_ylabel("recall (onset within +100 ms)")
    ax[1, 0].set_ylabel("false onsets / 100 stances")
    ax[1, 0].set_xlabel("wrench noise x default")
    ax[1, 1].set_xlabel("configured COF / true - 1")
    ax[0, 0].axhline(TARGETS["recall_onset"], color="k", ls=":")
    ax[1, 0].axhline(TARGETS["false_onsets_per_100_stances"], color="k", ls=":")
    ax[0, 0].legend()
    fig.suptitle("Slip alerts vs the independent truth model (test split)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


MIS_BINS = (("<-10%", -1.0, -0.10), ("+-10%", -0.10, 0.10), (">+10%", 0.10, 1.0))


def main(argv: list[str] | None = None, prog: str = "shoe-floor bench detection") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=64)
    ap.add_argument("--stances", type=int, default=4, help="stances per trial")
    ap.add_argument("--mismatch", type=float, default=0.25, help="configured COF error bound")
    ap.add_argument("--no-model", action="store_true", help="skip the (slow) model emitter")
    ap.add_argument("--plot", default="detection.png", help="PNG path ('' = none)")
    ap.add_argument("--small-grid", action="store_true", help="a tiny tuning grid (tests)")
    ap.add_argument("--no-gate", action="store_true", help="skip fitting the logistic gate")
    a = ap.parse_args(argv)
    if a.trials < 2 or a.stances < 1:
        ap.error("need --trials >= 2 and --stances >= 1")
    t0 = time.perf_counter()
    trials = [simulate_trial(t) for t in population(a.trials, 0, a.stances, a.mismatch)]
    t_sim = time.perf_counter() - t0
    tuning = [s for s in trials if s.trial.split == "tune"]
    test = [s for s in trials if s.trial.split == "test"]
    n_st = sum(len(s.stances) for s in trials)
    n_ev = [sum(len(t.events) for t in x) for x in (tuning, test)]
    print(f"population: {len(trials)} trials, {n_st} stances in {t_sim:.1f} s "
          f"({1e3 * t_sim / n_st:.0f} ms/stance incl. numba compile); slip events tune/test "
          f"{n_ev[0]}/{n_ev[1]}; stances tune/test {sum(len(s.stances) for s in tuning)}/"
          f"{sum(len(s.stances) for s in test)}")
    floors: dict[str, int] = {}
    phases: dict[str, int] = {}
    for tr in test:
        floors[tr.trial.floor] = floors.get(tr.trial.floor, 0) + len(tr.stances)
        for e in tr.events:
            phases[e.tag] = phases.get(e.tag, 0) + 1
    print(f"test split: stances per floor {floors}; slip events by phase {phases}")
    t1 = time.perf_counter()
    grid = ({"margin": (0.2, 0.3), "flat_tol": (0.06, 0.12)} if a.small_grid else GRID)
    cfg, n_cfg = tune(tuning, FusedConfig(gate=()), grid, 1 if a.small_grid else PASSES)
    t_tune = time.perf_counter() - t1
    knobs: dict[str, Any] = {k: getattr(cfg, k) for k in (*GRID, "term_drop")}
    print(f"tuned on the tuning split ({n_cfg} configurations, {t_tune:.1f} s): {knobs}")
    ungated = cfg
    if not a.no_gate:
        t3 = time.perf_counter()
        cfg, gi = fit_gate(tuning, cfg)
        knobs.update(gate=[round(v, 4) for v in cfg.gate], gate_threshold=cfg.gate_threshold)
        print(f"logistic gate on the tuning split ({gi['candidates']} candidates, "
              f"{gi['positive']} hits, {time.perf_counter() - t3:.1f} s): "
              f"{'kept' if gi['kept'] else 'not kept (no gain on the tuning split)'}; "
              f"threshold {cfg.gate_threshold:g}; tuning key {gi['tuning_key_no_gate']} -> "
              f"{gi['tuning_key']}")
    rows: dict[str, Score] = {}
    rows["fused"] = score_all(test, lambda st: run_fused(st, cfg))
    if cfg.gate:
        rows["fused -gate"] = score_all(test, lambda st: run_fused(st, ungated))
    rows["fused -coulomb"] = score_all(test, lambda st: run_fused(
        st, dataclasses.replace(cfg, use_coulomb=False)))
    rows["fused -online COF"] = score_all(test, lambda st: run_fused(
        st, dataclasses.replace(cfg, learn=False)))
    rows["fused -margin"] = score_all(test, lambda st: run_fused(
        st, dataclasses.replace(cfg, margin=0.0)))
    rows["fused -drop"] = score_all(test, lambda st: run_fused(
        st, dataclasses.replace(cfg, use_drop=False)))
    rows["fused debounce 2"] = score_all(test, lambda st: run_fused(
        st, dataclasses.replace(cfg, debounce=2)))
    rows["rcof"] = score_all(test, run_rcof)
    if not a.no_model:
        t2 = time.perf_counter()
        rows["model (truth field)"] = score_all(test, run_model)
        print(f"model emitter: {time.perf_counter() - t2:.1f} s")
    print()
    print(HEADER)
    for name, sc in rows.items():
        print(_row(name, sc))
    print("vision                   n/a (no camera in the population)")
    print()
    print("degradation with the configured-COF error (test split):")
    print(HEADER)
    mis_rows: dict[str, list[tuple[str, Score]]] = {"fused": [], "rcof": []}
    for label, lo, hi in MIS_BINS:
        def keep(st: SimTrial, lo: float = lo, hi: float = hi) -> bool:
            return lo <= st.trial.cof_error < hi
        for name, run in (("fused", functools.partial(_fused_with, cfg)), ("rcof", run_rcof)):
            sc = score_all(test, run, keep)
            mis_rows[name].append((label, sc))
            print(_row(f"{name} COF {label}", sc))
    print()
    print("degradation with wrench noise (test split):")
    print(HEADER)
    noise_rows: dict[str, list[tuple[float, Score]]] = {"fused": [], "rcof": []}
    for scale in (0.0, 1.0, 3.0, 10.0):
        noisy = test if scale == 1.0 else [with_noise(t, scale) for t in test]
        for name, run in (("fused", functools.partial(_fused_with, cfg)), ("rcof", run_rcof)):
            sc = score_all(noisy, run)
            noise_rows[name].append((scale, sc))
            print(_row(f"{name} noise x{scale:g}", sc))
    if a.plot:
        _plot(a.plot, noise_rows, mis_rows)
        print(f"\nplot: {a.plot}")
    f = rows["fused"].summary()
    missed = [k for k, v in TARGETS.items()
              if not (f[k] >= v if k == "recall_onset" else f[k] <= v)]
    print(f"targets (test split, fused): {'all met' if not missed else 'missed: ' + ', '.join(missed)}")
    out: dict[str, Any] = {k: (round(v, 4) if math.isfinite(v) else None) for k, v in f.items()}
    out.update({"split": "test", "rate_hz": 100, "trials": len(trials),
                "population_stances": n_st,
                "tuned": knobs, "targets_missed": missed,
                "rcof": {k: (round(v, 4) if math.isfinite(v) else None)
                         for k, v in rows["rcof"].summary().items()}})
    if "model (truth field)" in rows:
        out["model"] = {k: (round(v, 4) if math.isfinite(v) else None)
                        for k, v in rows["model (truth field)"].summary().items()}
    print(json.dumps(out))
    return 0

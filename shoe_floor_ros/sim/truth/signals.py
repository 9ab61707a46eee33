"""In-memory sensor signals of truth stances (the bench needs no bags; the bag path is
:mod:`shoe_floor_ros.sim.effects.contact_truth`).

A trial is its stances back to back, each with ``pre_s`` of swing before heel strike and
``post_s`` after toe-off, at the truth's output rate. The total wrench carries white noise of the
sum of two F/T sensors at the ``sensor_noise`` effect's defaults (sqrt(2) x 1 N, sqrt(2) x 0.02
N m), scaled by ``noise_scale``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from shoe_floor_ros.sim.effects.sensor_noise import Params as NoiseParams
from shoe_floor_ros.sim.truth.stance import StanceTruth

EPOCH_NS = 1_700_000_000_000_000_000


@dataclass
class TrialSignals:
    stamp_ns: np.ndarray          # (m,)
    wrench: np.ndarray            # (m, 6) total, shoe frame, noisy
    heel_strike_ns: list[int]     # per stance
    stance_slices: list[slice]    # samples of each stance (heel strike .. toe-off)


def trial_signals(stances: list[StanceTruth], noise_scale: float = 1.0, seed: int = 0,
                  pre_s: float = 0.05, post_s: float = 0.15) -> TrialSignals:
    if not stances:
        raise ValueError("a trial needs at least one stance")
    rate = stances[0].rate_hz
    dt_ns = round(1e9 / rate)
    pre, post = round(pre_s * rate), round(post_s * rate)
    blocks: list[np.ndarray] = []
    hs: list[int] = []
    slices: list[slice] = []
    k = 0
    for tr in stances:
        w = tr.wrench()
        blocks.append(np.zeros((pre, 6)))
        blocks.append(w)
        blocks.append(np.zeros((post, 6)))
        hs.append(EPOCH_NS + (k + pre) * dt_ns)
        slices.append(slice(k + pre, k + pre + w.shape[0]))
        k += pre + w.shape[0] + post
    wrench = np.concatenate(blocks)
    nz = NoiseParams()
    std = math.sqrt(2.0) * np.array([nz.force_std_n] * 3 + [nz.torque_std_n_m] * 3)
    rng = np.random.default_rng([7, seed])
    wrench = wrench + noise_scale * rng.standard_normal(wrench.shape) * std
    stamps = EPOCH_NS + np.arange(k, dtype=np.int64) * dt_ns
    return TrialSignals(stamps, wrench, hs, slices)

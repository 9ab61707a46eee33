"""F/T core: sequence tracking (gaps, 32-bit rollover, duplicates, reorder, restart), clock sync
under jitter and drift, calibration and tare, sensor pose transforms, sensor pairing."""

from __future__ import annotations

import numpy as np
import pytest

from shoe_floor_ros.core.ft import shoe_protocol as shoe
from shoe_floor_ros.core.ft.calibration import FtCalibration, Tare
from shoe_floor_ros.core.ft.driver import FtDriverConfig, FtDriverCore
from shoe_floor_ros.core.ft.pairing import WrenchPairer
from shoe_floor_ros.core.ft.wrench_transform import SensorPose, center_of_pressure, sum_wrenches
from shoe_floor_ros.core.stream.clock_sync import ClockSync
from shoe_floor_ros.core.stream.sequence import SeqKind, SequenceTracker

T0 = 1_700_000_000_000_000_000


def test_sequence_gap_duplicate_late() -> None:
    tr = SequenceTracker()
    kinds = [tr.observe(s).kind for s in (10, 11, 14, 14, 12, 11, 15)]
    assert kinds == [SeqKind.FIRST, SeqKind.NEXT, SeqKind.GAP, SeqKind.DUPLICATE, SeqKind.LATE,
                     SeqKind.DUPLICATE, SeqKind.NEXT]
    assert (tr.lost, tr.duplicates, tr.late) == (1, 2, 1)  # 13 never came; 12 came late


def test_sequence_32bit_rollover_is_not_a_gap() -> None:
    tr = SequenceTracker()
    res = [tr.observe(s) for s in (2**32 - 2, 2**32 - 1, 0, 1, 3)]
    assert [r.unwrapped for r in res] == [2**32 - 2, 2**32 - 1, 2**32, 2**32 + 1, 2**32 + 3]
    assert tr.lost == 1 and tr.rollovers == 1 and tr.restarts == 0


def test_sequence_restart_after_device_reboot() -> None:
    tr = SequenceTracker(window=100)
    for s in range(5000, 5010):
        tr.observe(s)
    r = tr.observe(1)
    assert r.kind is SeqKind.RESTART and r.accepted
    assert tr.observe(2).kind is SeqKind.NEXT and tr.lost == 0


def _simulate_clock(drift_ppm: float, seed: int = 1, n: int = 4000, period_ns: int = 1_000_000):
    rng = np.random.default_rng(seed)
    cs = ClockSync()
    errs, naive = [], []
    for k in range(n):
        dev = k * period_ns + 5_000_000_000  # device clock since boot
        true_host = T0 + round(k * period_ns * (1 + drift_ppm * 1e-6))
        delay = 40_000 + int(rng.exponential(300_000))
        if rng.random() < 0.03:
            delay += int(rng.uniform(5e6, 30e6))  # Wi-Fi retransmission bursts
        errs.append(cs.update(dev, true_host + delay) - true_host)
        naive.append(delay)
    return cs, np.array(errs[n // 4:]) * 1e-6, np.array(naive[n // 4:]) * 1e-6


@pytest.mark.parametrize("drift_ppm", [0.0, 80.0, -40.0])
def test_clock_sync_is_robust_to_jitter_and_follows_drift(drift_ppm: float) -> None:
    cs, err_ms, naive_ms = _simulate_clock(drift_ppm)
    # error = the minimum path delay (40 us, unobservable) plus a few us; receive time is off by ms
    assert np.percentile(np.abs(err_ms), 99) < 0.1
    assert np.percentile(naive_ms, 99) > 10 * np.percentile(np.abs(err_ms), 99)
    assert cs.drift_ppm == pytest.approx(drift_ppm, abs=3.0)
    assert cs.resets == 0


def test_clock_sync_resets_when_the_device_clock_jumps() -> None:
    cs = ClockSync()
    for k in range(100):
        cs.update(k * 10_000_000, T0 + k * 10_000_000 + 100_000)
    stamp = cs.update(500_000, T0 + 100 * 10_000_000 + 100_000)  # device rebooted
    assert cs.resets == 1
    assert stamp == T0 + 100 * 10_000_000 + 100_000


def test_stamp_never_after_receive() -> None:
    cs = ClockSync()
    for k in range(50):
        assert cs.update(k * 10_000_000, T0 + k * 10_000_000 + (0 if k % 2 else 3_000_000)) <= (
            T0 + k * 10_000_000 + (0 if k % 2 else 3_000_000))


def test_calibration_matrix_counts_and_inverse() -> None:
    rng = np.random.default_rng(3)
    m = np.eye(6) + 0.05 * rng.standard_normal((6, 6))
    cal = FtCalibration(tuple(m.ravel()), 1000.0, 20000.0)
    raw = rng.standard_normal(6) * 1e4
    want = m @ raw / np.array([1000.0] * 3 + [20000.0] * 3)
    assert np.allclose(cal.apply(raw.tolist()), want)
    assert np.allclose(cal.invert(want), raw)


def test_calibration_rejects_singular_and_bad_counts() -> None:
    with pytest.raises(ValueError, match="singular"):
        FtCalibration((0.0,) * 36)
    with pytest.raises(ValueError, match="counts_per_force"):
        FtCalibration(counts_per_force=0.0)


def test_tare_averages_n_samples_and_is_explicit() -> None:
    tare = Tare()
    assert tare.feed([1.0] * 6) is False and tare.bias == [0.0] * 6  # never automatic
    tare.start(4)
    done = [tare.feed([float(i)] * 6) for i in range(4)]
    assert done == [False, False, False, True]
    assert tare.bias == [1.5] * 6
    assert tare.apply([1.5, 2.5, 1.5, 1.5, 1.5, 1.5]) == (0.0, 1.0, 0.0, 0.0, 0.0, 0.0)


def test_pose_transform_moves_torque_and_round_trips() -> None:
    hind = SensorPose((0.05, 0.0, 0.017))
    w = hind.to_shoe((0.0, 0.0, 500.0, 0.0, 0.0, 0.0))
    assert w == pytest.approx((0, 0, 500, 0, -0.05 * 500, 0))  # Ty = z.. -x Fz
    assert center_of_pressure(w) == pytest.approx((0.05, 0.0))
    rot = SensorPose((0.19, 0.01, 0.012), (0.0, 0.0, np.pi / 2))
    ws = rot.to_shoe((10.0, 0.0, 0.0, 0.0, 0.0, 1.0))
    assert ws[:3] == pytest.approx((0.0, 10.0, 0.0))
    assert rot.from_shoe(ws) == pytest.approx((10.0, 0.0, 0.0, 0.0, 0.0, 1.0))


def test_total_cop_lies_between_the_sensors() -> None:
    hind, fore = SensorPose((0.05, 0.0, 0.017)), SensorPose((0.19, 0.0, 0.012))
    total = sum_wrenches([hind.to_shoe((0, 0, 300.0, 0, 0, 0)), fore.to_shoe((0, 0, 100.0, 0, 0, 0))])
    assert total[2] == 400.0
    assert center_of_pressure(total)[0] == pytest.approx((0.05 * 300 + 0.19 * 100) / 400)


def test_pairing_by_sequence_never_mixes_triggers() -> None:
    p = WrenchPairer(("hindfoot", "forefoot"), "sequence")
    one = (1.0, 0, 0, 0, 0, 0)
    assert p.add("hindfoot", 1, T0, one) is None
    assert p.add("forefoot", 1, T0 + 2000, one) == (T0 + 1000, (2.0, 0, 0, 0, 0, 0))
    assert p.add("hindfoot", 2, T0, one) is None      # forefoot 2 lost
    assert p.add("hindfoot", 3, T0, one) is None
    assert p.add("forefoot", 3, T0, one) is not None  # 3 pairs with 3, never with 2
    assert (p.paired, p.unpaired) == (2, 1)


def test_pairing_by_stamp() -> None:
    p = WrenchPairer(("hindfoot", "forefoot"), "stamp", tolerance_ns=2_000_000)
    one = (1.0, 0, 0, 0, 0, 0)
    assert p.add("forefoot", 7, T0, one) is None
    assert p.add("hindfoot", 900, T0 + 5_000_000, one) is None  # too far apart: forefoot dropped
    assert p.add("forefoot", 8, T0 + 5_500_000, one) is not None
    assert p.unpaired == 1


def test_driver_core_shoe_protocol_end_to_end() -> None:
    cfg = FtDriverConfig()
    core = FtDriverCore(cfg)
    totals = []
    for k in range(20):
        for sid, fz in ((shoe.SENSOR_HINDFOOT, 300.0), (shoe.SENSOR_FOREFOOT, 100.0)):
            raw = (0.0, 0.0, fz * cfg.hindfoot.counts_per_force, 0.0, 0.0, 0.0)
            d = shoe.encode(shoe.ShoeFtPacket(sid, k, k * 10_000_000, raw))
            r, tot = core.process(d, T0 + k * 10_000_000 + 200_000)
            assert r is not None and r.wrench[2] == pytest.approx(fz)
            if tot is not None:
                totals.append(tot)
    assert len(totals) == 20
    assert totals[-1].wrench[2] == pytest.approx(400.0)
    assert center_of_pressure(totals[-1].wrench)[0] == pytest.approx((0.05 * 300 + 0.19 * 100) / 400)
    assert abs(totals[-1].stamp_ns - (T0 + 19 * 10_000_000)) < 300_000


def test_driver_core_counts_unknown_sensor_and_out_of_range() -> None:
    core = FtDriverCore(FtDriverConfig())
    core.process(shoe.encode(shoe.ShoeFtPacket(9, 1, 1, (0.0,) * 6)), T0)
    core.process(shoe.encode(shoe.ShoeFtPacket(0, 1, 1, (0.0, 0.0, 1e12, 0.0, 0.0, 0.0))), T0)
    assert core.malformed == {"unknown_sensor": 1, "out_of_range": 1}


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"protocol": "can"}, "protocol"),
    ({"pairing": "nearest"}, "pairing"),
    ({"foot": "middle"}, "foot"),
])
def test_bad_driver_config_is_a_clear_error(kwargs: dict, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        FtDriverConfig(**kwargs)


def test_duplicate_sensor_ids_rejected() -> None:
    cfg = FtDriverConfig()
    cfg.forefoot.sensor_id = 0
    with pytest.raises(ValueError, match="distinct sensor_id"):
        cfg.__post_init__()


def test_shoe_reboot_with_small_sequence_is_a_restart_not_duplicates() -> None:
    core = FtDriverCore(FtDriverConfig())
    for k in range(300):  # 3 s of data, then the shoe reboots: sequence and clock start again
        core.process(shoe.encode(shoe.ShoeFtPacket(0, k, k * 10_000_000, (0.0,) * 6)), T0 + k * 10_000_000)
    t1 = T0 + 400 * 10_000_000
    got = [core.process(shoe.encode(shoe.ShoeFtPacket(0, k, k * 10_000_000, (0.0,) * 6)),
                        t1 + k * 10_000_000)[0] for k in range(5)]
    assert all(r is not None for r in got)
    st = core.sensors["hindfoot"]
    assert st.seq.restarts == 1 and st.seq.duplicates == 0 and st.clock.resets == 1
    assert abs(got[-1].stamp_ns - (t1 + 4 * 10_000_000)) < 1_000_000


def test_late_packet_is_not_a_restart() -> None:
    tr = SequenceTracker()
    for s in (1, 2, 4):
        tr.observe(s)
    assert tr.observe(3).kind is SeqKind.LATE
    tr.expect_restart()
    assert tr.observe(5).kind is SeqKind.NEXT  # ahead: a restart hint changes nothing


def test_saturation_status_is_counted_and_still_published() -> None:
    core = FtDriverCore(FtDriverConfig())
    r, _ = core.process(shoe.encode(shoe.ShoeFtPacket(0, 1, 1, (0.0,) * 6, shoe.STATUS_SATURATED)), T0)
    assert r is not None and r.status == shoe.STATUS_SATURATED
    assert core.sensors["hindfoot"].saturated == 1 and core.sensors["hindfoot"].status_errors == 1

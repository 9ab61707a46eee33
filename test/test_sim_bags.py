"""Committed bags: contents, size budget, bit-identical regeneration; ``shoe-floor simulate``."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.sim import cli, make_bags

BAGS = Path(__file__).resolve().parents[1] / "bags"


def test_bags_exist_and_fit_budget() -> None:
    total = 0
    for name in make_bags.BAGS:
        d = BAGS / name
        assert d.is_dir(), f"{d} missing: run shoe-floor make-bags"
        total += sum(p.stat().st_size for p in d.rglob("*") if p.is_file())
    assert total <= 20e6


def test_generation_is_deterministic(tmp_path: Path) -> None:
    """Two generations of the smallest bag are byte-identical (fixed seeds, epoch, order)."""
    for d in ("a", "b"):
        cli.simulate_to_bag("heel_slip", tmp_path / d / "heel_slip")
    assert make_bags.same_bag(tmp_path / "a" / "heel_slip", tmp_path / "b" / "heel_slip")


def test_regenerated_bag_is_byte_identical_to_committed() -> None:
    """The smallest committed bag, regenerated, equals the committed one byte for byte.
    If this fails while the one above passes, a model the simulator uses (pressure, friction,
    renderer) changed: run ``shoe-floor make-bags`` and commit bags/."""
    assert make_bags.main(["heel_slip", "--check", "--out", str(BAGS)]) == 0, \
        "bags/ are stale: run `shoe-floor make-bags` and commit bags/"


def test_delayed_slip_bag_contents() -> None:
    with BagReader(BAGS / "delayed_slip_soap") as r:
        topics = r.topics
        for t in ("/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench", "/left/ft/total_wrench",
                  "/left/psecr/readings", "/left/truth/slip", "/left/truth/pressure",
                  "/left/truth/friction", "/camera/image_compressed"):
            assert t in topics, t
        slip, stamps, imgs, psecr = [], [], 0, None
        for m in r.messages():
            if m.topic == "/left/truth/slip":
                s = r.decode(m)
                slip.append((s.in_contact, s.global_slip, s.stance_percent, s.available_cof))
                stamps.append(m.log_time_ns)
            elif m.topic == "/camera/image_compressed" and imgs < 3:
                c = r.decode(m)
                img = cv2.imdecode(np.asarray(c.data), cv2.IMREAD_GRAYSCALE)
                assert c.format == "png" and img.shape == (256, 256)
                imgs += 1
            elif m.topic == "/left/psecr/readings" and psecr is None:
                psecr = r.decode(m)
        assert psecr is not None and len(psecr.force_n) == 32 and len(psecr.unit_x_m) == 32
    arr = np.array(slip, dtype=float)
    st = np.asarray(stamps)
    assert np.all(np.diff(st) == 10_000_000)                          # 100 Hz, fixed epoch
    hs = st[np.flatnonzero(arr[:, 0])[0]]
    onset = st[np.flatnonzero(arr[:, 1])[0]]
    assert abs((onset - hs) * 1e-9 - 0.07) <= 0.011
    cof = arr[arr[:, 1] > 0, 3]                                       # sliding COF in slip:
    assert cof[0] == pytest.approx(0.1) and 0.125 < cof.max() <= 0.13 + 1e-6  # mu_d, speed-strengthened
    assert set(arr[(arr[:, 0] > 0) & (arr[:, 1] == 0), 3]) == {0.55}  # Table 1 static while holding


def test_simulate_cli_writes_bag_and_reports_errors(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    scene = tmp_path / "s.yaml"
    scene.write_text("name: s\nsteps: 1\nsensors: {ft: {}}\neffects: [pressure]\n")
    out = tmp_path / "bag"
    assert cli.main([str(scene), "-o", str(out)]) == 0
    with BagReader(out) as r:
        assert set(r.topics) == {"/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench",
                                 "/left/ft/total_wrench", "/left/truth/slip", "/left/truth/pressure",
                                 "/floor/condition"}
        # the floor travels with the bag: the detector's COF of the scene's contaminant (dry)
        assert r.custom_data == {"floor_name": "dry", "floor_mu_static": "1.05",
                                 "floor_mu_kinetic": "0.75"}
        (fc,) = [r.decode(m) for m in r.messages(["/floor/condition"])]
        assert (fc.name, fc.mu_static, fc.mu_kinetic) == ("dry", 1.05, 0.75)
        assert fc.source == "simulator (scene s)"
    scene.write_text("name: s\nsteps: 1\nsensors: {ft: {}}\n")
    assert cli.main([str(scene), "-o", str(tmp_path / "bag2")]) == 2
    assert "effect 'ft' needs input 'pressure'" in capsys.readouterr().err


def test_psecr_raw_round_trips_through_reader_calibration() -> None:
    """Raw values are the inverse of psecr_reader's default calibration: decoding them gives the
    published force (what the emulator -> reader path reproduces); dead units read raw 0."""
    from shoe_floor_ros.core.psecr.calibration import STATUS_DEAD, PsecrCalibration

    cal = PsecrCalibration()
    n = 0
    with BagReader(BAGS / "worn_sole_dry") as r:
        for m in r.messages(["/left/psecr/readings"]):
            msg = r.decode(m)
            force, _status = cal.apply(np.asarray(msg.raw))
            dead = np.asarray(msg.status) == STATUS_DEAD
            np.testing.assert_allclose(force[~dead], np.asarray(msg.force_n)[~dead], atol=1e-9)
            assert dead[5] and msg.raw[5] == 0 and msg.force_n[5] == 0.0
            n += 1
    assert n > 50


def test_emulator_series_reads_committed_bags() -> None:
    """The device emulators can stream every committed bag's F/T and PSECR data."""
    from shoe_floor_ros.emulators import _series

    for name in make_bags.BAGS:
        ft = _series.load_bag(BAGS / name, "ft", "left")
        ps = _series.load_bag(BAGS / name, "psecr", "left")
        assert len(ft.t_s) > 50 and set(ft.values) == {"hindfoot", "forefoot"}
        assert ps.is_raw and ps.values["raw"].shape[1] == 32

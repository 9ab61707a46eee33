"""Scene composition: only declared effects run, clear errors for missing inputs / bad scenes."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import numpy as np
import pytest

from shoe_floor_ros.sim import effects
from shoe_floor_ros.sim.pipeline import build_stages, run_scene
from shoe_floor_ros.sim.scene import SceneError, load_scene, parse_scene

BASE = {"name": "t", "steps": 1, "sensors": {"ft": {}}, "effects": ["pressure"]}


def scene(**over):  # type: ignore[no-untyped-def]
    d = dict(BASE)
    d.update(over)
    return parse_scene(d, "test.yaml")


def test_undeclared_effect_code_never_runs_fresh_interpreter() -> None:
    """In a fresh interpreter, a scene without camera/wear/heel_contact/friction never imports
    (so never runs) their modules, nor the renderer / wear / heel models behind them."""
    code = textwrap.dedent("""
        import sys
        from shoe_floor_ros.sim.pipeline import run_scene
        from shoe_floor_ros.sim.scene import parse_scene
        sc = parse_scene({"name": "t", "steps": 1, "sensors": {"ft": {}, "psecr": {}},
                          "effects": ["pressure", "sensor_noise"]})
        run_scene(sc)
        mods = [m for m in ("shoe_floor_ros.sim.effects.camera", "shoe_floor_ros.sim.effects.wear",
                            "shoe_floor_ros.sim.effects.heel_contact",
                            "shoe_floor_ros.sim.effects.friction",
                            "shoe_floor_ros.sim.effects.packet_faults",
                            "shoe_floor_ros.core.vision.render", "shoe_floor_ros.sim.wear",
                            "shoe_floor_ros.sim.heel_contact")
                if m in sys.modules]
        ran = [m for m in ("shoe_floor_ros.sim.effects.pressure", "shoe_floor_ros.sim.effects.ft",
                           "shoe_floor_ros.sim.effects.psecr", "shoe_floor_ros.sim.effects.sensor_noise")
               if m in sys.modules]
        print("IMPORTED", mods)
        print("RAN", ran)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "IMPORTED []" in out.stdout, out.stdout
    assert "RAN ['shoe_floor_ros.sim.effects.pressure', 'shoe_floor_ros.sim.effects.ft', " \
           "'shoe_floor_ros.sim.effects.psecr', 'shoe_floor_ros.sim.effects.sensor_noise']" in out.stdout


def test_poisoned_undeclared_effect_is_harmless_declared_one_explodes(
        monkeypatch: pytest.MonkeyPatch, tmp_path) -> None:  # type: ignore[no-untyped-def]
    (tmp_path / "poison_effect.py").write_text("raise RuntimeError('poisoned effect ran')\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    spec = effects.REGISTRY["camera"]
    monkeypatch.setitem(effects.REGISTRY, "camera",
                        effects.EffectSpec("poison_effect", spec.provides, spec.summary))
    res = run_scene(scene())                      # camera not declared: fine
    assert "camera" not in res.order
    with pytest.raises(RuntimeError, match="poisoned effect ran"):
        run_scene(scene(sensors={"ft": {}, "camera": {}}))


def test_registry_matches_modules() -> None:
    for name, spec in effects.REGISTRY.items():
        mod = effects.load_effect(name)
        assert tuple(mod.OUTPUTS) == spec.provides, name


def test_missing_input_names_effect_and_input() -> None:
    with pytest.raises(SceneError, match=r"effect 'ft' needs input 'pressure'.*declare .*'pressure'"):
        build_stages(scene(effects=[]))
    with pytest.raises(SceneError, match=r"gait 'heel_slip' needs input 'heel_dynamics'.*'heel_contact'"):
        build_stages(scene(gait={"kind": "heel_slip"}))
    with pytest.raises(SceneError, match=r"effect 'sensor_noise' needs input 'psecr'.*'psecr'"):
        build_stages(scene(effects=["pressure", {"sensor_noise": {"targets": ["psecr"]}}]))


@pytest.mark.parametrize("bad, msg", [
    ({"subject": {"mas_kg": 80}}, r"subject: unknown key 'mas_kg'"),
    ({"effects": ["pressure", "gravity_waves"]}, r"unknown effect 'gravity_waves'"),
    ({"effects": [{"pressure": {"cell_size_m": -1}}]}, r"effect 'pressure': cell_size_m"),
    ({"effects": [{"pressure": {"cel_size_m": 0.01}}]}, r"unknown parameter 'cel_size_m'"),
    ({"floor": {"contaminant": "ice"}}, r"floor.contaminant 'ice' unknown"),
    ({"gait": {"kind": "moonwalk"}}, r"gait.kind 'moonwalk' unknown"),
    ({"subject": {"mass_kg": -3}}, r"subject.mass_kg: must be > 0"),
    ({"sensors": {"lidar": {}}}, r"unknown sensor 'lidar'"),
    ({"effects": ["ft"]}, r"'ft' is a sensor"),
    ({"feet": ["middle"]}, r"feet must be"),
])
def test_bad_scenes_have_clear_errors(bad, msg) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SceneError, match=msg):
        build_stages(scene(**bad))


def test_order_follows_dependencies_and_products_only_declared() -> None:
    sc = scene(sensors={"ft": {}, "psecr": {}}, effects=["sensor_noise", "friction", "pressure"])
    order = [s.name for s in build_stages(sc)]
    assert order.index("pressure") < order.index("friction") < order.index("ft")
    assert order.index("ft") < order.index("sensor_noise") and order.index("psecr") < order.index(
        "sensor_noise")
    res = run_scene(scene())
    assert set(res.products["left"]) == {"kinematics", "pressure", "ft"}


def test_committed_scenes_load() -> None:
    for n in ("normal_dry_hard", "normal_dry_soft", "delayed_slip_soap", "slip_and_stop_soap",
              "heel_slip", "worn_sole_dry", "bench_full"):
        build_stages(load_scene(n))
    with pytest.raises(SceneError, match="not found"):
        load_scene("no_such_scene")


def test_camera_follows_friction_when_declared_and_renders_png() -> None:
    sc = scene(sensors={"camera": {"width_px": 64, "fps": 20, "noise_std": 0.0}},
               effects=["pressure", "friction"])
    order = [s.name for s in build_stages(sc)]
    assert order.index("friction") < order.index("camera")
    res = run_scene(sc)
    cam = res.products["*"]["camera"]
    assert len(cam.png) >= 10 and all(p[:8] == b"\x89PNG\r\n\x1a\n" for p in cam.png)
    assert np.all(np.diff(cam.stamp_ns) > 0)

"""``shoe-floor view``: a real server process, a real WebSocket client (``foxglove.sdk.v1``) that
subscribes to every advertised channel and decodes every frame with the schema the server
advertised — over a served bag, and live, relaying the DDS graph while a bag is replayed into it.
Plus the renderer's fixed scales and the committed Foxglove layout."""

from __future__ import annotations

import json
import re
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.config import load_params_file
from shoe_floor_ros.core.friction.floors import floor_overrides
from shoe_floor_ros.core.interfaces import GridSpec
from shoe_floor_ros.topics import all_resolved
from shoe_floor_ros.view import layout
from shoe_floor_ros.view.hub import RCOF, rcof_topic, rendered_topics
from shoe_floor_ros.view.playback import analyzed
from shoe_floor_ros.view.render import BACKGROUND, TOP, FieldRenderer, RenderScale, _lut
from shoe_floor_ros.view.wsclient import FoxgloveClient

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / "bags" / "delayed_slip_soap"
CONFIG = ROOT / "config" / "graph.yaml"
INPUTS = ["/left/ft/forefoot/wrench", "/left/ft/hindfoot/wrench", "/left/ft/total_wrench",
          "/left/psecr/readings"]
RENDERED = ["/view/left/pressure", "/view/left/friction", "/view/left/stick_slip",
            "/view/left/rcof", "/view/events", "/view/floor"]
FRAME_TOPICS = {"/camera/image_compressed"}
#: node -> its outputs -> matched readers in the live test (the viewer, + the slip predictor)
GRAPH_OUTPUTS = {
    "pressure_estimator": {"/left/pressure/field": 2},
    "slip_predictor": {"/left/friction/field": 1, "/left/slip/alerts": 1},
    "rcof_monitor": {"/left/rcof/state": 1, "/left/gait/events": 1, "/left/gait/steps": 1,
                     "/left/rcof/alerts": 1},
}


def _soap_config(tmp_path: Path) -> Path:
    params = yaml.safe_load(CONFIG.read_text())
    for fqn, values in floor_overrides("soap", ("left", "right")).items():
        params.setdefault(fqn, {"ros__parameters": {}})["ros__parameters"].update(values)  # over /*/
    path = tmp_path / "soap.yaml"
    path.write_text(yaml.safe_dump(params, sort_keys=False))
    return path


def _url(server) -> str:
    line = server.wait_for("[view] serving ws://", timeout_s=120)[0]
    m = re.search(r"ws://(127\.0\.0\.1:\d+)", line)
    assert m, line
    return f"ws://{m.group(1)}"


def _check_decoded(cl: FoxgloveClient) -> dict[str, list]:
    """Every advertised channel got frames, and every frame decoded with its advertised schema."""
    cl.decode_all()
    chans = cl.by_topic()
    empty = sorted(t for t, c in chans.items() if not c.messages)
    assert not empty, f"advertised channels without a decoded message: {empty}"
    errors = {t: c.errors[:2] for t, c in chans.items() if c.errors}
    assert not errors, f"frames that did not decode: {errors}"
    return {t: [m for _, m in c.messages] for t, c in chans.items()}


def _check_rendered(got: dict[str, list], renderer: FieldRenderer, floor_cof: float) -> None:
    for t in ("/view/left/pressure", "/view/left/friction", "/view/left/stick_slip"):
        for im in got[t]:
            assert (im.width, im.height, im.encoding, im.step) == (
                renderer.width, renderer.height, "rgb8", 3 * renderer.width), t
            assert len(im.data) == im.step * im.height
        stamps = [im.timestamp.seconds * 10**9 + im.timestamp.nanos for im in got[t]]
        assert stamps == sorted(stamps), f"{t}: frames out of order"
    # a frame in stance shows contact cells, not only the background
    mid = got["/view/left/pressure"][len(got["/view/left/pressure"]) // 2]
    img = np.frombuffer(mid.data, np.uint8).reshape(mid.height, mid.width, 3)
    px = img[TOP:, :renderer.scale.map_size[0]]
    assert (px != np.array(BACKGROUND, np.uint8)).any(axis=2).mean() > 0.05
    rcof = got["/view/left/rcof"]
    assert all(s["floor_cof"] == pytest.approx(floor_cof) for s in rcof)
    valid = [s["rcof"] for s in rcof if s["valid"]]
    assert valid and all(np.isfinite(valid)) and all(s["rcof"] is None for s in rcof if not s["valid"])
    events = [e.message for e in got["/view/events"]]
    assert any("ONSET" in e for e in events), events
    assert any("heel strike" in e for e in events), events


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_bag_mode_serves_every_message_and_renders(tmp_path: Path, spawn, shoe_floor) -> None:
    cfg = _soap_config(tmp_path)
    server = spawn(*shoe_floor, "view", str(BAG), "--analyze", "--params-file", str(cfg),
                   "--feet", "left", "--port", "0", "--nice", "0", "--no-sched-idle",
                   "--wait-subscribed", "all", "--wait-timeout", "120")
    url = _url(server)
    with BagReader(BAG) as r:
        want = dict(r.message_counts)
        floor_meta = r.custom_data.get("floor_mu_static")
    items, produced = analyzed(BAG, load_params_file(cfg), ["left"])
    for t in produced:
        want.pop(t, None)
    for _, t, _, _ in items:
        want[t] = want.get(t, 0) + 1
    with FoxgloveClient(url) as cl:
        def complete(c: FoxgloveClient) -> bool:
            n = {ch.topic: ch.count for ch in c.channels.values()}
            return all(n.get(t, 0) >= k for t, k in want.items() if t not in FRAME_TOPICS)

        assert cl.pump(complete, 180), ({c.topic: (c.count, want.get(c.topic))
                                         for c in cl.channels.values()}, server.output)
        server.wait_for("[view] played", timeout_s=60)
        got = _check_decoded(cl)
        counts = {c.topic: c.count for c in cl.channels.values()}
    # every sample of every recorded / analysed topic, exactly once; camera frames dropped, not all
    assert {t: counts[t] for t in want if t not in FRAME_TOPICS} == {
        t: k for t, k in want.items() if t not in FRAME_TOPICS}
    for t in FRAME_TOPICS & set(want):
        assert 1 <= counts[t] <= want[t]
    assert set(RENDERED) <= set(counts), sorted(counts)
    stats = json.loads(server.wait_for("[view] played")[0].split(": ", 1)[1])
    assert stats["bad_input"] == 0 and stats["frames_out"] < stats["frames_in"]
    _check_rendered(got, FieldRenderer(RenderScale()), float(floor_meta) if floor_meta else 0.1)
    # the relayed CDR decodes to the bag's own values
    wrench = got["/left/ft/total_wrench"]
    with BagReader(BAG) as r:
        first = r.decode(next(r.messages(["/left/ft/total_wrench"])))
    assert wrench[0].wrench.force.z == first.wrench.force.z


@pytest.mark.skipif(not BAG.exists(), reason="committed bag missing")
def test_live_mode_relays_the_graph(tmp_path: Path, spawn, shoe_floor) -> None:
    cfg = _soap_config(tmp_path)
    server = spawn(*shoe_floor, "view", "--feet", "left", "--port", "0", "--nice", "0", "--no-sched-idle",
                   "--params-file", str(cfg))
    url = _url(server)
    nodes = {n: spawn(*shoe_floor[:2], f"shoe_floor_ros.nodes.{n}", "--ros-args", "-r", f"__node:={n}",
                      "-r", "__ns:=/left", "--params-file", str(cfg)) for n in GRAPH_OUTPUTS}
    # every output of the graph matched by its readers (the viewer; the slip predictor also reads
    # the pressure field) before anything streams: heel strike is in the bag's first samples, and
    # a volatile or best-effort sample sent before the viewer matched is lost to it
    for n, outputs in GRAPH_OUTPUTS.items():
        for t, k in outputs.items():
            nodes[n].wait_for(f"{t} matched {k} subscriber(s)", timeout_s=90)   # writer side
            server.wait_for(f"[view] {t} matched 1 publisher(s)", timeout_s=90)  # reader side
    with FoxgloveClient(url) as cl:
        assert cl.pump(lambda c: "/view/floor" in c.by_topic(), 30), "no floor channel advertised"
        # replay once the viewer and the nodes are matched on every input (view + >= 1 node)
        player = spawn(*shoe_floor, "replay", str(BAG), "--topics", *INPUTS, "--rate", "0.5",
                       "--wait-subscribers", "2", "--expect", "/left/ft/total_wrench=4",
                       "--wait-timeout", "90")

        def every_channel(c: FoxgloveClient) -> bool:
            chans = c.by_topic()
            return (set(RENDERED) | {"/left/slip/alerts", "/left/rcof/state"} <= set(chans)
                    and all(ch.count for ch in chans.values()) and player.p.poll() is not None)

        ok = cl.pump(every_channel, 120)
        assert player.wait(30) == 0, player.output
        seen = sorted((c.topic, c.count) for c in cl.channels.values() if c.topic != "/diagnostics")
        assert ok, (f"channel counts: {seen}", server.output, {n: p.output for n, p in nodes.items()})
        got = _check_decoded(cl)
        counts = {c.topic: c.count for c in cl.channels.values()}
    assert set(INPUTS) <= set(counts)
    # relayed samples: at most the bag's count plus one resent on subscribe
    with BagReader(BAG) as r:
        bag_counts = r.message_counts
    assert all(counts[t] <= bag_counts[t] + 1 for t in INPUTS), counts
    _check_rendered(got, FieldRenderer(RenderScale()), 0.1)
    assert got["/view/floor"][-1]["mu_static"] == pytest.approx(0.1)


def test_renderer_fixed_scale_and_categories() -> None:
    """A value's colour does not depend on the frame's maximum; above the scale it clips; cells
    outside the contact are background; stick / slip are their legend colours."""
    s = RenderScale(pressure_max_kpa=400.0)
    r = FieldRenderer(s)
    g = GridSpec(0.0, -0.02, 0.01, 4, 4)
    mask = np.ones((4, 4), bool)
    mask[0, 0] = False
    a = np.full((4, 4), 100e3)
    b = a.copy()
    b[3, 3] = 1e9                               # a huge outlier elsewhere in the frame

    def pixel(img: np.ndarray, x_m: float, y_m: float) -> np.ndarray:
        col = int((x_m - s.x_min_m) * s.px_per_m)
        row = TOP + int((s.y_max_m - y_m) * s.px_per_m)
        return img[row, col]

    ia, ib = r.pressure(g, a, mask, "a"), r.pressure(g, b, mask, "b")
    assert ia.shape == (r.height, r.width, 3) and ia.dtype == np.uint8
    lut = _lut(cv2.COLORMAP_VIRIDIS)
    np.testing.assert_array_equal(pixel(ia, 0.015, -0.005), lut[1 + round(100 / 400 * 255)])
    np.testing.assert_array_equal(pixel(ib, 0.015, -0.005), pixel(ia, 0.015, -0.005))
    np.testing.assert_array_equal(pixel(ib, 0.035, 0.015), lut[256])       # clipped at the top
    np.testing.assert_array_equal(pixel(ia, 0.005, -0.015), BACKGROUND)    # masked cell
    np.testing.assert_array_equal(pixel(ia, 0.2, 0.05), BACKGROUND)        # outside the grid
    stick = np.zeros((4, 4), bool)
    stick[:, :2] = True
    ss = r.stick_slip(g, stick, mask, "s")
    np.testing.assert_array_equal(pixel(ss, 0.015, 0.005), (46, 160, 67))
    np.testing.assert_array_equal(pixel(ss, 0.035, 0.005), (220, 50, 47))
    # NaN / inf never reach the picture as garbage: NaN = 0, +inf = top of the scale
    bad = a.copy()
    bad[1, 1], bad[1, 2] = np.nan, np.inf
    ibad = r.pressure(g, bad, mask, "bad")
    np.testing.assert_array_equal(pixel(ibad, 0.015, -0.005), lut[1])
    np.testing.assert_array_equal(pixel(ibad, 0.025, -0.005), lut[256])
    with pytest.raises(ValueError, match="pressure_max_kpa"):
        RenderScale(pressure_max_kpa=0.0)


def test_committed_layout_is_current_and_shows_served_topics() -> None:
    assert layout.LAYOUT_FILE.read_text() == layout.layout_json(), (
        "config/foxglove_layout.json is stale: python -m shoe_floor_ros.view.layout")
    served = set(all_resolved())
    for name, t in all_resolved().items():
        served |= set(rendered_topics(name, t.msgtype))
        if t.msgtype == RCOF:
            served.add(rcof_topic(name))
    served |= {"/view/events", "/view/floor"}
    text = layout.LAYOUT_FILE.read_text()
    shown = set(re.findall(r'"(?:imageTopic|topicToRender|topicPath|value)": "(/[^".]+)', text))
    assert shown and shown <= served, sorted(shown - served)
    assert {"/view/left/pressure", "/view/left/friction", "/view/left/stick_slip", "/view/events",
            "/view/left/rcof", "/left/ft/total_wrench"} <= shown


def test_hub_counts_and_drops_bad_input(tmp_path: Path, capsys) -> None:
    """Malformed CDR, a field whose arrays do not fit its grid, a non-finite floor COF: counted,
    named once per topic, dropped; nothing crashes and the good state is kept."""
    import foxglove

    from shoe_floor_ros.bag.typestore import typestore
    from shoe_floor_ros.view.hub import FLOOR, PRESSURE, ViewHub

    store = typestore()
    T = store.types
    hub = ViewHub(foxglove.Context(), render_hz=1000.0)
    writer = foxglove.open_mcap(tmp_path / "sink.mcap", context=hub.ctx)   # a sink: frames render
    hub.on_message("/left/rcof/state", RCOF, b"\x00\x01\x00\x00garbage", 1)
    hdr = T["std_msgs/msg/Header"](stamp=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0),
                                   frame_id="left_contact")
    grid = T["shoe_floor_msgs/msg/GridSpec"](origin_x_m=0.0, origin_y_m=0.0, cell_size_m=0.01,
                                             nx=3, ny=3)
    field = T[PRESSURE](header=hdr, valid=True, flags=0, contour_source=0, grid=grid,
                        pressure_pa=np.zeros(4), in_contact=np.zeros(4, np.uint8),  # 4 cells, not 9
                        total_force_n=1.0, cop_x_m=0.0, cop_y_m=0.0, contact_length_m=0.1,
                        heel_scale_n=0.0, toe_scale_n=0.0, heel_mu=0.0, heel_sigma=0.0, toe_mu=0.0,
                        toe_sigma=0.0, legendre_order=0, section_x_m=np.zeros(0),
                        legendre_coefficients=np.zeros(0))
    hub.on_message("/left/pressure/field", PRESSURE, bytes(store.serialize_cdr(field, PRESSURE)), 2)
    expected = 3                                   # two RcofState, one field
    if FLOOR in T:
        msg = T[FLOOR](header=hdr, name="x", mu_static=float("nan"), mu_kinetic=0.1, source="test")
        hub.on_message("/floor/condition", FLOOR, bytes(store.serialize_cdr(msg, FLOOR)), 3)
        expected += 1
    hub.on_message("/left/rcof/state", RCOF, b"\x00\x01\x00\x00more garbage", 4)
    hub.tick(force=True)
    writer.close()
    assert hub.stats["bad_input"] == expected, hub.stats
    assert hub.stats["frames_out"] == 0
    err = capsys.readouterr().err
    assert err.count("/left/rcof/state") == 1 and "counted, dropped" in err
    assert hub.floor.mu_static is None             # the non-finite COF was not taken

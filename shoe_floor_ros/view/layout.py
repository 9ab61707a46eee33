"""The committed Foxglove layout ``config/foxglove_layout.json``, built with the SDK's
``foxglove.layouts`` so it stays a valid layout; ``python -m shoe_floor_ros.view.layout``
rewrites it (a test checks the committed file is what this module makes, and that every topic
it shows is one the viewer serves).

One screen: per foot (a tab each) the pressure, traction and stick/slip images and the floor
camera; the RCOF against the floor's COF and the ground reaction force of both feet; the event
log (alerts, gait events); raw messages of the alerts.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import foxglove.layouts as fl

from shoe_floor_ros.resources import source_root
from shoe_floor_ros.view.channels import EVENTS_TOPIC, VIEW_PREFIX

#: the layout this module writes (the checkout's copy; installed: share/shoe_floor_ros/config)
LAYOUT_FILE = (source_root() or Path.cwd()) / "config" / "foxglove_layout.json"
FEET = ("left", "right")
CAMERA_TOPIC = "/camera/image_compressed"
COLOURS = {"left": ("#4e98e2", "#f5774d"), "right": ("#2ca02c", "#9467bd")}


def _image(topic: str, title: str) -> fl.ImagePanel:
    return fl.ImagePanel(title=title, config=fl.ImageConfig(
        image_mode=fl.ImageModeConfig(image_topic=topic)))


def _split(direction: str, *items: fl.Content, proportions: tuple[float, ...] = ()) -> fl.SplitContainer:
    props = proportions or (1.0,) * len(items)
    return fl.SplitContainer(direction=direction,  # type: ignore[arg-type]
                             items=[fl.SplitItem(proportion=p, content=c) for p, c in zip(props, items)])


def _foot_images(foot: str) -> fl.SplitContainer:
    v = f"{VIEW_PREFIX}/{foot}"
    return _split("column",
                  _split("row", _image(f"{v}/pressure", f"{foot} pressure [kPa]"),
                         _image(f"{v}/friction", f"{foot} friction traction [kPa]")),
                  _split("row", _image(f"{v}/stick_slip", f"{foot} stick / slip"),
                         _image(CAMERA_TOPIC, "floor camera")))


def _rcof_plot() -> fl.PlotPanel:
    series = []
    for foot in FEET:
        c_rcof, c_cof = COLOURS[foot]
        t = f"{VIEW_PREFIX}/{foot}/rcof"
        series += [fl.PlotSeries(value=f"{t}.rcof", label=f"{foot} RCOF", color=c_rcof),
                   fl.PlotSeries(value=f"{t}.floor_cof", label=f"{foot} floor COF (static)",
                                 color=c_cof, line_style="dashed"),
                   fl.PlotSeries(value=f"{t}.floor_mu_kinetic", label=f"{foot} floor COF (kinetic)",
                                 color=c_cof, line_style="dotted")]
    return fl.PlotPanel(title="RCOF vs floor COF [-]", config=fl.PlotConfig(
        paths=series, min_y_value=0.0, y_axis_label="COF [-]", show_legend=True))


def _grf_plot() -> fl.PlotPanel:
    series = []
    for foot in FEET:
        w = f"/{foot}/ft/total_wrench.wrench.force"
        series += [fl.PlotSeries(value=f"{w}.z", label=f"{foot} F_z [N]", color=COLOURS[foot][0]),
                   fl.PlotSeries(value=f"{w}.x", label=f"{foot} F_x [N]", color=COLOURS[foot][1]),
                   fl.PlotSeries(value=f"{w}.y", label=f"{foot} F_y [N]", color=COLOURS[foot][1],
                                 line_style="dotted")]
    return fl.PlotPanel(title="ground reaction force [N]", config=fl.PlotConfig(
        paths=series, y_axis_label="force [N]", show_legend=True))


def build() -> fl.Layout:
    feet = fl.TabContainer(tabs=[fl.TabItem(title=f"{foot} foot", content=_foot_images(foot))
                                 for foot in FEET])
    side = _split("column", _rcof_plot(), _grf_plot(),
                  fl.TabContainer(tabs=[
                      fl.TabItem(title="events", content=fl.LogPanel(
                          title="alerts and gait events",
                          config=fl.LogConfig(topic_to_render=EVENTS_TOPIC, show_name=True))),
                      fl.TabItem(title="raw: left alerts", content=fl.RawMessagesPanel(
                          config=fl.RawMessagesConfig(topic_path="/left/slip/alerts"))),
                      fl.TabItem(title="raw: right alerts", content=fl.RawMessagesPanel(
                          config=fl.RawMessagesConfig(topic_path="/right/slip/alerts"))),
                      fl.TabItem(title="raw: floor", content=fl.RawMessagesPanel(
                          config=fl.RawMessagesConfig(topic_path=f"{VIEW_PREFIX}/floor")))]),
                  proportions=(1.2, 1.0, 1.0))
    return fl.Layout(content=_split("row", feet, side, proportions=(3.0, 2.0)))


def layout_json() -> str:
    """The layout as committed: indented JSON, one trailing newline."""
    return json.dumps(json.loads(build().to_json()), indent=2) + "\n"


def main(argv: list[str] | None = None) -> int:
    out = Path((argv if argv is not None else sys.argv[1:])[0]) if (argv or sys.argv[1:]) else LAYOUT_FILE
    out.write_text(layout_json())
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

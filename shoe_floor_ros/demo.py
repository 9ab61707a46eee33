"""``shoe-floor demo``: the main job on a built-in default, no hardware.

1. The committed delayed-slip-on-soap bag (``bags/delayed_slip_soap``, simulated) is streamed by
   the device emulators over UDP on loopback, in real time, looping, as the shoe would send it:
   both F/T sensors in the shoe protocol and the PSECR array.
2. The live graph of the left foot runs, one process per node: ft_driver, psecr_reader,
   pressure_estimator, slip_predictor, rcof_monitor, and the example assistive-device subscriber
   alert_listener (it prints every alert with its latency).
3. ``shoe-floor record`` records every topic into ``<out>/live_bag`` (MCAP).
4. ``shoe-floor analyze`` replays that bag offline (no DDS) into ``<out>/report/report.html``
   with figures and CSVs.
"""

from __future__ import annotations

import argparse
import shutil
import signal
import sys
import time
from pathlib import Path

from shoe_floor_ros.bag.reader import BagReader
from shoe_floor_ros.resources import bags_dir
from shoe_floor_ros.ros.launcher import NodeSpec, device_command
from shoe_floor_ros.ros.livegraph import LiveGraph

DEFAULT_BAG = "delayed_slip_soap"   # in the installed bags/


def _wait_for_line(path: Path, text: str, count: int, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and path.read_text().count(text) >= count:
            return True
        time.sleep(0.05)
    return False


def main(argv: list[str] | None = None, prog: str = "shoe-floor demo") -> int:
    ap = argparse.ArgumentParser(prog=prog, description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bag", type=Path, default=None,
                    help=f"recording the emulators stream (default: bags/{DEFAULT_BAG})")
    ap.add_argument("--floor", choices=["soap", "dry"], default="soap", help="floor condition (mu)")
    ap.add_argument("--duration-s", type=float, default=6.0, help="seconds of live streaming")
    ap.add_argument("--rate-hz", type=float, default=100.0, help="sensor rate (100..1000)")
    ap.add_argument("--out", type=Path, default=Path("demo_out"), help="output directory")
    args = ap.parse_args(argv)
    args.bag = args.bag or bags_dir() / DEFAULT_BAG

    out = args.out
    if out.exists():
        shutil.rmtree(out)
    (out / "logs").mkdir(parents=True)
    live_bag = out / "live_bag"
    topics = [f"/left/{t}" for t in ("ft/forefoot/wrench", "ft/hindfoot/wrench", "ft/total_wrench",
                                      "psecr/readings", "pressure/field", "friction/field",
                                      "slip/alerts", "rcof/state", "rcof/alerts", "gait/events",
                                      "gait/steps")] + ["/diagnostics"]
    print(f"[demo] streaming {args.bag.name} over UDP at {args.rate_hz:g} Hz for {args.duration_s:g} s "
          f"into the live graph (floor: {args.floor}); output in {out}/", flush=True)
    listener = NodeSpec("alert_listener", "/", "alert_listener")
    with LiveGraph(out / "logs", "left", args.floor, extra_nodes=(listener,)) as g:
        rec_log = out / "logs" / "record.log"
        rec = g.sup.start("recorder", device_command(("record", str(live_bag), "--topics", *topics)),
                          log=rec_log)
        if not _wait_for_line(rec_log, "[record] subscribed", len(topics), 30):
            print("[demo] warning: the recorder did not see every topic:\n" + rec_log.read_text())
        g.stream(f"bag:{args.bag}", args.rate_hz, args.duration_s)
        while g.streaming():
            time.sleep(0.1)
            g.check_alive()
        time.sleep(1.0)  # let the last samples through the graph before the recorder stops
        rec.send_signal(signal.SIGINT)
        rec.wait(15)
        triggers = g.triggers_sent()
    alerts = [ln for ln in (out / "logs" / "alert_listener.log").read_text().splitlines()
              if ln.startswith("[alert]")]
    with BagReader(live_bag) as r:
        counts = r.message_counts
    print(f"[demo] the emulators sent {triggers} triggers; recorded per topic:")
    for t in sorted(counts):
        print(f"    {t:<28} {counts[t]:>6}")
    print(f"[demo] {len(alerts)} alerts received by the assistive-device subscriber:")
    for ln in alerts[:30]:
        print("    " + ln)

    from shoe_floor_ros.cli.main import main as cli

    print("[demo] offline analysis of the recorded bag:", flush=True)
    rc = cli(["analyze", str(live_bag), "--out", str(out / "report"), "--feet", "left",
              "--config", str(g.params_file), "--no-progress"])
    steps = out / "report" / "steps.csv"
    if steps.exists():
        lines = steps.read_text().splitlines()[:8]
        print("[demo] steps.csv:\n" + "".join(f"    {ln}\n" for ln in lines))
    print(f"[demo] done: live bag {live_bag}, report {out / 'report' / 'report.html'}")
    return rc


if __name__ == "__main__":
    sys.exit(main())

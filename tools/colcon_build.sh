#!/usr/bin/env bash
# Show that both packages build with colcon as in a normal ROS 2 Jazzy workspace: a fresh
# workspace in a temp dir, the repo's two packages, colcon from PyPI, the venv as the underlay.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
VENV=$ROOT/.venv
WS=$(mktemp -d)
trap 'rm -rf "$WS"' EXIT
export AMENT_PREFIX_PATH=$VENV CMAKE_PREFIX_PATH=$VENV PATH=$VENV/bin:$PATH
cd "$WS"
colcon --log-base "$WS/log" build --paths "$ROOT" "$ROOT/msg_defs" \
  --build-base "$WS/build" --install-base "$WS/install" \
  --cmake-args -DBUILD_TESTING=OFF -DPython3_EXECUTABLE="$VENV/bin/python" \
  --event-handlers console_direct- console_start_end+
# the installed workspace works as an overlay: messages and the package import from it
# shellcheck disable=SC1091
set +u; . "$WS/install/setup.bash"; set -u
python - <<'PY'
import os, shoe_floor_msgs.msg, shoe_floor_ros
assert "install" in shoe_floor_msgs.msg.__file__, shoe_floor_msgs.msg.__file__
print("colcon overlay OK:", shoe_floor_msgs.msg.__file__)
PY
ls "$WS/install/shoe_floor_ros/lib/shoe_floor_ros/" | tr '\n' ' '; echo

# The installed package works on its own: analyze a bag and simulate a scene from the install
# space, with the checkout's package, config, bags and message definitions out of reach (empty
# tmpfs mounts over them in a private mount namespace when `unshare` allows it; the venv stays).
RUN=$WS/run
mkdir -p "$RUN"
SHARE=$WS/install/shoe_floor_ros/share/shoe_floor_ros
SF=$WS/install/shoe_floor_ros/lib/shoe_floor_ros/shoe-floor
check_installed() {
  cd "$RUN"
  python - "$ROOT" <<'PY'
import sys
from pathlib import Path
import shoe_floor_ros, shoe_floor_ros.resources as r
root = Path(sys.argv[1]).resolve()
used = [Path(shoe_floor_ros.__file__), r.config_file(), r.scenes_dir(), r.bags_dir(), r.msg_dir()]
assert not any(root in p.resolve().parents for p in used), f"resources from the checkout: {used}"
print("installed resources:", *used, sep="\n  ")
PY
  "$SF" analyze "$SHARE/bags/delayed_slip_soap" --out "$RUN/analysis" --floor soap --no-progress
  test -s "$RUN/analysis/report.html" && test -s "$RUN/analysis/alerts.csv"
  "$SF" simulate heel_slip -o "$RUN/sim_bag"
  test -f "$RUN/sim_bag/metadata.yaml"
  echo "install-space analyze + simulate OK (source tree out of reach)"
}
if unshare -rm true 2>/dev/null; then
  export -f check_installed
  export ROOT RUN SHARE SF
  unshare -rm bash -euo pipefail -c '
    for d in shoe_floor_ros config bags msg_defs test tools; do
      [ -d "$ROOT/$d" ] && mount -t tmpfs none "$ROOT/$d"
    done
    check_installed'
else
  echo "(unshare not permitted: checking the install space with the checkout in place)"
  check_installed
fi

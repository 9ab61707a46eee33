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

#!/usr/bin/env bash
# Set up everything from nothing, idempotently: .venv with the pinned ROS 2 Jazzy wheels and the
# other dependencies, shoe_floor_msgs built and installed into the venv, shoe_floor_ros editable.
# Each step is skipped when the stamp of its inputs is unchanged.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PYTHON:-python3}
VENV=$ROOT/.venv
STAMPS=$VENV/.stamps
log() { printf '[bootstrap] %s\n' "$*"; }
hash_of() { cat "$@" | sha256sum | cut -c1-16; }
# pip, quiet; on failure print its log without this machine's noisy find-links warnings
pip_q() {
  local out; out=$(mktemp)
  if ! "$VENV/bin/python" -m pip install -q --disable-pip-version-check "$@" >"$out" 2>&1; then
    grep -v "is ignored: it is neither a file nor a directory" "$out" >&2; rm -f "$out"; return 1
  fi
  rm -f "$out"
}

if [ ! -x "$VENV/bin/python" ]; then
  log "creating $VENV"
  "$PY" -m venv "$VENV"
fi
mkdir -p "$STAMPS"
VPY=$VENV/bin/python

req_hash=$(hash_of requirements/*.txt)
if [ "$(cat "$STAMPS/requirements" 2>/dev/null)" != "$req_hash" ]; then
  log "installing pinned dependencies (about a minute)"
  pip_q -r requirements/runtime.txt -r requirements/build.txt -r requirements/dev.txt
  "$VPY" -c "import rclpy, rosbags, numba, cv2, scipy, mcap_ros2" \
    || { echo "[bootstrap] ERROR: dependency install incomplete" >&2; exit 1; }
  # The wheels' exported CMake targets carry their build machine's include paths; point them at
  # this interpreter's and numpy's include dirs or rosidl's Python generator cannot configure.
  py_inc=$("$VPY" -c "import sysconfig; print(sysconfig.get_paths()['include'])")
  np_inc=$("$VPY" -c "import numpy; print(numpy.get_include())")
  grep -rlZ --include='*.cmake' -e '/opt/python/cp311-cp311' "$VENV/share" 2>/dev/null \
    | xargs -0 -r sed -i \
      -e "s#/opt/python/cp311-cp311/lib/python3.11/site-packages/numpy/_core/include#${np_inc}#g" \
      -e "s#/opt/python/cp311-cp311/include/python3.11#${py_inc}#g" || true
  echo "$req_hash" > "$STAMPS/requirements"
  rm -f "$STAMPS/msgs"
fi

msg_hash=$(hash_of msg_defs/CMakeLists.txt msg_defs/package.xml msg_defs/msg/*.msg)
if [ "$(cat "$STAMPS/msgs" 2>/dev/null)" != "$msg_hash" ] || ! "$VPY" -c "import shoe_floor_msgs.msg" 2>/dev/null; then
  log "building shoe_floor_msgs into the venv"
  BUILD=$ROOT/.build/shoe_floor_msgs
  rm -rf "$BUILD"
  mkdir -p "$BUILD"
  export AMENT_PREFIX_PATH=$VENV CMAKE_PREFIX_PATH=$VENV PATH=$VENV/bin:$PATH
  cmake -S msg_defs -B "$BUILD" -DCMAKE_INSTALL_PREFIX="$VENV" -DBUILD_TESTING=OFF \
    -DPython3_EXECUTABLE="$VPY" -DCMAKE_BUILD_TYPE=Release > "$BUILD/configure.log" 2>&1 \
    || { tail -30 "$BUILD/configure.log" >&2; exit 1; }
  cmake --build "$BUILD" -j 2 > "$BUILD/build.log" 2>&1 || { tail -30 "$BUILD/build.log" >&2; exit 1; }
  cmake --install "$BUILD" > "$BUILD/install.log" 2>&1 || { tail -30 "$BUILD/install.log" >&2; exit 1; }
  "$VPY" -c "import shoe_floor_msgs.msg" || { echo "[bootstrap] ERROR: shoe_floor_msgs not importable" >&2; exit 1; }
  echo "$msg_hash" > "$STAMPS/msgs"
fi

pkg_hash=$(hash_of setup.py setup.cfg package.xml)
if [ "$(cat "$STAMPS/package" 2>/dev/null)" != "$pkg_hash" ] || [ ! -x "$VENV/bin/shoe-floor" ]; then
  log "installing shoe_floor_ros (editable)"
  pip_q --no-deps --no-build-isolation -e .
  # ament_python puts executables in lib/<pkg> (where `ros2 run` looks); expose them on the venv PATH
  for exe in "$VENV"/lib/shoe_floor_ros/*; do ln -sf "$exe" "$VENV/bin/$(basename "$exe")"; done
  echo "$pkg_hash" > "$STAMPS/package"
fi
log "ready: $VENV"

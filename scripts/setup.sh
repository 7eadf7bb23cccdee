#!/usr/bin/env bash
# Installs everything snow_nav needs (apt, pip) and builds the workspace. Idempotent: when
# everything is there it only checks and runs an incremental build (about 25 s).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
log() { printf '[setup] %s\n' "$*" >&2; }

APT_PKGS=(
  ros-core rosbash tf2-tools python3-rostest librostest-dev catkin ros-message-generation ros-message-runtime
  libroscpp-dev librosbag-dev python3-rosbag ros-rosgraph-msgs python3-rosgraph-msgs
  ros-std-msgs ros-sensor-msgs ros-nav-msgs ros-geometry-msgs ros-visualization-msgs ros-tf2-msgs
  libstd-msgs-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libvisualization-msgs-dev libtf2-msgs-dev libtf2-ros-dev
  python3-std-msgs python3-sensor-msgs python3-nav-msgs python3-geometry-msgs python3-visualization-msgs python3-tf2-msgs
  ros-diagnostic-msgs python3-diagnostic-msgs
  topic-tools
  iproute2 nftables
  libompl-dev liboctomap-dev octomap-tools
  geographiclib-tools
  libopencv-dev libclang-dev clang
  python3-venv python3-numpy
  rviz libgl1-mesa-dri xvfb xauth imagemagick fonts-dejavu-core graphviz
)
missing=()
for p in "${APT_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  log "apt: installing ${#missing[@]} packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  log "apt: all ${#APT_PKGS[@]} packages present"
fi

# Python venv on Debian's interpreter (ROS's), seeing the system packages.
if [ ! -x .venv/bin/python ]; then
  log "venv: creating .venv"
  /usr/bin/python3 -m venv --system-site-packages .venv
fi
if ! .venv/bin/python -c "import onnxruntime" 2>/dev/null || [ requirements.txt -nt .venv/.installed ]; then
  log "pip: installing requirements.txt"
  .venv/bin/pip install -q --disable-pip-version-check -r requirements.txt -c constraints.txt
  touch .venv/.installed
else
  log "pip: requirements present"
fi

# Build: catkin (C++ packages, messages) which also runs cargo build --release for the Rust nodes.
export PATH="/usr/bin:/bin:${PATH}:${HOME}/.cargo/bin"
command -v cargo >/dev/null || { log "cargo not found (expected the machine's rustup toolchain)"; exit 1; }
# cargo-nextest runs the test suite (scripts/test.sh); this kind of machine ships it
if ! cargo nextest --version >/dev/null 2>&1; then
  log "cargo-nextest: installing from crates.io (cargo install --locked cargo-nextest)"
  cargo install --locked cargo-nextest >/dev/null 2>&1 || { log "cargo-nextest failed to install"; exit 1; }
fi
log "build: catkin_make (runs cargo build --release)"
catkin_make -C "$ROOT/catkin_ws" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release \
  > "$ROOT/catkin_ws/build.log" 2>&1 || { tail -n 60 "$ROOT/catkin_ws/build.log"; log "build failed (full log: catkin_ws/build.log)"; exit 1; }
log "build: ok (source env.sh to use it)"

#!/usr/bin/env bash
# The README's main command: set-up, then a simulated run headless, recorded to a bag, and its
# report (out/mission/report.md, report.json, frame.png).
#
# What runs today: the snow_sim simulator through `roslaunch snow_nav sim.launch` (UAV flying
# frontier goals, UGV waiting, drifts forming on the road) with segmentation_node (the road
# U-Net) and the Otsu baseline segmenting the camera live, ekf_node localising the UAV, and
# tracker_node tracking the UGV whenever the camera sees it, mapper_node mapping and
# explorer_node steering the UAV to frontiers (both segmenters' road IoU, the EKF's and the
# tracker's error against ground truth are in the report; the OctoMap is written to map.bt).
# The planning and control nodes join this launch as their issue lands (issue 8).
#
#   scripts/mission.sh [--seed N] [--duration S] [--weather W] [--out DIR]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SEED=1; DURATION=60; WEATHER=clear; OUT="$ROOT/out/mission"
while [ $# -gt 0 ]; do
  case "$1" in
    --seed) SEED="$2"; shift 2;;
    --duration) DURATION="$2"; shift 2;;
    --weather) WEATHER="$2"; shift 2;;
    --out) OUT="$2"; shift 2;;
    *) echo "unknown argument $1"; exit 2;;
  esac
done
bash "$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/env.sh"
mkdir -p "$OUT"
PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:${PORT}"
export ROS_HOME="$OUT/ros"
roscore -p "$PORT" > "$OUT/roscore.log" 2>&1 &
CORE=$!
trap 'kill -INT $CORE 2>/dev/null; wait $CORE 2>/dev/null || true' EXIT
for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
echo "[mission] seed $SEED, ${DURATION} s of sim time, weather $WEATHER; recording to $OUT/mission.bag"
roslaunch snow_nav mission_sim.launch seed:="$SEED" duration:="$DURATION" weather:="$WEATHER" \
  bag:="$OUT/mission.bag" octomap:="$OUT/map.bt" > "$OUT/roslaunch.log" 2>&1
echo "[mission] run finished; writing the report"
snow_nav sim report --bag "$OUT/mission.bag" --out "$OUT"
echo "[mission] report: $OUT/report.md"

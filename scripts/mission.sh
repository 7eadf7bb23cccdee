#!/usr/bin/env bash
# The README's main command: set-up, then the whole mission headless (launch/mission.launch under
# a private roscore: simulator, EKF, U-Net, mapper + explorer, tracker, planner, TEB,
# mission_node, link, pure pursuit), recorded, and its report: out/mission/report.md and
# report.json, map.png (semantic map, planned and driven paths), errors.png, link.png, rviz
# renders of the bag (render/), the bag and the OctoMap (map.bt).
#
#   scripts/mission.sh [--seed N] [--weather W] [--duration S] [--out DIR]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SEED=1; DURATION=400; WEATHER=clear; OUT="$ROOT/out/mission"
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
cd "$ROOT"
echo "[mission] seed $SEED, weather $WEATHER, at most ${DURATION} s of sim time; output in $OUT"
snow_nav mission --seed "$SEED" --weather "$WEATHER" --duration "$DURATION" --out "$OUT" --render-at 40,120
echo "[mission] report: $OUT/report.md"

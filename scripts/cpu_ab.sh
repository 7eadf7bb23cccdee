#!/usr/bin/env bash
# Side-by-side CPU of two builds of the stack's nodes on the same missions, alternated (A B A B
# ...), so that the shared machine's drift in speed falls on both alike:
#
#   scripts/cpu_ab.sh BASE_BIN_DIR OUT_DIR [RUNS] [-- extra snow_nav mission arguments for A]
#
# BASE_BIN_DIR holds the baseline's node binaries (a copy of catkin_ws/devel/lib/snow_nav made
# by `scripts/setup.sh` at the baseline's commit; its sim_node is replaced by this checkout's, so
# that both report the simulator's pace). B is this checkout's build. Each run is seed 3's short
# course (config/sim_short_mission.yaml) at the camera's 10 Hz; the reports land in
# OUT_DIR/{A,B}N.json and OUT_DIR/ab.json gathers them (`snow_nav mission`'s `nodes`).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BASE="$1"; OUT="$2"; RUNS="${3:-2}"; shift $(( $# >= 3 ? 3 : $# ))
[ "${1:-}" = "--" ] && shift
cd "$ROOT"
# shellcheck disable=SC1091
source env.sh
export ROS_MASTER_URI=http://127.0.0.1:9
D=catkin_ws/devel/lib/snow_nav
mkdir -p "$OUT"
NEW="$OUT/bin_b"; rm -rf "$NEW" "$OUT/bin_a"; cp -a "$D" "$NEW"
cp -a "$BASE" "$OUT/bin_a"; cp "$NEW/sim_node" "$OUT/bin_a/sim_node"
restore() { rm -rf "$D"; cp -a "$NEW" "$D"; }
trap restore EXIT
run() {
  local name=$1 bins=$2; shift 2
  rm -rf "$D"; cp -a "$bins" "$D"
  echo "[cpu_ab] $name" >&2
  snow_nav mission --seed 3 --duration 250 --json --drop-bag --out "$OUT/$name" \
    --arg sim_config:="$ROOT/config/sim_short_mission.yaml" "$@" > "$OUT/$name.json"
}
for i in $(seq 1 "$RUNS"); do
  run "A$i" "$OUT/bin_a" "$@"
  run "B$i" "$NEW"
done
/usr/bin/python3 - "$OUT" "$RUNS" <<'PY'
import json, sys
out, runs = sys.argv[1], int(sys.argv[2])
rs = {f"{k}{i}": json.load(open(f"{out}/{k}{i}.json")) for i in range(1, runs + 1) for k in "AB"}
json.dump({n: {"success": r["success"], "sim_time_s": r["sim_time_s"], "real_time_factor": r["real_time_factor"],
               "uav_stack_cores_per_sim_s": r.get("uav_stack_cores_per_sim_s"), "nodes": r["nodes"]} for n, r in rs.items()},
          open(f"{out}/ab.json", "w"), indent=1)
PY
echo "[cpu_ab] $OUT/ab.json" >&2

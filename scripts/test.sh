#!/usr/bin/env bash
# The whole test suite: set-up (scripts/setup.sh), then cargo nextest (unit, property and
# integration tests, rosbag-replay tests under private roscores; eight slots on two cores, the
# missions one at a time: .config/nextest.toml) and the catkin tests
# (rostest). Exits non-zero on any failure. .ci/run calls exactly this.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
bash scripts/setup.sh || { echo "set-up failed"; exit 1; }
# shellcheck disable=SC1091
source "$ROOT/env.sh"
# tests start their own masters; nothing may talk to a default one
export ROS_MASTER_URI=http://127.0.0.1:9
LOG_DIR="$ROOT/target/test-logs"
mkdir -p "$LOG_DIR"
fail=0

echo "== cargo nextest run --release --workspace (.config/nextest.toml)"
cargo nextest run --release --workspace --no-fail-fast 2>&1 | tee "$LOG_DIR/cargo-test.log"
[ "${PIPESTATUS[0]}" -eq 0 ] || fail=1
# nextest's last line: "Summary [ Ns] N tests run: P passed, F failed, ..., S skipped"
summary_line=$(grep -E '^ *Summary \[' "$LOG_DIR/cargo-test.log" | tail -n 1)
c_pass=$(echo "$summary_line" | grep -oE '[0-9]+ passed' | awk '{print $1}')
c_fail=$(echo "$summary_line" | grep -oE '[0-9]+ (failed|timed out)' | awk '{s+=$1} END {print s+0}')
if [ -z "$c_pass" ]; then
  echo "cargo nextest: no summary (see $LOG_DIR/cargo-test.log)"; fail=1; c_pass=0; c_fail=$(( c_fail + 1 ))
fi

echo "== catkin tests (rostest)"
rm -rf "$ROOT/catkin_ws/build/test_results"
catkin_make -C "$ROOT/catkin_ws" -DPYTHON_EXECUTABLE=/usr/bin/python3 -DCMAKE_BUILD_TYPE=Release run_tests \
  > "$LOG_DIR/catkin-run-tests.log" 2>&1 || true
summary=$(catkin_test_results "$ROOT/catkin_ws/build/test_results" 2>&1)
r_status=$?
echo "$summary" | tail -n 20
r_tests=$(echo "$summary" | sed -n 's/^Summary: \([0-9]*\) tests, \([0-9]*\) errors, \([0-9]*\) failures.*/\1/p')
r_bad=$(echo "$summary" | sed -n 's/^Summary: \([0-9]*\) tests, \([0-9]*\) errors, \([0-9]*\) failures.*/\2 \3/p' | awk '{print $1+$2}')
if [ -z "$r_tests" ] || [ "$r_tests" -eq 0 ]; then
  echo "catkin tests: none ran (see $LOG_DIR/catkin-run-tests.log)"; tail -n 40 "$LOG_DIR/catkin-run-tests.log"; fail=1; r_tests=0; r_bad=1
elif [ "$r_status" -ne 0 ] || [ "${r_bad:-1}" -ne 0 ]; then
  fail=1
fi

total_pass=$(( c_pass + r_tests - ${r_bad:-0} ))
total_fail=$(( c_fail + ${r_bad:-0} ))
echo
echo "cargo: ${c_pass} passed, ${c_fail} failed; rostest: ${r_tests} tests, ${r_bad:-0} failed"
echo "${total_pass} passed, ${total_fail} failed"
exit $fail

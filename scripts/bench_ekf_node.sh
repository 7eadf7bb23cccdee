#!/usr/bin/env bash
# CPU use of ekf_node at 100 Hz IMU + 5 Hz GPS: plays tests/fixtures/imu_gps_40s.bag at 1x
# under a private roscore and reads the node's user+system CPU time from /proc.
# Prints one JSON object: {"ekf_node_cpu_percent": ..., "seconds": ...}.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/env.sh"
PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:${PORT}"
TMP=$(mktemp -d); export ROS_HOME="$TMP"
roscore -p "$PORT" > "$TMP/roscore.log" 2>&1 & CORE=$!
NODE=; TFP=
trap 'kill -INT $NODE $TFP 2>/dev/null; sleep 1; kill -INT $CORE 2>/dev/null; wait 2>/dev/null; rm -rf "$TMP"' EXIT
for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
rosparam set /use_sim_time true
rosparam load "$ROOT/config/ekf.yaml" /ekf_node
rosrun tf2_ros static_transform_publisher 0 0 0 0 0 0 uav/base_link uav/imu_link > /dev/null 2>&1 & TFP=$!
"$ROOT/catkin_ws/devel/lib/snow_nav/ekf_node" odometry/filtered:=/uav/odometry/filtered > "$TMP/ekf.log" 2>&1 & NODE=$!
sleep 2
ticks() { awk '{print $14 + $15}' "/proc/$NODE/stat"; }
t0=$(ticks); s0=$(date +%s.%N)
rosbag play --clock -q "$ROOT/tests/fixtures/imu_gps_40s.bag"
t1=$(ticks); s1=$(date +%s.%N)
HZ=$(getconf CLK_TCK)
/usr/bin/python3 -c "import json; cpu=($t1-$t0)/$HZ; wall=$s1-$s0; print(json.dumps({'ekf_node_cpu_percent': round(100*cpu/wall, 2), 'cpu_s': cpu, 'seconds': round(wall, 2), 'imu_hz': 100, 'gps_hz': 5}))"

#!/usr/bin/env bash
# CPU use of the UAV's localisation at 100 Hz IMU + 5 Hz GPS, wired as launch/ekf.launch wires it
# (navsat_transform_node -> /uav/odometry/gps -> ekf_node): plays tests/fixtures/imu_gps_40s.bag
# at 1x under a private roscore and reads each node's user+system CPU time from /proc.
# Prints one JSON object: {"ekf_node_cpu_percent": ..., "navsat_node_cpu_percent": ..., ...}.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/env.sh"
PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:${PORT}"
TMP=$(mktemp -d); export ROS_HOME="$TMP"
roscore -p "$PORT" > "$TMP/roscore.log" 2>&1 & CORE=$!
NODE=; TFP=; NAV=
trap 'kill -INT $NODE $NAV $TFP 2>/dev/null; sleep 1; kill -INT $CORE 2>/dev/null; wait 2>/dev/null; rm -rf "$TMP"' EXIT
for _ in $(seq 100); do rosparam list >/dev/null 2>&1 && break; sleep 0.2; done
rosparam set /use_sim_time true
rosparam load "$ROOT/config/ekf.yaml" /ekf_node
rosrun tf2_ros static_transform_publisher 0 0 0 0 0 0 uav/base_link uav/imu_link > /dev/null 2>&1 & TFP=$!
rosparam load "$ROOT/config/navsat.yaml" /navsat_transform_node
"$ROOT/catkin_ws/devel/lib/snow_nav/navsat_transform_node" imu/data:=/uav/imu/data gps/fix:=/uav/gps/fix \
  odometry/filtered:=/uav/odometry/filtered odometry/gps:=/uav/odometry/gps gps/filtered:=/uav/gps/filtered > "$TMP/navsat.log" 2>&1 & NAV=$!
"$ROOT/catkin_ws/devel/lib/snow_nav/ekf_node" odometry/filtered:=/uav/odometry/filtered > "$TMP/ekf.log" 2>&1 & NODE=$!
sleep 2
ticks() { awk '{print $14 + $15}' "/proc/$1/stat"; }
t0=$(ticks $NODE); n0=$(ticks $NAV); s0=$(date +%s.%N)
rosbag play --clock -q "$ROOT/tests/fixtures/imu_gps_40s.bag"
t1=$(ticks $NODE); n1=$(ticks $NAV); s1=$(date +%s.%N)
HZ=$(getconf CLK_TCK)
/usr/bin/python3 -c "import json; cpu=($t1-$t0)/$HZ; nav=($n1-$n0)/$HZ; wall=$s1-$s0; print(json.dumps({'ekf_node_cpu_percent': round(100*cpu/wall, 2), 'navsat_node_cpu_percent': round(100*nav/wall, 2), 'cpu_s': cpu, 'navsat_cpu_s': nav, 'seconds': round(wall, 2), 'imu_hz': 100, 'gps_hz': 5}))"

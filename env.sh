# snow_nav environment: `source env.sh` in bash. ROS on a loopback master, the built
# workspace, Debian's python (/usr/bin) before pyenv's, and the snow_nav CLI on PATH.
# (works under `set -u` too: catkin's profile scripts read unset variables)
case $- in *u*) _snow_nounset=1; set +u;; *) _snow_nounset=0;; esac
SNOW_NAV_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export SNOW_NAV_ROOT
export PATH="/usr/bin:/bin:${PATH}:${HOME}/.cargo/bin"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
export ROS_IP=127.0.0.1
unset ROS_HOSTNAME
export ROSCONSOLE_FORMAT='[${severity}] [${time}] ${node}: ${message}'
if [ -f "${SNOW_NAV_ROOT}/catkin_ws/devel/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "${SNOW_NAV_ROOT}/catkin_ws/devel/setup.bash"
else
  echo "snow_nav: workspace not built yet; run scripts/setup.sh" >&2
fi
# ONNX Runtime for the ort crate (load-dynamic), from the project's venv
for _so in "${SNOW_NAV_ROOT}"/.venv/lib/python3*/site-packages/onnxruntime/capi/libonnxruntime.so.1.*; do
  [ -f "$_so" ] && export ORT_DYLIB_PATH="$_so"
done
unset _so
[ "$_snow_nounset" = 1 ] && set -u
unset _snow_nounset

#!/usr/bin/env bash
# Run a command with the catkin devel space sourced and .venv first on PATH.
set -e
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
args=("$@")
set -- # catkin's setup.bash reads the positional arguments
set +u
# shellcheck disable=SC1091
source "$ROOT/.catkin_ws/devel/setup.bash"
export PATH="$ROOT/.venv/bin:$PATH"
export ROS_HOME="${ROS_HOME:-$ROOT/build/ros_home}"
# The numba cache directory (keyed on the core's source) is set by mbcbf itself when it is imported
# (src/mbcbf/_kernel_cache.py), so a plain roslaunch gets the same key.
exec "${args[@]}"

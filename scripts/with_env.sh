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
# numba checks only the cached function's own file; the flow kernels inline code from other core
# files, so key the cache on all of them.
kernels=$(cat "$ROOT"/src/mbcbf/*.py "$ROOT"/src/mbcbf/backups/*.py | md5sum | cut -c1-12)
export NUMBA_CACHE_DIR="${NUMBA_CACHE_DIR:-$ROOT/build/numba_cache/$kernels}"
exec "${args[@]}"

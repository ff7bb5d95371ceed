#!/usr/bin/env bash
# `make demo`: the whole stack on the simulated robot, headless, with a scripted person on the pad.
#   bash scripts/with_env.sh bash scripts/demo.sh [DURATION_S] [OUT_DIR]
#   OBSTACLES=sensed (make demo OBSTACLES=sensed): obstacles from the simulated cameras through the tracker
#   SCENE=building (make demo SCENE=building): config/maps/building.yaml (corridor, door, room) and its plan
#   WALLS_AS_DISCS=M: the map's walls go to the filter as discs M metres apart (a discs-only filter); 0 = segments
# Runs launch/sim.launch headless:=true on a master of its own (a free port), records OUT/run.bag
# (every /mbcbf topic, /cmd_vel, /joy, /tf) from the start until DURATION seconds after the filter is up, then writes
# OUT/params.yaml, OUT/config.yaml, OUT/metrics.json and the plots, and stops every process it started.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DURATION="${1:-60}"
OUT="${2:-$ROOT/out/demo-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
PORT="$(python -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://localhost:$PORT" ROS_IP=127.0.0.1
unset ROS_HOSTNAME
LOG="$OUT/logs"; mkdir -p "$LOG"; export ROS_LOG_DIR="$LOG"
pids=()
cleanup() {  # SIGINT first (rosbag closes the bag, roslaunch stops its nodes), then SIGTERM what is left
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -INT "${pids[i]}" 2>/dev/null || true; done
  for _ in $(seq 1 50); do
    alive=0; for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ $alive = 0 ] && break; sleep 0.2
  done
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

echo "demo: master on port $PORT, ${DURATION} s, output in $OUT"
roscore -p "$PORT" > "$LOG/roscore.out" 2>&1 & pids+=($!)
for _ in $(seq 1 100); do rostopic list > /dev/null 2>&1 && break; sleep 0.2; done
rosbag record -O "$OUT/run.bag" -e '/mbcbf/.*' /cmd_vel /joy /tf __name:=demo_record > "$LOG/rosbag.out" 2>&1 & pids+=($!)
roslaunch "$ROOT/launch/sim.launch" headless:=true scripted_driver:=true obstacles:="${OBSTACLES:-yaml}" \
  scene:="${SCENE:-cone}" walls_as_discs:="${WALLS_AS_DISCS:-0.0}" \
  > "$LOG/roslaunch.out" 2>&1 & pids+=($!)
# The first run after the core's sources change compiles every kernel (src/mbcbf/_kernel_cache.py) in each node at
# once: the sensed building demo took over 3 minutes on 2 cores before the filter's first status.  So wait up to
# DEMO_WAIT seconds (default 900), saying so every minute.
echo "demo: waiting for the safety filter (the first run after an update compiles the kernels: minutes) ..."
timeout "${DEMO_WAIT:-900}" python - <<'PY'
import rospy
from mbcbf.msg import SafetyStatus
rospy.init_node("demo_wait", anonymous=True)
waited = 0
while not rospy.is_shutdown():
    try:
        if len(rospy.wait_for_message("/mbcbf/safety_status", SafetyStatus, timeout=60).in_backup_set):
            break
    except rospy.exceptions.ROSException:
        waited += 60
        print(f"demo: still waiting for the safety filter after {waited} s (compiling kernels?)", flush=True)
PY
echo "demo: recording for ${DURATION} s ..."
sleep "$DURATION"
rosparam dump "$OUT/params.yaml"
cleanup; pids=()
trap - EXIT
python -m mbcbf.ros.run_log --bag "$OUT/run.bag" --params "$OUT/params.yaml" --out "$OUT"  # config.yaml, run.npz
python -m mbcbf.sim.run_report --run "$OUT"  # metrics.json and the plots
echo "demo: done; bag, config, metrics and plots are in $OUT"
ls -1 "$OUT"

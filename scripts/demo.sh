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
case "${SCENE:-cone}" in cone | building) ;; *) echo "demo: SCENE must be cone or building; got '${SCENE}'" >&2; exit 2 ;; esac
case "${OBSTACLES:-yaml}" in yaml | sensed) ;; *)
  echo "demo: OBSTACLES must be yaml or sensed; got '${OBSTACLES}'" >&2; exit 2 ;;
esac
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
# A node that dies meanwhile (e.g. on a bad parameter), or roslaunch exiting, ends the wait with its log. Wall-clock
# time: with use_sim_time, ROS time stops when the simulated robot does.
echo "demo: waiting for the safety filter (the first run after an update compiles the kernels: minutes) ..."
ROSLAUNCH_PID="${pids[-1]}" ROSLAUNCH_LOG="$LOG/roslaunch.out" timeout "${DEMO_WAIT:-900}" python - <<'PY'
import os
import sys
import time

import rospy
from mbcbf.msg import SafetyStatus


def alive(pid):  # a zombie (exited, not yet reaped by this script) counts as exited
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


rospy.init_node("demo_wait", anonymous=True)
up = []
rospy.Subscriber("/mbcbf/safety_status", SafetyStatus, lambda msg: up.append(len(msg.in_backup_set) > 0))
pid, start, said = int(os.environ["ROSLAUNCH_PID"]), time.monotonic(), 0
while not any(up):
    with open(os.environ["ROSLAUNCH_LOG"]) as f:
        log = f.readlines()
    died = [i for i, line in enumerate(log) if "process has died" in line]
    if died or not alive(pid):
        what = "a node died" if died else "roslaunch exited"
        at = died[0] + 1 if died else len(log)
        sys.exit(f"demo: {what} before the safety filter came up ({os.environ['ROSLAUNCH_LOG']}):\n"
                 + "".join(log[max(at - 12, 0):at]))
    waited = int(time.monotonic() - start)
    if waited // 60 > said:
        said = waited // 60
        print(f"demo: still waiting for the safety filter after {60 * said} s (compiling kernels?)", flush=True)
    time.sleep(0.5)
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

#!/usr/bin/env python3
"""Count stale Joys after a pad unplug, over N runs of the joystick node harness (each with its own rosmaster).

    bash scripts/with_env.sh python scripts/pad_unplug_runs.py 20

Each run is ``test/test_ground_joystick.py ros-harness``: nodes/joystick with an SDL virtual pad, the stick and
the deadman held. The pad is unplugged twice: once between two polls ("between"), and once inside the node's
own SDL pump with the removal event lost ("pump_lost"). Per unplug it prints the Joys received after it (n),
the released ones among them (released: 1 is right), and the non-released ones stamped after the unplug
(stale; stale_10ms: more than 10 ms after it). Held Joys published before the unplug may still arrive after
it, so n can be above 1. Load the machine yourself while it runs, for example with one busy loop per core.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RELEASED = [[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0], [0] * 11]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def run_harness(out_path: str, ros_home: str) -> dict:
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=ros_home)
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.STDOUT, start_new_session=True)
    try:
        subprocess.run([sys.executable, os.path.join(ROOT, "test", "test_ground_joystick.py"), "ros-harness",
                        out_path], env=env, capture_output=True, timeout=120, check=False)
    finally:
        os.killpg(master.pid, signal.SIGTERM)
        master.wait()
    with open(out_path) as f:
        return json.load(f)


def unplug_counts(res: dict, stage: str, at_key: str) -> dict:
    msgs = [[list(a), list(b)] for a, b in res[stage]]
    stamps, t0 = res[stage + "_stamps"], res[at_key]
    return {"n": len(msgs), "released": msgs.count(RELEASED),
            "stale": sum(s > t0 and m != RELEASED for m, s in zip(msgs, stamps)),
            "stale_10ms": sum(s > t0 + 0.010 and m != RELEASED for m, s in zip(msgs, stamps)),
            "last_released": msgs[-1:] == [RELEASED]}


def main(runs: int):
    stages = {"between": ("after_unplug", "unplug_at"), "pump_lost": ("after_pump_unplug", "pump_unplug_at")}
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            res = run_harness(os.path.join(tmp, f"run{i}.json"), os.path.join(tmp, f"ros{i}"))
            row = {name: unplug_counts(res, *keys) for name, keys in stages.items()}
            row["replug"] = res["replug_joy"]
            rows.append(row)
            print(i, row, flush=True)
    totals = {name: {k: sum(r[name][k] for r in rows) for k in ("n", "released", "stale", "stale_10ms")}
              for name in stages}
    one_each = all(r[name]["released"] == 1 and r[name]["last_released"] for r in rows for name in stages)
    print(f"runs {runs}: {totals}; exactly one released Joy, last, per unplug: {one_each}; "
          f"replug resumed: {sum(r['replug'] for r in rows)}/{runs}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 20)

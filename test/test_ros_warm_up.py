"""mbcbf.ros.safety.warm_up: after the node's warm-up, no step of the live loop compiles a kernel.

For the default filter (config/default.yaml) and the building profile (config/scene_building.yaml's
``safety_filter.filter`` over it: the GVR-Bot footprint, five backups): with the footprint a warm-up placed for the
point robot left the QP's polish to the first live step (a 17 s stall of the sensed building demo, 2026-12-23);
the live steps include a disc the driver pushes into beyond the footprint, and the script reports whether the
QP's polished path was taken, so the check can see that compile.

numba compiles a kernel on its first call with a new type signature (seconds on a cold cache; a 3.5 s stall of
the filter node was measured on its first 500-obstacle array when the warm-up stepped the Supervisor on
objects only).  The check runs in a fresh interpreter: in this one, other tests have compiled the kernels
already and nothing new could show.
"""
import json
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

SCRIPT = r"""
import gc, json, sys
import numpy as np
import yaml
from numba.core.registry import CPUDispatcher
from mbcbf import BackupFilter, Supervisor
from mbcbf.obstacles import Obstacle, Segment
from mbcbf.ros import params
from mbcbf.ros.safety import LoopConfig, SafetyLoop, warm_up

def signatures():
    return {o.py_func.__module__ + "." + o.py_func.__qualname__: len(o.signatures)
            for o in gc.get_objects() if isinstance(o, CPUDispatcher)}

with open("config/robot.yaml") as f:
    node = yaml.safe_load(f)["safety_filter"]
with open("config/default.yaml") as f:
    node["filter"] = yaml.safe_load(f)["filter"]
if sys.argv[1]:
    with open(sys.argv[1]) as f:
        node["filter"].update(yaml.safe_load(f)["safety_filter"]["filter"])
filt = BackupFilter(params.filter_config(node))
config = params.dataclass_from(LoopConfig, node, ignore=("filter", "static_obstacles", "input_limits"))
static = params.obstacles(node.get("static_obstacles"))
warm_up(filt, config, static)
before = signatures()
rng = np.random.default_rng(0)
xy = rng.uniform(-20.0, 20.0, size=(2000, 2))
xy = xy[np.abs(xy[:, 1]) > 1.5][:500]
live = [Obstacle(float(x), float(y), radius=0.3) for x, y in xy]
live += [Obstacle(6.0, 1.0, vx=-0.8, vy=0.1, radius=0.3), Segment(-2.0, -1.2, 8.0, -1.2, 0.05)]
ahead = [Obstacle(filt.config.footprint.reach + 1.2, -0.2, radius=0.4)]  # driven into: the QP binds
loop = SafetyLoop(Supervisor(filt), config, static)
statuses = []
for k, scene in enumerate([live, live[:3], ahead, live + [Obstacle(0.0, 0.0, radius=1.5)], []]):
    t = 10.0 + k
    loop.on_obstacles(scene, t, t, config.obstacle_sources[0])
    loop.on_odom([0.1 * k, 0.0, 0.05], t, t)
    loop.on_desired([0.6, 0.3] if scene is not ahead else [1.0, 0.0], t)
    out = loop.step(t)
    statuses.append(out.result.qp_status if out.result is not None else out.stop_text)
after = signatures()
json.dump({"new": {k: [before.get(k, 0), v] for k, v in after.items() if v != before.get(k, 0)},
           "kernels": len(after), "statuses": statuses}, sys.stdout)
"""


@pytest.mark.parametrize("profile", ["", "config/scene_building.yaml"], ids=["default", "building"])
def test_no_step_of_the_live_loop_compiles_after_the_warm_up(profile):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src") + os.pathsep + os.environ.get("PYTHONPATH", ""))
    run = subprocess.run([sys.executable, "-c", SCRIPT, profile], cwd=ROOT, env=env, capture_output=True,
                         text=True, timeout=1800)
    assert run.returncode == 0, run.stderr[-3000:]
    out = json.loads(run.stdout.strip().splitlines()[-1])
    assert out["kernels"] > 10  # the dispatchers were found (the check can see a compile)
    assert any("polished" in s for s in out["statuses"]), out["statuses"]  # a live step took the QP's polish
    assert out["new"] == {}, f"kernels first compiled by a live step (module.kernel: [before, after]): {out['new']}"

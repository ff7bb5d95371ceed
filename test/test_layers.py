"""The import graph keeps the layers (docs: README, "Layers"): the core imports no outer layer; the simulator
imports the core only; perception imports no ROS; the ROS edge imports the core and perception only, also through
what those import (so no simulator module is loaded by a node's ROS code); the robot's intention node reaches no
training or simulator module."""
import ast
import os
import subprocess
import sys

import pytest

SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
PKG = os.path.join(SRC, "mbcbf")


def module_name(path):
    rel = os.path.relpath(path, SRC)[:-3].replace(os.sep, ".")
    return rel[: -len(".__init__")] if rel.endswith(".__init__") else rel


def imports_of(path):
    """Absolute names of the mbcbf modules a file imports (at any depth, lazily or not)."""
    name = module_name(path)
    package = name if path.endswith("__init__.py") else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(open(path).read(), path)):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("mbcbf"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("mbcbf"):
                found.add(mod)
                found.update(f"{mod}.{a.name}" for a in node.names)  # "from . import x" may name a module
    return found


def graph():
    g = {}
    for root, _, files in os.walk(PKG):
        for f in files:
            if f.endswith(".py"):
                path = os.path.join(root, f)
                g[module_name(path)] = imports_of(path)
    return g


def in_layer(mod, prefixes):
    return any(mod == p or mod.startswith(p + ".") for p in prefixes)


OUTER = ("mbcbf.sim", "mbcbf.intention", "mbcbf.ros", "mbcbf.ground", "mbcbf.perception", "mbcbf.cli",
         "mbcbf.bench")
CORE_EXEMPT = ("mbcbf", "mbcbf.cli", "mbcbf.bench", "mbcbf.__main__")  # the package's lazy re-exports and entry points
INFERENCE = ("mbcbf.intention.config", "mbcbf.intention.features", "mbcbf.intention.model",
             "mbcbf.intention.predictor", "mbcbf.intention.runtime")


def test_the_core_imports_no_outer_layer():
    bad = {m: sorted(i for i in imps if in_layer(i, OUTER))
           for m, imps in graph().items() if not in_layer(m, OUTER) and m not in CORE_EXEMPT}
    assert not {m: i for m, i in bad.items() if i}, bad


# The one robot pose (base_in_imu applied to an Odometry) and its input checks are pure Python in mbcbf.ros.frames
# and mbcbf.ros.inputs (no rospy): the inference layer may use them, so that it sees the filter's state.
ROS_PURE = ("mbcbf.ros.frames", "mbcbf.ros.inputs")


def test_the_intention_inference_layer_imports_no_training_simulator_or_ros_code():
    bad = {m: sorted(i for i in imps if in_layer(i, ("mbcbf.intention.training", "mbcbf.sim", "mbcbf.ros"))
                     and not in_layer(i, ROS_PURE))
           for m, imps in graph().items() if m in INFERENCE}
    assert not {m: i for m, i in bad.items() if i}, bad


def test_the_intention_node_loads_no_training_or_simulator_module():
    """What nodes/intention_node imports from mbcbf, imported in a fresh interpreter: nothing of
    mbcbf.intention.training or mbcbf.sim may be loaded (sys.modules)."""
    node = os.path.join(os.path.dirname(SRC), "nodes", "intention_node")
    tree = ast.parse(open(node).read())
    mods = sorted({n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)
                   and n.module and n.module.startswith("mbcbf") and n.module != "mbcbf.msg"})
    assert mods, "the node imports nothing from mbcbf?"
    code = ("import sys\n" + "".join(f"import {m}\n" for m in mods)
            + "bad = sorted(m for m in sys.modules if m.startswith(('mbcbf.intention.training', 'mbcbf.sim')))\n"
            + "print(bad); sys.exit(1 if bad else 0)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", "")))
    if "No module named 'rospy'" in run.stderr or "No module named 'mbcbf.msg'" in run.stderr:
        pytest.skip("needs the ROS environment (scripts/with_env.sh)")
    assert run.returncode == 0, (mods, run.stdout, run.stderr[-2000:])


def test_the_pure_ros_modules_import_no_rospy():
    for m in ROS_PURE:
        path = os.path.join(SRC, *m.split(".")) + ".py"
        tree = ast.parse(open(path).read())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        assert not {x for x in names if x.split(".")[0] in ("rospy", "geometry_msgs", "nav_msgs")}, (m, names)


SIM = ("mbcbf.sim",)
ROS = ("mbcbf.ros",)
PERCEPTION = ("mbcbf.perception",)


def layer_of(mod):
    """The layer prefix a module name belongs to ("core" for the rest of mbcbf and its package root)."""
    for prefix in OUTER:
        if in_layer(mod, (prefix,)):
            return prefix
    return "core"


# What each layer may import besides itself and the core (arrows: core <- sim <- intention training;
# perception -> core, sim's simulated sensors; ros -> core, perception).  mbcbf.bench: the shared bench helpers.
MAY_IMPORT = {
    "mbcbf.sim": (),
    "mbcbf.perception": ("mbcbf.sim", "mbcbf.bench"),
    "mbcbf.ros": ("mbcbf.perception",),
}


def layer_violations(g, layer):
    """{module of ``layer``: [imports outside the core, the layer itself and MAY_IMPORT[layer]]}."""
    allowed = (layer,) + MAY_IMPORT[layer]
    bad = {m: sorted(i for i in imps if layer_of(i) != "core" and not in_layer(i, allowed))
           for m, imps in g.items() if in_layer(m, (layer,))}
    return {m: i for m, i in bad.items() if i}


def reached(g, start):
    """The mbcbf modules ``start`` loads, directly or through the modules it imports (names resolved to modules)."""
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        for i in g.get(m, ()):
            mod = i if i in g else i.rsplit(".", 1)[0]
            if mod in g and mod not in seen:
                seen.add(mod)
                todo.append(mod)
    return seen


def ros_reaches_sim(g):
    """{ros module: [simulator modules it loads, at any depth]}."""
    bad = {m: sorted(r for r in reached(g, m) if in_layer(r, SIM + ("mbcbf.intention.training",)))
           for m in g if in_layer(m, ROS)}
    return {m: r for m, r in bad.items() if r}


@pytest.mark.parametrize("layer", sorted(MAY_IMPORT))
def test_each_layer_imports_only_what_it_may(layer):
    assert not layer_violations(graph(), layer)


def test_the_ros_edge_loads_no_simulator_module_at_any_depth():
    assert not ros_reaches_sim(graph())


def test_the_layer_checks_see_a_violation():
    """The new rules are not vacuous: a ros module importing the sim (directly or through perception) and a
    perception module importing ros are caught; the real graph has the allowed arrows they skip."""
    fake = {"mbcbf.ros.x": {"mbcbf.sim.episode.Episode"}, "mbcbf.perception.y": {"mbcbf.ros.conversions"},
            "mbcbf.ros.z": {"mbcbf.perception.w"}, "mbcbf.perception.w": {"mbcbf.sim.sensors"},
            "mbcbf.sim.episode": set(), "mbcbf.sim.sensors": set(), "mbcbf.ros.conversions": set()}
    assert layer_violations(fake, "mbcbf.ros") == {"mbcbf.ros.x": ["mbcbf.sim.episode.Episode"]}
    assert layer_violations(fake, "mbcbf.perception") == {"mbcbf.perception.y": ["mbcbf.ros.conversions"]}
    assert ros_reaches_sim(fake) == {"mbcbf.ros.x": ["mbcbf.sim.episode"], "mbcbf.ros.z": ["mbcbf.sim.sensors"]}
    g = graph()
    assert any(in_layer(i, PERCEPTION) for i in g["mbcbf.ros.perception"])
    assert any(in_layer(i, SIM) for i in g["mbcbf.perception.closed_loop"])


def test_the_graph_reader_sees_a_violation():
    """The checker is not vacuous: the Supervisor imports the filter, and a sim module imports the core."""
    g = graph()
    assert "mbcbf.filter" in g["mbcbf.supervisor"]
    assert any(in_layer(i, ("mbcbf.filter", "mbcbf.supervisor", "mbcbf.obstacles")) or i == "mbcbf.BackupFilter"
               for i in g["mbcbf.sim.episode"])
    assert any(in_layer(i, ("mbcbf.intention",)) for i in g["mbcbf.intention.training.pipeline"])

"""The import graph keeps the layers: the core imports no outer layer, and the robot's intention node reaches
no training or simulator module (docs: README, "Layers")."""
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


def test_the_intention_inference_layer_imports_no_training_simulator_or_ros_code():
    bad = {m: sorted(i for i in imps if in_layer(i, ("mbcbf.intention.training", "mbcbf.sim", "mbcbf.ros")))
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


def test_the_graph_reader_sees_a_violation():
    """The checker is not vacuous: the Supervisor imports the filter, and a sim module imports the core."""
    g = graph()
    assert "mbcbf.filter" in g["mbcbf.supervisor"]
    assert any(in_layer(i, ("mbcbf.filter", "mbcbf.supervisor", "mbcbf.obstacles")) or i == "mbcbf.BackupFilter"
               for i in g["mbcbf.sim.episode"])
    assert any(in_layer(i, ("mbcbf.intention",)) for i in g["mbcbf.intention.training.pipeline"])

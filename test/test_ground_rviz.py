"""rviz loads rviz/mbcbf.rviz under Xvfb and draws the markers node's output for a fixed scene.

Saves test-artifacts/ground_rviz.png, checks that rviz and the nodes logged no error and that the marker
colours (flows per controller, obstacles, the tanh(h) dial) are on screen.
"""
import os
import random
import shutil
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ARTIFACT = os.path.join(ROOT, "test-artifacts", "ground_rviz.png")
TOOLS = ("Xvfb", "rviz", "rosmaster", "xwd", "convert")
pytestmark = pytest.mark.skipif(any(shutil.which(t) is None for t in TOOLS), reason=f"needs {TOOLS}")
BENIGN = ("[rospack] Error: no such package media_export", "[librospack]: error while executing command")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def start(cmd, env, log):
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop(proc):
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(5)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def free_display() -> int:
    """A display number without an X lock file (random start: other test runs may be looking too)."""
    start = random.randrange(100, 400)
    for n in range(start, start + 200):
        if not os.path.exists(f"/tmp/.X{n}-lock") and not os.path.exists(f"/tmp/.X11-unix/X{n}"):
            return n
    raise RuntimeError("no free X display number")


def wait_for(predicate, timeout=20.0) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.2)
    return False


def wait_for_subscriber(master, topic, node, timeout=30.0):
    import rosgraph

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            _, subs, _ = rosgraph.Master("/probe", master_uri=master).getSystemState()
            if any(t == topic and any(n.startswith(node) for n in nodes) for t, nodes in subs):
                return True
        except OSError:
            pass
        time.sleep(0.3)
    return False


def color_share(img: np.ndarray, rgb, tol=40) -> float:
    return float(np.mean(np.all(np.abs(img[..., :3].astype(int) - np.array(rgb)) < tol, axis=-1)))


@pytest.fixture(scope="module")
def screenshot(tmp_path_factory):
    logs = tmp_path_factory.mktemp("rviz_logs")
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{free_port()}", ROS_HOME=str(logs),
               QT_X11_NO_MITSHM="1", XDG_RUNTIME_DIR=str(logs))
    procs, names = [], []

    def run(name, cmd):
        procs.append(start(cmd, env, open(logs / f"{name}.log", "w")))
        names.append(name)

    try:
        display = free_display()
        procs.append(subprocess.Popen(["Xvfb", f":{display}", "-screen", "0", "1100x720x24", "-nolisten", "tcp"],
                                      stdout=subprocess.DEVNULL, stderr=open(logs / "xvfb.log", "w"),
                                      start_new_session=True))
        names.append("xvfb")
        env["DISPLAY"] = f":{display}"
        assert wait_for(lambda: os.path.exists(f"/tmp/.X11-unix/X{display}")), "Xvfb did not start"
        run("master", ["rosmaster", "--core", "-p", env["ROS_MASTER_URI"].rsplit(":", 1)[1]])
        time.sleep(1.0)
        run("markers", [sys.executable, os.path.join(ROOT, "nodes", "markers"),
                        "_static_obstacles:=[{x: 0.0, y: -1.5, radius: 0.4}]",
                        "_obstacle_sources:=[/ground_scene_pub]"])  # the scene is the one obstacle source here
        run("scene", [sys.executable, os.path.join(ROOT, "test", "rostest", "ground_scene_pub.py")])
        run("rviz", ["rviz", "-d", os.path.join(ROOT, "rviz", "mbcbf.rviz")])
        assert wait_for_subscriber(env["ROS_MASTER_URI"], "/mbcbf/markers", "/rviz"), "rviz never subscribed"
        time.sleep(5.0)  # let a few MarkerArrays arrive and render
        os.makedirs(os.path.dirname(ARTIFACT), exist_ok=True)
        xwd = subprocess.run(["xwd", "-root", "-silent", "-display", env["DISPLAY"]], capture_output=True,
                             check=True, timeout=20)
        subprocess.run(["convert", "xwd:-", ARTIFACT], input=xwd.stdout, check=True, timeout=20)
        alive = {n: p.poll() is None for n, p in zip(names, procs)}
    finally:
        for proc in reversed(procs):
            stop(proc)
    texts = {n: (logs / f"{n}.log").read_text() for n in names if (logs / f"{n}.log").exists()}
    return ARTIFACT, texts, alive


def test_rviz_and_nodes_ran_without_errors(screenshot):
    _, logs, alive = screenshot
    assert all(alive.values()), alive
    for name in ("rviz", "markers", "scene"):
        bad = [line for line in logs[name].splitlines()
               if ("ERROR" in line.upper() or "Traceback" in line) and not line.startswith(BENIGN)]
        assert not bad, f"{name}: {bad}"


def test_screenshot_shows_the_markers(screenshot):
    from PIL import Image

    path, _, _ = screenshot
    img = np.asarray(Image.open(path).convert("RGB"))
    assert img.shape == (720, 1100, 3)
    view = img[70:690, 370:1080]  # the 3D view, right of the displays panel
    shares = {
        "obstacle core red": color_share(view, (217, 26, 26)),
        "k_b1 flow green (active)": color_share(view, (51, 204, 51)),
        "k_b0 flow orange": color_share(view, (255, 128, 0), tol=60),
        "robot blue": color_share(view, (51, 115, 230)),
        "dial fill": color_share(view, (85, 255, 0), tol=60),
        "wall (LINE_LIST)": color_share(view, (242, 217, 102), tol=30),
    }
    print({k: round(v, 5) for k, v in shares.items()})
    assert all(v > 2e-4 for v in shares.values()), shares

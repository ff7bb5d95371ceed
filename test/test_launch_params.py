"""Every node's namespace as the launch files fill it is accepted by that node's param dataclass (ROS-free:
roslaunch's XML loader builds the parameter set, no master runs).  A key the launch files load that a node does not
know would stop that node at start; this finds it here, for each launch file and its arguments."""
import glob
import os

import pytest

roslaunch_xml = pytest.importorskip("roslaunch.xmlloader")
roslaunch_config = pytest.importorskip("roslaunch.config")

from mbcbf.config import repo_path  # noqa: E402
from mbcbf.ground.haptics import HapticsConfig  # noqa: E402
from mbcbf.ground.keyboard import KeyboardConfig  # noqa: E402
from mbcbf.ground.markers import MarkersConfig  # noqa: E402
from mbcbf.ground.xbox import SECTIONS, label_config, pad_config, teleop_config  # noqa: E402
from mbcbf.ros import params  # noqa: E402
from mbcbf.ros.bridge import BridgeConfig  # noqa: E402
from mbcbf.ros.safety import LoopConfig  # noqa: E402
from mbcbf.ros.sim_robot import SimRobotConfig  # noqa: E402
from mbcbf.sim.scripted_pad import scripted_joy_config  # noqa: E402
from mbcbf.sim.sensors import SimSensorsConfig  # noqa: E402


def _markers(p):
    params.refuse_goal_horizon(p, "markers")
    return params.dataclass_from(MarkersConfig, p)


def _tracker(p):
    rp = pytest.importorskip("mbcbf.ros.perception")
    return params.dataclass_from(rp.TrackerNodeConfig, p, ignore=("segmenter", "scan", "static_map", "tracker"))


# node type -> what the node does with its private namespace (nodes/<type>, __init__)
READERS = {
    "joystick": pad_config,
    "teleop_joy": teleop_config,
    "label_buttons": label_config,
    "haptics": HapticsConfig.from_params,
    "markers": _markers,
    "teleop_keyboard": lambda p: params.dataclass_from(KeyboardConfig, p, ignore=("filter",)),
    "static_obstacles": lambda p: params.dataclass_from(params.StaticObstaclesConfig, p),
    "intention_node": params.intention_node,
    "gvrbot_bridge": lambda p: params.dataclass_from(BridgeConfig, p, ignore=("filter",)),
    "sim_sensors": lambda p: params.dataclass_from(SimSensorsConfig, p),
    "scripted_joy": lambda p: scripted_joy_config(p, foreign=[k for keys in SECTIONS.values() for k in keys]),
    "safety_filter": lambda p: params.dataclass_from(LoopConfig, p, ignore=("filter", "static_obstacles",
                                                                           "input_limits")),
    "sim_robot": lambda p: params.dataclass_from(SimRobotConfig, p),
    "obstacle_tracker": _tracker,
}
LAUNCHES = [
    ("sim.launch", []),
    ("sim.launch", ["headless:=true", "obstacles:=sensed"]),
    ("sim.launch", ["headless:=true", "scene:=building"]),
    ("robot.launch", []),
    ("robot.launch", ["obstacles:=sensed", "intention:=false"]),
    ("ground_station.launch", ["manual_override:=true"]),
] + [(os.path.relpath(t, repo_path("launch")), []) for t in sorted(glob.glob(repo_path("test", "rostest", "*.test")))]


def namespaces(launch, argv):
    """{node name: its private params as rospy.get_param("~") gives them (nested dicts)} for one launch."""
    config = roslaunch_config.ROSLaunchConfig()
    roslaunch_xml.XmlLoader().load(repo_path("launch", launch), config, argv=list(argv), verbose=False)
    out = {}
    for key, param in config.params.items():
        parts = key.strip("/").split("/")
        node = out.setdefault(parts[0], {})
        for part in parts[1:-1]:
            node = node.setdefault(part, {})
        if len(parts) > 1:
            node[parts[-1]] = param.value
    types = {n.name: n.type for n in config.nodes}
    return out, types


@pytest.mark.parametrize("launch,argv", LAUNCHES, ids=[f"{n} {' '.join(a)}" for n, a in LAUNCHES])
def test_every_launched_node_accepts_its_namespace(launch, argv):
    spaces, types = namespaces(launch, argv)
    checked = []
    for name, node_type in types.items():
        if node_type == "rviz" or node_type.endswith(".py"):  # rviz, and the rostests' own helper nodes
            continue
        assert node_type in READERS, f"{launch}: node {name} ({node_type}) has no param reader in this test"
        READERS[node_type](spaces.get(name, {}))
        checked.append(node_type)
    if "teleop_keyboard" in spaces:  # loaded by ground_station.launch for `rosrun mbcbf teleop_keyboard`
        READERS["teleop_keyboard"](spaces["teleop_keyboard"])
    assert checked


def test_a_typo_in_a_launched_namespace_is_found():
    """The check above can fail: the same namespace with one typo'd key is refused, by name."""
    spaces, types = namespaces("sim.launch", ["headless:=true"])
    for name in ("scripted_joy", "markers", "intention_node", "teleop_joy", "label_buttons"):
        with pytest.raises(ValueError, match="pres_time"):
            READERS[types.get(name, name)]({**spaces[name], "pres_time": 0.3})

"""The nodes' typed params (ROS-free): each node reads its private namespace once into a dataclass whose
defaults equal the documented YAML, which rejects a typo'd key and a bad value by name."""
import os
from dataclasses import fields

import pytest

from mbcbf.config import load_yaml, repo_path, yaml_section
from mbcbf.ground.joymap import PadConfig
from mbcbf.ground.keyboard import KeyboardConfig
from mbcbf.ground.labels import LabelConfig
from mbcbf.ground.markers import MarkersConfig
from mbcbf.ground.teleop import TeleopConfig
from mbcbf.ground.xbox import SECTIONS, label_config, pad_config, teleop_config
from mbcbf.ros import params
from mbcbf.ros.bridge import BridgeConfig
from mbcbf.sim.scripted_pad import ScriptedJoyConfig, scripted_joy_config
from mbcbf.sim.sensors import SimSensorsConfig

XBOX = load_yaml(repo_path("config", "xbox.yaml"))
GROUND = repo_path("config", "ground.yaml")


def _as_yaml(value):
    """A dataclass default as YAML writes it (tuples are lists)."""
    return [_as_yaml(v) for v in value] if isinstance(value, tuple) else value


# (dataclass, the YAML mapping that documents it)
DOCUMENTED = [
    (PadConfig, XBOX),
    (LabelConfig, XBOX),
    (MarkersConfig, yaml_section(GROUND, "markers")),
    (KeyboardConfig, yaml_section(GROUND, "teleop_keyboard")),
    (params.StaticObstaclesConfig, yaml_section(repo_path("config", "perception.yaml"), "static_obstacles")),
    (params.IntentionNodeConfig, yaml_section(repo_path("config", "robot.yaml"), "intention_node")),
    (BridgeConfig, load_yaml(repo_path("config", "bridge.yaml"))),
    (SimSensorsConfig, {k: v for k, v in yaml_section(repo_path("config", "perception.yaml"), "sim_sensors").items()
                        if k in ("rate", "scan_rate", "base_frame", "seed")}),  # the scene and rig are the YAML's
    (ScriptedJoyConfig, {k: v for k, v in load_yaml(repo_path("config", "scripted_joy.yaml")).items() if k != "legs"}),
]


@pytest.mark.parametrize("cls,doc", DOCUMENTED, ids=[c.__name__ for c, _ in DOCUMENTED])
def test_defaults_equal_the_documented_yaml(cls, doc):
    default = cls()
    documented = [f.name for f in fields(cls) if f.name in doc]
    assert documented, f"{cls.__name__}: no field documented in its YAML"
    for name in documented:
        assert _as_yaml(getattr(default, name)) == doc[name], f"{cls.__name__}.{name}"


def test_every_pad_default_is_documented_in_xbox_yaml():
    for cls in (PadConfig, LabelConfig):
        assert [f.name for f in fields(cls) if f.name not in XBOX] == [], cls.__name__
    assert TeleopConfig().joy_timeout == XBOX["joy_timeout"]


def test_xbox_yaml_loads_into_each_pad_node():
    pad, teleop, labels = pad_config(XBOX), teleop_config(XBOX), label_config(XBOX)
    assert (pad.deadzone, pad.poll_rate, pad.frame_id) == (XBOX["deadzone"], XBOX["poll_rate"], XBOX["frame_id"])
    assert (teleop.enable_button, teleop.joy_timeout) == (XBOX["enable_button"], XBOX["joy_timeout"])
    assert list(labels.label_buttons) == XBOX["label_buttons"]
    assert label_config({**XBOX, "manual_override": True}).manual_override is True  # ground_station.launch's param


@pytest.mark.parametrize("read", [pad_config, teleop_config, label_config])
def test_a_key_in_no_xbox_section_is_refused_by_name(read):
    with pytest.raises(ValueError, match="deadzon"):
        read({**XBOX, "deadzon": 0.1})


@pytest.mark.parametrize("read,key,value", [
    (pad_config, "deadzone", 1.0), (pad_config, "poll_rate", 0.0), (pad_config, "prefer_gamecontroller", "yes"),
    (pad_config, "autorepeat_rate", -1.0), (teleop_config, "joy_timeout", -0.5), (teleop_config, "joy_timeout", "x"),
    (label_config, "label_buttons", [2, 2, 1]), (label_config, "least_intervention_button", 2),
    (label_config, "manual_override", "true"),
])
def test_a_bad_pad_value_is_refused_by_name(read, key, value):
    with pytest.raises((TypeError, ValueError), match=key if key != "label_buttons" else "distinct"):
        read({**XBOX, key: value})


NODES = [
    ("markers", lambda p: params.dataclass_from(MarkersConfig, p), yaml_section(GROUND, "markers")),
    ("teleop_keyboard", lambda p: params.dataclass_from(KeyboardConfig, p, ignore=("filter",)),
     {**yaml_section(GROUND, "teleop_keyboard"), **load_yaml(repo_path("config", "default.yaml"))}),
    ("static_obstacles", lambda p: params.dataclass_from(params.StaticObstaclesConfig, p),
     {"rate": 5.0, "map": "building", "walls_as_discs": 0.0}),
    ("intention_node", params.intention_node,
     {**load_yaml(params.INTENTION_YAML), **yaml_section(repo_path("config", "robot.yaml"), "intention_node")}),
    ("gvrbot_bridge", lambda p: params.dataclass_from(BridgeConfig, p), load_yaml(repo_path("config", "bridge.yaml"))),
    ("scripted_joy", lambda p: scripted_joy_config(p, foreign=[k for keys in SECTIONS.values() for k in keys]),
     {**load_yaml(repo_path("config", "sim.yaml")), **load_yaml(repo_path("config", "scripted_joy.yaml")), **XBOX}),
    ("sim_sensors", lambda p: params.dataclass_from(SimSensorsConfig, p),
     {**yaml_section(repo_path("config", "perception.yaml"), "sim_sensors"), "map": "building"}),
]


@pytest.mark.parametrize("name,read,namespace", NODES, ids=[n for n, _, _ in NODES])
def test_a_typo_in_a_node_namespace_is_refused_by_name(name, read, namespace):
    read(namespace)  # as the launch files load it
    with pytest.raises(ValueError, match="rat_e"):
        read({**namespace, "rat_e": 1.0})


@pytest.mark.parametrize("read,key,value", [
    (lambda p: params.dataclass_from(MarkersConfig, p), "rate", 0.0),
    (lambda p: params.dataclass_from(MarkersConfig, p), "dial_offset", [1.0]),
    (lambda p: params.dataclass_from(MarkersConfig, p), "n_backups", 2.5),
    (lambda p: params.dataclass_from(KeyboardConfig, p), "key_timeout", -1.0),
    (lambda p: params.dataclass_from(KeyboardConfig, p), "speed_limit", 0.0),
    (lambda p: params.dataclass_from(params.StaticObstaclesConfig, p), "rate", float("inf")),
    (params.intention_node, "on_missing_model", "stop"),
    (params.intention_node, "cmd_timeout", 0.0),
    (lambda p: params.dataclass_from(BridgeConfig, p), "drive_topic", ""),
    (lambda p: params.dataclass_from(SimSensorsConfig, p), "scan_rate", -1.0),
    (lambda p: params.dataclass_from(SimSensorsConfig, p), "cameras", {"name": "cam"}),
    (lambda p: params.dataclass_from(SimSensorsConfig, p), "seed", 0.5),
    (scripted_joy_config, "mode", "pad"),
    (scripted_joy_config, "start_delay", -1.0),
    (scripted_joy_config, "wait_for_filter", "yes"),
    (scripted_joy_config, "driver", 3),
])
def test_a_bad_node_value_is_refused_by_name(read, key, value):
    with pytest.raises((TypeError, ValueError), match=key):
        read({key: value})


def test_sim_sensors_builds_the_yaml_rig():
    """perception.yaml's sim_sensors section: three cameras with the defaults merged in, no laser, two cylinders."""
    c = params.dataclass_from(SimSensorsConfig, yaml_section(repo_path("config", "perception.yaml"), "sim_sensors"))
    cams = c.camera_configs()
    assert [cam.name for cam in cams] == ["cam_front", "cam_left", "cam_right"]
    assert all(cam.width == 160 and cam.hfov == 87.0 for cam in cams) and c.laser_config() is None
    assert len(c.scene) == 2


def test_markers_refuse_the_moved_goal_horizon_before_anything_else():
    with pytest.raises(ValueError, match="filter.unblock.horizon"):
        params.refuse_goal_horizon({"goal_horizon": 1.0}, "markers")


def test_no_node_reads_a_raw_param_with_a_literal_default():
    """rospy.get_param("~key", literal) and p.get("key", literal) repeat a YAML default and ignore typos."""
    import re
    nodes = repo_path("nodes")
    raw = re.compile(r"""get_param\(\s*["']~[a-z_]+["']|\bp\.get\(\s*["'][a-z_]+["']\s*,""")
    typed = ("joystick", "label_buttons", "teleop_joy", "markers", "teleop_keyboard", "static_obstacles",
             "intention_node", "gvrbot_bridge", "haptics", "safety_filter", "obstacle_tracker", "sim_robot",
             "sim_sensors", "scripted_joy")
    hits = []
    for name in typed:
        with open(os.path.join(nodes, name)) as fh:
            hits += [f"nodes/{name}:{n}" for n, line in enumerate(fh, 1) if raw.search(line)]
    assert hits == []

"""mbcbf.perception.sensed_eval: building episodes whose filter sees only the simulated sensors' tracks."""
import dataclasses
import os

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.config import REPO_ROOT
from mbcbf.obstacles import Segment
from mbcbf.perception.sensed_eval import (
    PERCEPTION_YAML,
    SIM_STRIDE,
    SensedView,
    _sensors_section,
    main,
    perception_config,
)
from mbcbf.sim.config import BuildingConfig
from mbcbf.sim.episode import run_episode
from mbcbf.sim.families import family_scenarios
from mbcbf.sim.scenarios import Scenario, Walker
from mbcbf.sim.sensors import SensorRig, SimSensorsConfig, mount_rotation

BUILDING = os.path.join(REPO_ROOT, "config", "scene_building.yaml")
SENSORS = SimSensorsConfig.from_dict(_sensors_section(PERCEPTION_YAML))


def _doorway():
    return family_scenarios("doorway-narrow", 1, 0, 4.0, BuildingConfig(margin=0.05))[0]


def test_the_overlay_sets_the_building_margins_and_keeps_the_rest():
    base = perception_config(PERCEPTION_YAML)
    bld = perception_config(PERCEPTION_YAML, BUILDING)
    assert (base.tracker.robot_buffer, base.scan.segment_margin) == (0.45, 0.45)
    assert (bld.tracker.robot_buffer, bld.scan.segment_margin) == (0.05, 0.05)
    assert bld.tracker.k_sigma == base.tracker.k_sigma
    # the building's camera shapes: a cluster wider than 0.8 m, or not round, is segments (session 10); one body, one
    # disc, and a wall piece too thin for a segment is its chord (session 21); no fit on a flat strip (session 23)
    assert bld.segmenter == dataclasses.replace(base.segmenter, max_radius=0.4, round_discs=True, bearing_step=0.02,
                                                 join_overlap=True, flat_chords=True, min_sagitta=0.005)


def test_the_scene_is_the_true_discs_at_their_physical_size():
    sc = _doorway()
    view = SensedView(sc, 0, perception_config(), SENSORS)
    obstacles = sc.obstacles_at(1.5)
    discs = [o for o in obstacles if isinstance(o, Obstacle)]
    scene = view.scene(obstacles)
    assert len(scene) == len(discs) == len(sc.map.discs)
    for cyl, o, d in zip(scene, discs, sc.map.discs):
        assert (cyl.x, cyl.y, cyl.radius, cyl.height) == (o.x, o.y, d.radius, d.height)
        assert cyl.radius < o.radius  # the obstacle's radius holds the margin, the cylinder's does not
    assert len(view.panels) == sum(isinstance(o, Segment) for o in obstacles)
    with pytest.raises(ValueError, match="discs in the episode"):
        view.scene(discs[:-1] if discs else [Obstacle(1.0, 1.0)])


def test_a_scenario_without_a_map_cannot_be_sensed():
    sc = Scenario(start=(0.0, 0.0, 0.0), obstacles=[Obstacle(3.0, 0.0, radius=0.6)], goal=(6.0, 0.0))
    with pytest.raises(ValueError, match="no map"):
        SensedView(sc, 0, perception_config(), SENSORS)


def test_a_sensed_doorway_episode_sees_the_wall_and_stays_clear():
    """The filter is given only what the cameras saw: the wall ahead shows up (as segments or discs), the
    sensor frames come at the rig's rate, and the body's true clearance stays >= 0."""
    sc = _doorway()
    filt = BackupFilter(FilterConfig())
    seen = []

    class Spy(SensedView):
        def __call__(self, obstacles, t, true_state, pose):
            out = super().__call__(obstacles, t, true_state, pose)
            seen.append((t, len(out)))
            return out

    view = Spy(sc, 0, perception_config(PERCEPTION_YAML, BUILDING), SENSORS, known_map=False)
    ep = run_episode(sc, selector="least-intervention", seed=0, filt=filt, view=view, duration=3.0)
    assert max(n for _, n in seen) >= 1  # the wall (3-5 m ahead) was seen
    assert abs(view.next_frame - (np.floor(3.0 * SENSORS.rate - 1e-6) + 1) / SENSORS.rate) < 1e-6
    assert np.min(ep.h) >= 0.0 and len(ep.t) == 150


def test_with_the_map_the_filter_also_gets_its_walls_and_static_discs_but_not_the_people():
    sc = family_scenarios("room", 1, 0, 4.0, BuildingConfig(margin=0.05))[0]
    people = [o for o in sc.obstacles if isinstance(o, Walker)]
    assert people  # the room has a person walking
    view = SensedView(sc, 0, perception_config(), SENSORS)
    assert view.static == [o for o in sc.obstacles if not isinstance(o, Walker)]
    assert len(view.static) == len(sc.obstacles) - len(people) and any(isinstance(o, Segment) for o in view.static)
    out = view(sc.obstacles_at(0.0), 0.0, np.array(sc.start), np.array(sc.start))
    assert out[:len(view.static)] == view.static
    assert SensedView(sc, 0, perception_config(), SENSORS, known_map=False).static == []


def test_the_command_line_writes_the_tables(tmp_path, capsys):
    assert main(["--families", "doorway-narrow", "--n", "1", "--duration", "1.0", "--overlay",
                 BUILDING, "--out", str(tmp_path), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "doorway-narrow" in out and "least-intervention" in out
    assert any(p.suffix == ".csv" for p in tmp_path.iterdir())
    from mbcbf.sim import run_record
    doc = run_record.read(tmp_path / "run.yaml")  # what it ran with: the overlay's tracker, the sim stride
    assert doc["command"] == "sensed_eval" and doc["run"]["stride"] == SIM_STRIDE
    assert doc["perception"]["tracker"]["robot_buffer"] == 0.05 and doc["perception"]["segmenter"]["stride"] == 2
    assert doc["run"]["families"] == ["doorway-narrow"] and doc["paths"]["overlay"] == BUILDING


def test_one_episode_is_the_eval_s_row_again(tmp_path, capsys):
    """--episode FAMILY/INDEX runs row INDEX of the same --families run (same scenario, episode seed and sensors'
    seed): its metrics equal that row's, and it writes the report with steps.csv."""
    import csv
    import json
    common = ["--duration", "1.5", "--seed", "3", "--overlay", BUILDING, "--no-progress"]
    assert main(["--families", "doorway-narrow", "--n", "2"] + common + ["--out", str(tmp_path / "eval")]) == 0
    with open(tmp_path / "eval" / "episodes.csv") as fh:
        row = [r for r in csv.DictReader(fh) if r["index"] == "1"][0]
    assert main(["--episode", "doorway-narrow/1"] + common + ["--out", str(tmp_path / "one")]) == 0
    capsys.readouterr()
    m = json.loads((tmp_path / "one" / "metrics.json").read_text())
    assert m["seed"] == int(row["seed"]) == 4  # seed + index, as the eval gave it
    for key in ("min_h", "mean_intervention", "blocked_share", "stalled_longest"):
        assert m[key] == pytest.approx(float(row[key]), rel=1e-9, abs=1e-12), key
    assert m["steps"] == int(row["steps"]) == 75
    with open(tmp_path / "one" / "steps.csv") as fh:
        assert len(list(csv.reader(fh))) == 1 + 75
    from mbcbf.sim import run_record
    doc = run_record.read(tmp_path / "one" / "run.yaml")  # what it ran with
    assert doc["command"] == "sensed_eval" and doc["run"]["episode"] == "doorway-narrow/1"
    assert doc["run"]["seed"] == 3 and doc["paths"]["overlay"] == BUILDING


@pytest.mark.parametrize("argv, message", [(["--episode", "doorway-narrow"], "FAMILY/INDEX"),
                                           (["--episode", "doorway-narrow/0", "--selectors", "0,1"], "one selector")])
def test_a_bad_episode_request_says_why(argv, message, capsys, tmp_path):
    assert main(argv + ["--duration", "0.2", "--out", str(tmp_path)]) == 2
    assert message in capsys.readouterr().err


def test_families_or_one_episode_not_both(capsys):
    with pytest.raises(SystemExit) as err:
        main(["--families", "doorway", "--episode", "doorway/0", "--out", "/tmp/never"])
    assert err.value.code == 2 and "--episode" in capsys.readouterr().err


def test_the_stride_is_the_sim_launch_s_for_the_simulated_images():
    """config/perception.yaml's stride (8) is for 640 x 480 images; the simulated cameras render 160 x 120 and
    launch/sim.launch sets 2 (the same 80 columns): sensed_eval measures what the live simulated stack runs."""
    import xml.etree.ElementTree as ET
    launch = ET.parse(os.path.join(REPO_ROOT, "launch", "sim.launch")).getroot()
    (value,) = [p.get("value") for p in launch.iter("param") if p.get("name") == "/obstacle_tracker/segmenter/stride"]
    assert int(value) == SIM_STRIDE == 2
    assert SENSORS.camera_configs()[0].width * 8 // 640 == SIM_STRIDE  # the same columns as the RealSense's 8
    assert perception_config(PERCEPTION_YAML).segmenter.stride == 8
    assert perception_config(PERCEPTION_YAML, BUILDING, SIM_STRIDE).segmenter.stride == SIM_STRIDE


@pytest.mark.parametrize("bad", ["0", "-2", "1.5", "two"])
def test_a_bad_stride_is_refused_by_name(bad, capsys):
    with pytest.raises(SystemExit) as err:
        main(["--families", "doorway-narrow", "--n", "1", "--stride", bad, "--out", "/tmp/never"])
    assert err.value.code == 2 and "--stride" in capsys.readouterr().err


def test_the_view_gives_the_frame_each_camera_s_points_with_its_field_of_view_edge_flags():
    """SensedView.points is the node's cloud path: per camera Perception.prepare_cloud on its organized cloud
    (the same rig seed gives the same clouds), concatenated; in a corridor the side cameras' edge columns see the
    walls, so some points are flagged and the frame gets them (a wall piece cut by the view cannot move)."""
    sc = family_scenarios("corridor", 1, 0, 4.0, BuildingConfig(margin=0.05))[0]
    view = SensedView(sc, 0, perception_config(PERCEPTION_YAML, BUILDING), SENSORS, known_map=False)
    state = np.array(sc.start)
    points, edge = view.points(state, 0.0, view.scene(sc.obstacles_at(0.0)))
    rig = SensorRig(SENSORS.camera_configs(), SENSORS.laser_config(), rng=np.random.default_rng(0))
    parts = [view.perception.prepare_cloud(c, mount_rotation(cfg), (cfg.x, cfg.y, cfg.z))
             for cfg, c in zip(rig.cameras, rig.clouds(state, 0.0, view.scene(sc.obstacles_at(0.0)), view.panels))]
    assert np.array_equal(points, np.concatenate([p for p, _ in parts]))
    assert np.array_equal(edge, np.concatenate([e for _, e in parts])) and edge.any() and not edge.all()

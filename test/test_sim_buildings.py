"""The simulator in buildings: ray casting of walls, scenarios with segments and maps, waypoint drivers and
the building families (mbcbf.sim.buildings)."""
import math

import numpy as np
import pytest

from mbcbf.maps import clearance, load_map
from mbcbf.obstacles import Obstacle, Segment
from mbcbf.sim.buildings import BUILDING_FAMILIES, INTENTIONS
from mbcbf.sim.config import DriverParams, SimConfig
from mbcbf.sim.drivers import make_driver
from mbcbf.sim.episode import run_episode
from mbcbf.sim.families import family_names, family_scenarios
from mbcbf.sim.scenarios import Scenario
from mbcbf.sim.sensors import LaserConfig, Panel, SensorRig, cast, panels_from_map
from mbcbf.sim.world import World, true_h


def test_cast_hits_a_wall_at_the_reference_range():
    wall = Panel(2.0, -1.0, 2.0, 1.0, height=1.0)  # x = 2, |y| <= 1, up to 1 m
    o = np.array([0.0, 0.0, 0.5])
    rng = np.random.default_rng(0)
    d = rng.normal(size=(4000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r = cast(o, d, np.zeros((0, 2)), [], [], ground=False, panels=[wall])
    # reference: the plane x = 2 at s = 2 / d_x, inside the rectangle
    with np.errstate(divide="ignore"):
        s = np.where(d[:, 0] > 0, 2.0 / d[:, 0], np.inf)
    p = o + s[:, None] * d
    ref = np.where((d[:, 0] > 0) & (np.abs(p[:, 1]) <= 1.0) & (p[:, 2] >= 0) & (p[:, 2] <= 1.0), s, np.inf)
    assert np.isfinite(ref).sum() > 20
    np.testing.assert_allclose(r, ref, rtol=1e-12)
    # the nearer of a wall and a cylinder wins
    r2 = cast(o, np.array([[1.0, 0.0, 0.0]]), np.array([[1.0, 0.0]]), [0.2], [1.0], ground=False, panels=[wall])
    assert r2[0] == pytest.approx(0.8)


def test_laser_in_the_building_sees_the_corridor_walls():
    m = load_map("building")
    rig = SensorRig(cameras=[], laser=LaserConfig(beams=360, noise=0.0, dropout=0.0, range_max=20.0))
    ranges = rig.scan([0.0, 0.0, 0.0], 0.0, [], panels_from_map(m))
    a = rig.laser.angles
    left = ranges[np.argmin(np.abs(a - math.pi / 2))]
    back = ranges[np.argmin(np.abs(np.abs(a) - math.pi))]
    assert left == pytest.approx(0.8, abs=1e-9) and back == pytest.approx(1.0, abs=1e-9)
    ahead = ranges[np.argmin(np.abs(a))]
    assert ahead == pytest.approx(16.0, abs=1e-9)  # through the door to the room's far wall


def test_scenario_with_segments_and_a_map():
    sc = Scenario.from_dict({"start": [0, 0, 0], "goal": [5, 0],
                             "obstacles": [{"x1": 0, "y1": 1, "x2": 5, "y2": 1, "margin": 0.45}, {"x": 3, "y": 0}]})
    assert isinstance(sc.obstacles[0], Segment) and isinstance(sc.obstacles[1], Obstacle)
    assert Scenario.from_dict(sc.to_dict()) == sc
    with pytest.raises(ValueError, match="lies inside"):
        Scenario.from_dict({"start": [0, 0.7, 0], "goal": [5, 0],
                            "obstacles": [{"x1": 0, "y1": 1, "x2": 5, "y2": 1, "margin": 0.45}]})
    with pytest.raises(ValueError, match="zero length|length"):
        Scenario.from_dict({"start": [0, 0, 0], "goal": [5, 0], "obstacles": [{"x1": 1, "y1": 1, "x2": 1, "y2": 1}]})
    built = Scenario.from_dict({"start": [0, 0, 0], "goal": [9, 0], "map": "building"})
    assert len(built.obstacles) == len(load_map("building").obstacles())
    with pytest.raises(ValueError, match="inside boxes"):
        Scenario.from_dict({"start": [13.5, 1.6, 0], "goal": [9, 0], "map": "building"})
    with pytest.raises(ValueError, match="no map file"):
        Scenario.from_dict({"start": [0, 0, 0], "goal": [9, 0], "map": "no-such-map"})


def test_waypoint_driver_goes_through_the_door_without_a_filter():
    """The scripted driver alone (no filter) through the building's corridor and door to a point in the room."""
    m = load_map("building")
    sc = Scenario(start=(0.0, 0.0, 0.0), obstacles=m.obstacles(), goal=(12.0, -1.5), map=m)
    drv = make_driver({"intention": "go-to-goal", "waypoints": [[9.2, 0.0], [10.8, 0.0]]},
                      DriverParams(noise_v=0.0, noise_w=0.0), seed=0)
    world, dt, passed = World(sc.start, 0.02), 0.02, []
    for k in range(1500):
        world.step(drv(k * dt, world.state, sc))
        if abs(world.state[0] - 10.0) < 0.05:
            passed.append(world.state[1])
        if math.hypot(world.state[0] - 12.0, world.state[1] + 1.5) < 0.1:
            break
    assert math.hypot(world.state[0] - 12.0, world.state[1] + 1.5) < 0.1
    assert passed and max(abs(y) for y in passed) < 0.1  # through the door's middle, not the wall


def test_pass_point_is_pulled_out_of_the_walls():
    walls = [Segment(-5, 0.8, 15, 0.8, 0.45), Segment(-5, -0.8, 15, -0.8, 0.45)]
    person = Obstacle(5.0, -0.4, radius=0.7)
    sc = Scenario(start=(0.0, 0.0, 0.0), obstacles=walls + [person], goal=(10.0, 0.0))
    drv = make_driver({"intention": "pass-left"}, DriverParams(noise_v=0.0, noise_w=0.0), seed=0)
    target, final = drv._target("pass-left", False, np.array([0.0, 0.0, 0.0]), 0.0, sc)
    assert not final and 5.0 - 1e-9 <= target[0] <= 5.0 + 1e-9
    assert clearance(target, walls) >= 0.05 - 1e-9  # inside the corridor (the plain pass point is at y = 0.65)


def test_building_families_are_seeded_free_at_the_start_and_cover_every_intention():
    assert family_names("buildings") == list(BUILDING_FAMILIES)
    assert set(family_names("all")).isdisjoint(BUILDING_FAMILIES)
    for name in BUILDING_FAMILIES:
        scs = family_scenarios(name, 30, seed=0)
        assert len(scs) == 30 and scs == family_scenarios(name, 30, seed=0)
        for sc in scs:
            assert sc.map is not None and any(isinstance(o, Segment) for o in sc.obstacles)
            assert clearance(sc.start, sc.obstacles) > 0
            sc.map.check_free(sc.start)
        if name != "doorway-narrow":
            kinds = {sc.driver["kind"] for sc in family_scenarios(name, 60, seed=0)}
            assert kinds == set(INTENTIONS), name
    widths = []
    for sc in family_scenarios("corridor", 30, seed=0):
        ys = sorted({o.y1 for o in sc.obstacles if isinstance(o, Segment) and o.y1 == o.y2})
        widths.append(ys[-1] - ys[0])
    assert 1.3 <= min(widths) and max(widths) <= 2.0
    for sc in family_scenarios("doorway-narrow", 5, seed=0):
        xs = [o for o in sc.obstacles if isinstance(o, Segment) and o.x1 == o.x2]
        d = min(o.x1 for o in xs if o.x1 > 1.0)
        ends = sorted(y for o in xs if o.x1 == d for y in (o.y1, o.y2))
        gaps = np.diff(ends)
        assert max(gaps[1::2]) == pytest.approx(0.9)  # the door


def test_episode_records_the_true_h_of_the_walls():
    """A short corridor episode on the discs-only baseline: h is the segments' clearance of the true state."""
    sc = family_scenarios("corridor", 1, seed=0)[0]
    ep = run_episode(sc, selector="least-intervention", seed=0, sim=SimConfig(walls_as_discs=0.3), duration=1.0)
    ref = [true_h(x, sc.obstacles_at(t)) for t, x in zip(ep.t, ep.states)]
    np.testing.assert_allclose(ep.h, ref)
    walls = [o for o in sc.obstacles if isinstance(o, Segment)]
    assert min(clearance(x, walls) for x in ep.states) < 1.0  # the walls were near: h is not only the person's


def test_building_demo_plan_and_people_lie_in_free_space():
    """The demo's plan (config/scripted_joy_building.yaml) and people (config/scene_building.yaml) in the map."""
    import yaml

    from mbcbf.ros import params
    from mbcbf.sim.config import CONFIG_DIR
    from mbcbf.sim.scripted_pad import legs_from

    m = load_map("building")
    with open(CONFIG_DIR / "scripted_joy_building.yaml") as fh:
        legs = legs_from(yaml.safe_load(fh)["legs"])
    with open(CONFIG_DIR / "scene_building.yaml") as fh:
        scene = yaml.safe_load(fh)
    people = params.obstacles(scene["static_obstacles"]["obstacles"])
    assert len(people) == len(scene["sim_sensors"]["scene"]) == 2
    for leg in legs:
        assert leg.waypoints or leg.goal
        for p in list(leg.waypoints) + [leg.goal]:
            m.check_free(p, f"leg point {p}")
            assert clearance(p, people) > 0, p
    with pytest.raises(ValueError, match="unknown keys"):
        legs_from([{"intention": "go-to-goal", "goal": [1, 0], "duration": 1.0, "via": []}])
    with pytest.raises(ValueError, match="waypoints"):
        legs_from([{"intention": "go-to-goal", "goal": [1, 0], "duration": 1.0, "waypoints": [[1.0, "nan"]]}])


def test_cameras_skip_only_walls_beyond_their_range():
    """The rig casts only the panels within range_max; the cloud equals a cast against every panel."""
    from mbcbf.sim.sensors import CameraConfig, camera_rays, cylinders_from_map, mount_rotation

    m = load_map("building")
    cam = CameraConfig(width=40, height=30, noise=0.0, noise_quadratic=0.0, dropout=0.0)
    rig = SensorRig(cameras=[cam])
    state = [8.5, 0.2, 0.3]
    cloud = rig.clouds(state, 0.0, cylinders_from_map(m), panels_from_map(m))[0]
    R, o = rig._pose(state, cam)
    rays = camera_rays(cam).reshape(-1, 3)
    c = cylinders_from_map(m)
    r = cast(o, rays @ R.T, np.array([[d.x, d.y] for d in c]), [d.radius for d in c], [d.height for d in c],
             panels=panels_from_map(m))
    r = np.where((r >= cam.range_min) & (r <= cam.range_max), r, np.nan)
    np.testing.assert_allclose(np.linalg.norm(cloud.reshape(-1, 3), axis=1), r, rtol=1e-12)
    assert np.isfinite(r).mean() > 0.5 and mount_rotation(cam).shape == (3, 3)


def test_building_margin_comes_from_the_given_config():
    from mbcbf.sim.config import BuildingConfig

    for name in BUILDING_FAMILIES:
        default = family_scenarios(name, 2, seed=1)
        small = family_scenarios(name, 2, seed=1, buildings=BuildingConfig(margin=0.05))
        for a, b in zip(default, small):
            assert {o.margin for o in a.obstacles if isinstance(o, Segment)} == {0.45}
            assert {o.margin for o in b.obstacles if isinstance(o, Segment)} == {0.05}
            assert a.start == b.start and a.driver == b.driver  # the same scene and driver


def test_corridor_person_leaves_room_to_pass():
    from mbcbf.sim.buildings import PASS_WIDTH

    for sc in family_scenarios("corridor", 30, seed=0):
        walls = sorted({o.y1 for o in sc.obstacles if isinstance(o, Segment) and o.y1 == o.y2})
        p = next(o for o in sc.obstacles if isinstance(o, Obstacle) and o.vx < 0)
        r = p.radius - 0.45  # the physical radius
        free = max(walls[-1] - (p.y + r), (p.y - r) - walls[0])
        assert free >= PASS_WIDTH - 1e-9 and 0.02 - 1e-9 <= min(walls[-1] - p.y - r, p.y - r - walls[0])


def test_stop_near_drivers_in_buildings_have_a_stop_point_in_free_space():
    """The eval's driver metrics ask every stop-near driver where it means to stop (a Segment has no centre:
    the building families once crashed there). The point lies in front of a disc, outside every wall."""
    from mbcbf.sim.driver_metrics import driver_stop_point

    seen = 0
    for name in BUILDING_FAMILIES:
        for sc in family_scenarios(name, 40, seed=0):
            if sc.driver["kind"] != "stop-near":
                continue
            drv = make_driver(sc.driver)
            p = drv.stop_point(sc)
            if p is None:
                continue
            seen += 1
            assert np.all(np.isfinite(p))
            assert clearance(p, [o for o in sc.obstacles if isinstance(o, Segment)]) > 0, (name, p)
            ep = run_episode(sc, duration=0.2)
            assert driver_stop_point(ep, drv) is not None
    assert seen >= len(BUILDING_FAMILIES) - 1  # doorway-narrow drives go-to-goal only


def test_true_h_is_the_clearance_of_the_robots_body():
    """With the GVR-Bot's footprint in the filter, the episode's true h is the body's clearance (brute force over
    its circles, mbcbf.maps.clearance of each centre minus the circle's radius), not the centre's."""
    from mbcbf import FilterConfig
    from mbcbf.footprint import GVR_BOT

    sc = family_scenarios("corridor", 1, seed=0)[0]
    ep = run_episode(sc, selector="least-intervention", seed=0, duration=1.0,
                     filter_config=FilterConfig(footprint=GVR_BOT))
    assert ep.footprint == GVR_BOT
    for t, x, h in zip(ep.t, ep.states, ep.h):
        body = min(clearance(c, sc.obstacles_at(t)) - r for c, r in zip(GVR_BOT.centres(x), GVR_BOT.radii))
        assert h == pytest.approx(body, abs=1e-9)
        assert h < clearance(x, sc.obstacles_at(t)) - 0.25  # the body reaches 0.3 m beyond the centre
    assert true_h(ep.final_state, sc.obstacles_at(0.0), 0.0, GVR_BOT) < true_h(ep.final_state, sc.obstacles_at(0.0))


def test_people_stop_at_walls_instead_of_walking_through_them():
    """Every walking person of every building family (the room has a standing one too) stands once their body
    reaches a wall or box edge (a Walker), so no scripted person walks through a wall into a robot that waits in
    a dead end."""
    from mbcbf.maps import segment_distance
    from mbcbf.sim.config import load_buildings
    from mbcbf.sim.scenarios import Walker

    margin = load_buildings().margin
    stopped = 0
    for name in BUILDING_FAMILIES:
        for sc in family_scenarios(name, 30, seed=0):
            walls = [o for o in sc.obstacles if isinstance(o, Segment)]
            people = [o for o in sc.obstacles if isinstance(o, Walker)]
            for o in people:
                stopped += math.isfinite(o.until)
                for t in np.arange(0.0, sc.duration, 0.1):
                    p = o.at(t)
                    body = o.radius - margin  # the person's own radius
                    assert min(segment_distance((p.x, p.y), w) for w in walls) > body, (name, t, o)
    assert stopped > 0  # the corridor's person reaches the dead end within 25 s in some scenes


def test_people_stop_at_furniture_instead_of_walking_through_it():
    """A walking person stands once their body reaches a standing disc's (a stool, a table leg, a person who
    stands) or the room's table top, whose legs alone are in the map: before 2026-12-24 room walkers crossed the
    table between its legs and stood in the lane the driver takes round it (room 18, seed 1)."""
    from mbcbf.sim.config import load_buildings
    from mbcbf.sim.scenarios import Walker

    margin = load_buildings().margin
    stopped = 0
    for name in ("room", "lab"):
        for seed in (0, 1):
            for sc in family_scenarios(name, 30, seed=seed):
                walkers = [o for o in sc.obstacles if isinstance(o, Walker) and (o.vx or o.vy)]
                standing = [d for d in sc.map.discs if d.vx == 0.0 and d.vy == 0.0]
                legs = [d for d in standing if d.source.startswith("table leg")]
                for o in walkers:
                    body = o.radius - margin
                    stopped += math.isfinite(o.until) and o.until < sc.duration
                    for t in np.arange(0.0, sc.duration, 0.05):
                        p = o.at(t)
                        for d in standing:
                            assert math.hypot(p.x - d.x, p.y - d.y) > body + d.radius, (name, seed, t, d.source)
                        if legs:  # the table top: the legs' bounding box
                            xs, ys = [d.x for d in legs], [d.y for d in legs]
                            dx = max(min(xs) - p.x, 0.0, p.x - max(xs))
                            dy = max(min(ys) - p.y, 0.0, p.y - max(ys))
                            assert math.hypot(dx, dy) > body, (name, seed, t, "table top")
    assert stopped > 20  # many people stop at furniture or a wall within the run: the check above is exercised


def test_walker_moves_then_stands_and_round_trips_through_yaml():
    from mbcbf.sim.scenarios import Walker

    w = Walker(4.0, 0.0, -0.5, 0.0, 0.6, until=2.0)
    assert (w.at(1.0).x, w.at(1.0).vx) == (3.5, -0.5)
    assert (w.at(3.0).x, w.at(3.0).vx, w.at(3.0).vy) == (3.0, 0.0, 0.0)
    assert type(w.at(3.0)) is Obstacle  # what the filter sees is a plain disc
    sc = Scenario(start=(0.0, 0.0, 0.0), obstacles=[w, Obstacle(6.0, 2.0)], goal=(8.0, 0.0))
    back = Scenario.from_dict(sc.to_dict())
    assert back.obstacles == sc.obstacles and isinstance(back.obstacles[0], Walker)
    assert "until" not in Walker(1.0, 1.0).to_dict()  # never stops: written as a plain disc
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="until"):
            Walker(4.0, 0.0, until=bad)

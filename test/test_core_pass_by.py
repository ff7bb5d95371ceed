"""``filter.pass_by`` (mbcbf.flow.pass_rate): a moving disc's rows let h fall at up to the rate of a person walking
past a standing robot at zero clearance, where that exceeds alpha h.

- each row's b against the formula worked out here from the geometry (point robot and the GVR-Bot's circles),
  static obstacles' rows, G and the terminal row untouched (pass_by = 0's rows are held to the stored outputs of
  the filter before it by test_core_filter_outputs);
- the property it exists for: a robot standing beside a person's lane (k_b3's flow, u = 0) meets every row along
  the whole pass when the person passes at clearance >= 0, and not with alpha h alone; a person whose lane runs
  into the robot still makes a row infeasible at u = 0 (the rate bound admits no collision);
- the rows still ask for the time derivative of h (finite differences), and the config's checks;
- closed loop: corridor 16 of seed 1 (the building profile), reached with it and not without, h >= 0."""
import math

import numpy as np
import pytest

from mbcbf import FilterConfig
from mbcbf.backups.stop import flow_b3, rows_b3
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.flow import circle_rows, pass_rate
from mbcbf.footprint import GVR_BOT, kernel_params
from mbcbf.obstacles import Obstacle, Segment, as_packed, circle, circle_h, n_circles
from mbcbf.plant import unicycle

GVR = kernel_params(1.0, 1.5, 0.1, GVR_BOT)
POINT = kernel_params(1.0, 1.5, 0.1)
R_PERSON = 0.3  # a person's radius with the 5 cm margin [m]
SPEED = 0.8  # the corridor family's fastest walker [m/s]


def _walker(x, y, speed=SPEED):
    return Obstacle(x, y, vx=-speed, vy=0.0, radius=R_PERSON)


def _stop_rows(x, obs, params, pass_by, alpha=1.0):
    """k_b3's flow rows (the robot stands: phi = x, S = I) and its circle rows at x."""
    phi, sens = flow_b3(x, obs, params, 3.0, 60)
    G, b, hs, _ = rows_b3(x, phi, sens, obs, params, alpha, 1.0, pass_by)
    xdot, Gx = np.zeros(3), np.zeros((3, 2))
    unicycle(x, np.zeros(2), xdot, np.zeros((3, 3)), Gx)
    Gc, bc = circle_rows(xdot, Gx, phi[0], sens[0], obs, params, alpha, 0.05, pass_by)
    return G, b, hs, Gc, bc


def _expected_rate(x, ob, t, params, k):
    """(h, the pass rate) of circle k against disc ``ob`` at time t, worked out from the geometry: |v| sqrt(h (h +
    2R)) / dist while the disc walks toward circle k and past every circle at a lateral offset >= R; else 0."""
    speed = math.hypot(ob.vx, ob.vy)
    cx, cy = ob.x + ob.vx * t, ob.y + ob.vy * t

    def rel(kk):
        d, r = circle(params, kk)
        return x[0] + d * math.cos(x[2]) - cx, x[1] + d * math.sin(x[2]) - cy, ob.radius + r

    def coming(kk):
        rx, ry, _ = rel(kk)
        return rx * ob.vx + ry * ob.vy > 0

    def hits(kk):
        rx, ry, big_r = rel(kk)
        return coming(kk) and abs(rx * ob.vy - ry * ob.vx) / speed < big_r

    rx, ry, big_r = rel(k)
    dist = math.hypot(rx, ry)
    h = dist - big_r
    if h <= 0 or not coming(k) or any(hits(kk) for kk in range(n_circles(params))):
        return h, 0.0
    return h, speed * math.sqrt(h * (h + 2.0 * big_r)) / dist


@pytest.mark.parametrize("params", [POINT, GVR], ids=["point", "gvr"])
def test_each_rows_b_is_the_paper_s_less_the_pass_rate_beyond_alpha_h(params):
    """b(pass_by) = b(0) - max(0, pass_by |v| sqrt(h (h + 2R)) / dist - alpha h) for the walker's rows, with the
    nearest circle's h and distance worked out here; the wall's rows are identical, and so is every G."""
    x = np.array([0.0, 0.0, 0.2])
    ob = _walker(3.0, -0.75)
    obs = as_packed([Segment(-2.0, 1.0, 6.0, 1.0, margin=0.05), ob])
    G0, b0, hs, _, _ = _stop_rows(x, obs, params, 0.0)
    for pass_by in (1.0, 0.5):
        G1, b1, hs1, _, _ = _stop_rows(x, obs, params, pass_by)
        np.testing.assert_array_equal(G1, G0)
        np.testing.assert_array_equal(hs1, hs)
        n_pts = 61
        for i in range(n_pts):
            assert b1[2 * i] == b0[2 * i]  # the wall
            t = 3.0 * i / 60
            n_k = n_circles(params)
            h, rate = min(_expected_rate(x, ob, t, params, k) for k in range(n_k))
            assert h == pytest.approx(hs[2 * i + 1], abs=1e-12)
            want = max(0.0, pass_by * rate - 1.0 * h)
            assert b0[2 * i + 1] - b1[2 * i + 1] == pytest.approx(want, rel=1e-9, abs=1e-12)
        assert b1[-1] == b0[-1]  # the terminal row


def test_no_relief_in_the_person_s_lane_walking_away_static_or_off():
    """pass_rate for the robot at the origin heading +x: the zero-clearance pass's rate for a person walking past
    (scaled by pass_by), 0 for one walking into it, walking away, standing, with pass_by 0 or inside the margin;
    with the GVR-Bot's circles 0 once the robot turns so that its front circle stands in the person's lane."""
    X, params = np.array([0.0, 0.0, 0.0, 0.0]), POINT

    def rate(ob, pass_by=1.0, h=None):
        obs = as_packed([ob])
        dist = math.hypot(ob.x, ob.y)
        return pass_rate(pass_by, 0.0, X, 1.0, 0.0, obs, params, 0, 0, dist - ob.radius if h is None else h, dist)

    beside = _walker(2.0, -0.35)  # lateral 0.35 >= R = 0.3: a pass
    dist = math.hypot(2.0, 0.35)
    h = dist - 0.3
    assert rate(beside) == pytest.approx(SPEED * math.sqrt(h * (h + 0.6)) / dist, rel=1e-12)
    assert rate(beside, pass_by=0.5) == pytest.approx(0.5 * rate(beside), rel=1e-12)
    assert rate(_walker(2.0, -0.25)) == 0.0  # lateral 0.25 < R: it would walk into the robot
    assert rate(_walker(-2.0, -0.35)) == 0.0  # behind the robot, walking on away from it
    assert rate(Obstacle(2.0, -0.35, radius=0.3)) == 0.0  # standing
    assert rate(beside, pass_by=0.0) == 0.0
    assert rate(beside, h=-0.01) == 0.0  # inside the margin: alpha |h| pulls back as before
    gvr = np.array([0.0, 0.0, 0.0, 0.0])
    wide = _walker(2.0, -0.62)  # past every GVR circle (lateral 0.62 >= 0.5993)
    front = circle(GVR, 2)[0]
    dist = math.hypot(2.0 - front, 0.62)
    assert pass_rate(1.0, 0.0, gvr, 1.0, 0.0, as_packed([wide]), GVR, 0, 2, dist - 0.5993, dist) > 0.0
    turned = np.array([0.0, 0.0, -0.3, 0.0])  # turned right: the front circle swings into the lane
    assert pass_rate(1.0, 0.0, turned, math.cos(-0.3), math.sin(-0.3), as_packed([wide]), GVR, 0, 2, dist - 0.5993,
                     dist) == 0.0


@pytest.mark.parametrize("walk", [2.0, 4.0])
def test_the_heading_margin_asks_a_far_person_to_pass_wider(walk):
    """pass_heading = 0.1 rad: a person ``walk`` metres up their line from the point robot (R = 0.3 m) counts as
    passing only at a lateral offset >= 0.3 + 0.1 walk (a walk 0.1 rad off the predicted one still passes); at a
    later flow sample (X[3] = s) the walk is still measured from where the person is at s = 0."""

    def rate(lateral, heading, s=0.0):
        ob = _walker(walk, -lateral)
        obs = as_packed([ob])
        at = np.array([0.0, 0.0, 0.0, s])
        dist = math.hypot(walk - SPEED * s, lateral)
        return pass_rate(1.0, heading, at, 1.0, 0.0, obs, POINT, 0, 0, dist - 0.3, dist)

    need = 0.3 + 0.1 * walk
    assert rate(need - 0.01, 0.0) > 0.0
    assert rate(need - 0.01, 0.1) == 0.0
    assert rate(need + 0.01, 0.1) > 0.0
    assert rate(need - 0.01, 0.1, s=0.5 * walk / SPEED) == 0.0  # half-way along the flow: the same walk counts


def test_the_filter_passes_its_heading_margin_to_the_holders_rows_only():
    """BackupFilter.diagnose: the stop's rows (a holder) get the relief with pass_heading 0 and lose it at 0.1 for a
    person 3 m up a lane 0.45 m off the point robot (0.45 < 0.3 + 0.1 x 3, the walk counted from where they are at
    s = 0 at every sample); turn_away's rows never get it."""
    from mbcbf.filter import BackupFilter

    x = np.array([0.0, 0.0, 0.0])
    obs = as_packed([_walker(3.0, -0.45)])
    b = {}
    for heading in (0.0, 0.1):
        filt = BackupFilter(FilterConfig(backups=["turn_away", "straight_away", "turn_toward_reverse", "stop"],
                                         pass_by=1.0, pass_heading=heading))
        b[heading] = [filt.diagnose(x, obs, i).b for i in (0, 3)]
    off = BackupFilter(FilterConfig(backups=["turn_away", "straight_away", "turn_toward_reverse", "stop"]))
    b_off = [off.diagnose(x, obs, i).b for i in (0, 3)]
    np.testing.assert_array_equal(b[0.0][0], b_off[0])  # turn_away: never relieved
    np.testing.assert_array_equal(b[0.1][0], b_off[0])
    assert np.all(b[0.0][1] <= b_off[1]) and np.any(b[0.0][1] < b_off[1] - 1e-3)  # the stop's rows relieved
    np.testing.assert_array_equal(b[0.1][1], b_off[1])  # its walk, 3 m at every sample: the margin says no


def test_config_checks_pass_heading():
    assert FilterConfig().pass_heading == 0.0
    assert FilterConfig(pass_heading=0.1).pass_heading == 0.1
    for bad, err in ((-0.1, ValueError), (float("nan"), ValueError), ("0.1", TypeError)):
        with pytest.raises(err, match="pass_heading"):
            FilterConfig(pass_heading=bad)


def _pass(y_lane, pass_by, params=GVR, speed=SPEED):
    """max over the walk of the largest b of the standing robot's rows (flow and circle rows): <= 0 iff u = 0
    meets every row at every step of the walk; the walker's lane at y = ``y_lane``, from x = 6 to x = -6."""
    x = np.array([0.0, 0.0, 0.0])
    worst = -np.inf
    for t in np.arange(0.0, 12.0 / speed, 0.02):
        obs = as_packed([_walker(6.0 - speed * t, y_lane, speed)])
        _, b, _, _, bc = _stop_rows(x, obs, params, pass_by)
        worst = max(worst, b[:-1].max(), bc.max() if bc.size else -np.inf)
    return worst


@pytest.mark.parametrize("params", [POINT, GVR], ids=["point", "gvr"])
@pytest.mark.parametrize("clearance", [0.0005, 0.02, 0.1])
def test_standing_beside_a_person_s_lane_meets_every_row_as_they_pass(params, clearance):
    """A person passing the standing robot at clearance >= 0 (lateral offset = their radius + the robot's circle
    radius + clearance): with pass_by = 1 every row holds at u = 0 all the way past; with alpha h alone some row
    asks the robot to move (b > 0) -- the corridor's reversing."""
    r = circle(params, 0)[1]
    y_lane = -(R_PERSON + r + clearance)
    assert _pass(y_lane, 1.0, params) <= 1e-9
    assert _pass(y_lane, 0.0, params) > 0.05


@pytest.mark.parametrize("overlap", [0.02, 0.2])
def test_a_person_walking_into_the_robot_still_needs_it_to_move(overlap):
    """A lane that runs into the standing robot (clearance < 0 at the pass): some row stays infeasible at u = 0,
    with pass_by = 1 and with 2: the rate bound admits passes, not collisions."""
    y_lane = -(R_PERSON + circle(GVR, 0)[1] - overlap)
    for pass_by in (1.0, 2.0):
        assert _pass(y_lane, pass_by) > 0.0


@pytest.mark.parametrize("pass_by", [0.0, 1.0])
def test_rows_still_read_the_time_derivative_of_h(pass_by):
    """G u - b = dh/dt + alpha_j(h) along k_b3's flow against a walker (central differences in t), where
    alpha_j(h) = max(alpha h, pass_rate) -- the rows are the CBF condition with that class-K function."""
    x = np.array([0.1, 0.05, 0.3])
    ob = _walker(2.0, -0.7)
    obs = as_packed([ob])
    G, b, hs, _, _ = _stop_rows(x, obs, GVR, pass_by)
    u = np.array([0.4, -0.6])

    def hs_at(dt):
        moved = as_packed([Obstacle(ob.x + ob.vx * dt, ob.y, ob.vx, ob.vy, ob.radius)])
        xs = x + dt * np.array([math.cos(x[2]) * u[0], math.sin(x[2]) * u[0], u[1]])
        return _stop_rows(xs, moved, GVR, pass_by)[2]

    dt = 1e-6
    hdot = (hs_at(dt) - hs_at(-dt)) / (2 * dt)
    alpha_h = hs.copy()
    for i in range(61):
        t = 3.0 * i / 60
        X = np.array([x[0], x[1], x[2], t])
        c, s = math.cos(x[2]), math.sin(x[2])
        k = int(np.argmin([circle_h(X, c, s, obs, GVR, 0, kk)[0] for kk in range(3)]))
        h, rate = _expected_rate(x, ob, t, GVR, k)
        alpha_h[i] = max(h, pass_by * rate)
    np.testing.assert_allclose((G @ u - b)[:-1], hdot[:-1] + alpha_h[:-1], atol=1e-5, rtol=1e-6)


def test_config_checks_pass_by():
    assert FilterConfig().pass_by == 0.0
    assert FilterConfig(pass_by=1.0).pass_by == 1.0
    with pytest.raises(ValueError, match="pass_by"):
        FilterConfig(pass_by=-0.5)
    with pytest.raises(ValueError, match="pass_by"):
        FilterConfig(pass_by=float("nan"))
    with pytest.raises(TypeError, match="pass_by"):
        FilterConfig(pass_by="1")


def test_off_in_default_yaml_and_in_the_building_profile():
    """Off in config/default.yaml (the open field, where the intention model's data were simulated) and, until it
    holds with sensed obstacles, in the building profile too (config/scene_building.yaml says why)."""

    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).pass_by == 0.0
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).pass_heading == 0.0
    profile = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))
    assert profile.pass_by == 0.0 and profile.pass_heading == 0.0


@pytest.fixture(scope="module")
def corridor_16():
    """Corridor 16 of seed 1 (`mbcbf eval --families corridor --seed 1 --overlay config/scene_building.yaml`): a
    steer-late driver heads down the corridor while a person walks at the robot at 0.78 m/s along the wall; the
    building profile (where pass_by is off), least intervention, with pass_by 1 and off."""
    from dataclasses import replace

    from mbcbf.sim.config import SIM_YAML, load_buildings, load_sim_yaml
    from mbcbf.sim.episode import run_episode
    from mbcbf.sim.families import family_episode
    from mbcbf.sim.settings import filter_config_of

    overlay = repo_path("config", "scene_building.yaml")
    sim, drivers, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("corridor/16", 1, 25.0, load_buildings(SIM_YAML, overlay))
    config = filter_config_of(None, overlay)
    assert config.pass_by == 0.0
    return {p: run_episode(scenario, selector="least-intervention", seed=seed, sim=sim, driver_params=drivers,
                           filter_config=replace(config, pass_by=p)) for p in (0.0, 1.0)}


def _reversing_against_the_driver(ep):
    """Seconds the robot reverses (v < -0.02 m/s) while the driver asks to go forward (v_des > 0.1 m/s)."""
    return float(np.sum((ep.u[:, 0] < -0.02) & (ep.u_des[:, 0] > 0.1))) * float(ep.t[1] - ep.t[0])


def test_corridor_closed_loop_the_robot_lets_the_person_pass_instead_of_backing_away(corridor_16):
    """Without pass_by the filter backed the robot down the corridor ahead of the person for 8.4 s while the driver
    pushed forward, and the goal was not reached in 25 s; with it the robot reverses 1.9 s, lets the person pass and
    reaches the goal, blocked 2.7 % of the run instead of 13.7 %; true h >= 0 both ways.  Since the QP polish takes
    distinct rows and the profile's assist needs progress (session 21) the run without pass_by reverses 2.7 s and
    reaches the goal too, blocked 21 % of the run against pass_by's 5 %."""
    off, on = corridor_16[0.0], corridor_16[1.0]
    assert on.reached_goal
    assert _reversing_against_the_driver(on) < min(3.0, _reversing_against_the_driver(off))  # 1.8 s, 2.7 s
    assert on.metrics()["blocked_share"] < 0.5 * off.metrics()["blocked_share"]
    assert on.min_h >= 0.0 and off.min_h >= 0.0

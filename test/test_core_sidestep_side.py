"""k_b4 sidestep's side: it steps to the side of an approaching person's line that has room for the robot
(mbcbf.backups.sidestep.free_side), not to the side of whichever footprint circle is nearest that line.

Issue 18's corridor episode 4 (GVR footprint, a 1.94 m corridor, a person walking along the right wall): the
robot, reversing ahead of the person in their lane, turned out of it; its front circle crossed the person's line,
the minimising circle of h_3 flipped sides, k_b4's direction g flipped with it, and its flow stalled in the lane
(C_E^4 lost, then h < 0 in the dead end).  The states below are that episode's."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.backups.sidestep import far_clearance, flow_b4, free_side, room
from mbcbf.backups.stop import h3_min, set_b3
from mbcbf.config import SidestepConfig
from mbcbf.footprint import GVR_BOT, kernel_params
from mbcbf.obstacles import Segment, pack

PARAMS = kernel_params(1.0, 1.5, 0.1, GVR_BOT)
AWAY = kernel_params(1.0, 1.5, 0.1, GVR_BOT, SidestepConfig(direction="away").kernel_values())
BACKUPS = ["turn_away", "straight_away", "turn_toward_reverse", "stop", "sidestep"]


def _corridor(half=0.97, person_y=-0.564, person_x=-0.547, v=-0.565, radius=0.346, sign=1.0):
    """Episode 4's corridor at t = 14.96 s (sign = -1: mirrored in y); the person last."""
    walls = [Segment(11.0, sign * half, -4.0, sign * half, 0.05), Segment(-4.0, sign * half, -4.0, -sign * half, 0.05),
             Segment(-4.0, -sign * half, 11.0, -sign * half, 0.05)]
    return walls + [Obstacle(person_x, sign * person_y, v, 0.0, radius)]


def _brute_room(o, d, obstacles, step=1e-4, limit=5.0):
    """The first l along o + l d where a point is within an obstacle's margin (discs: centre distance <= radius;
    segments: distance to the segment <= margin), by marching."""
    for lam in np.arange(0.0, limit, step):
        p = np.asarray(o) + lam * np.asarray(d)
        for ob in obstacles:
            if isinstance(ob, Segment):
                a, b = np.array([ob.x1, ob.y1]), np.array([ob.x2, ob.y2])
                t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
                if np.linalg.norm(p - (a + t * (b - a))) <= ob.margin:
                    return lam
            elif np.hypot(*(p - [ob.x, ob.y])) <= ob.radius:
                return lam
    return math.inf


def test_room_matches_a_brute_force_march_along_the_ray(rng):
    checked = 0
    for _ in range(40):
        walls = [Segment(-5.0, rng.uniform(0.5, 1.2), 8.0, rng.uniform(0.5, 1.2), 0.05),
                 Segment(-5.0, -rng.uniform(0.5, 1.2), 8.0, -rng.uniform(0.5, 1.2), 0.05)]
        leg = Obstacle(rng.uniform(-1.0, 1.0), rng.uniform(-0.4, 0.4), 0.0, 0.0, rng.uniform(0.05, 0.2))
        o = np.array([rng.uniform(-1.0, 1.0), rng.uniform(-0.3, 0.3)])
        a = rng.uniform(0.0, 2.0 * math.pi)
        d = np.array([math.cos(a), math.sin(a)])
        obstacles = walls + [leg]
        if min(_brute_room(o, d, [w], limit=0.01) for w in obstacles) == 0.0:
            continue  # o itself within a margin
        got = room(o[0], o[1], d[0], d[1], pack(obstacles), -1)
        want = _brute_room(o, d, obstacles, limit=4.0)
        if math.isinf(want):
            assert got > 3.99 or math.isinf(got)
        else:
            assert got == pytest.approx(want, abs=2e-3), (o, a)
        checked += 1
    assert checked >= 30


def test_moving_discs_and_the_person_itself_are_not_room():
    walk = pack([Obstacle(0.0, 1.0, 0.5, 0.0, 0.3)])
    assert math.isinf(room(0.0, 0.0, 0.0, 1.0, walk, -1))  # a moving disc: not static structure
    still = pack([Obstacle(0.0, 1.0, 0.0, 0.0, 0.3)])
    assert room(0.0, 0.0, 0.0, 1.0, still, -1) == pytest.approx(0.7)
    assert math.isinf(room(0.0, 0.0, 0.0, 1.0, still, 0))  # skipped


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_side_with_room_wins_over_the_side_of_the_robot(sign):
    """The person keeps 0.05 m to the right wall: the free side is the left one (mirrored: the right one),
    wherever the robot's centre is -- also on the wall side of the person's line."""
    obs = pack(_corridor(sign=sign))
    for y in (-0.47, -0.60, -0.75):
        X = np.array([-1.54, sign * y, 0.05, 0.0])
        assert free_side(X, obs, PARAMS, 3) == sign * -1.0  # the person walks -x: left normal (0, -1)


def test_in_the_open_it_is_the_robots_side():
    obs = pack([Obstacle(4.0, 0.0, -0.5, 0.0, 0.3)])
    assert free_side(np.array([0.0, 0.1, 0.0, 0.0]), obs, PARAMS, 0) == -1.0  # left normal (0, -1): y > 0 is -1
    assert free_side(np.array([0.0, -0.1, 0.0, 0.0]), obs, PARAMS, 0) == 1.0


def test_episode_4_state_steps_out_to_the_free_lane_and_is_in_its_ce():
    """At the state where the old rule lost C_E^4 (flow min h -0.52), k_b4 now crosses to the free lane without
    stepping back toward the person's line, never closer than 0 to anything, and ends where standing is safe --
    at k_b4's default speed v_s = v_max: at 0.5 v_max (the default before session 9) it backs
    along the diagonal at 0.43 m/s and this person (0.565 m/s) catches its front end (min h -0.05).  The state is
    "away"'s (backing along the diagonal, 0.55 m ahead of the person): "ahead" never lets the robot get there."""
    obstacles = _corridor()
    obs = pack(obstacles)
    params = kernel_params(1.0, 1.5, 0.1, GVR_BOT, SidestepConfig(speed=1.0, direction="away").kernel_values())
    x0 = np.array([-1.5424, -0.4728, 0.0467])
    _, _, _, _, _, _, _, j, approaching = h3_min(np.r_[x0, 0.0], obs, PARAMS)
    assert approaching and j == 3
    phi, _ = flow_b4(x0, obs, params, 3.0, 60)
    assert np.all(np.diff(phi[:, 1]) > -1e-3)  # no step back toward the person's line (y = -0.56)
    assert set_b3(phi[-1], obs, params, np.zeros(4)) >= 0.0
    filt = BackupFilter(FilterConfig(backups=BACKUPS, footprint=GVR_BOT, terminal="stop",
                                     sidestep={"speed": 1.0, "direction": "away"}))
    d4 = filt.filter(x0, np.array([0.86, 0.0]), obstacles, 4).backups[4]
    assert d4.in_ce and d4.min_h >= 0.0
    slow = BackupFilter(FilterConfig(backups=BACKUPS, footprint=GVR_BOT, terminal="stop",
                                     sidestep={"speed": 0.5, "direction": "away"}))
    assert not slow.filter(x0, np.array([0.86, 0.0]), obstacles, 4).backups[4].in_ce


def test_a_narrow_free_lane_is_entered_without_the_far_end_meeting_the_wall():
    """Corridor episode 3 at t = 0 (1.37 m wide, the person 6.1 m ahead in the robot's lane, 5.6 cm of play beside
    them): k_b4's 30 deg diagonal swung the robot's rear end into the far wall (flow min h -0.038, in no C_E for
    20 s). Flattening as that wall comes near (t_s) keeps every sample clear and ends where standing is safe,
    with the default tunables."""
    half = 0.685
    walls = [Segment(11.0, half, -4.0, half, 0.05), Segment(-4.0, half, -4.0, -half, 0.05),
             Segment(-4.0, -half, 11.0, -half, 0.05)]
    obstacles = walls + [Obstacle(6.0945, 0.3189, -0.447, 0.0, 0.3024)]
    filt = BackupFilter(FilterConfig(backups=BACKUPS, footprint=GVR_BOT, terminal="stop"))
    res = filt.filter(np.array([0.0, 0.0, 0.0413]), np.array([0.76, 0.0]), obstacles, 4)
    d3, d4 = res.backups[3], res.backups[4]
    assert not d3.in_ce  # standing here: the person walks into the robot
    assert d4.in_ce and d4.min_h > 0.0 and d4.h_b >= 0.0
    obs = pack(obstacles)
    assert all(far_clearance(np.r_[p, 0.0], obs, PARAMS, 0.0, -1.0)[0] > 0.0 for p in d4.flow)


def test_no_forward_backward_tie_while_parallel_to_an_approaching_persons_lane():
    """The old choice tanh((c - b)/eps_c), c = g . q, had its tie at c = b, a heading ~3 deg off the lane, where
    the filter held the robot (corridor episodes 4 and 10): k_b4 switched there between backing out and driving
    at the person. Now it backs away from the person (q . v_j < 0) at every heading near the lane's, on both
    sides of the old tie, and drives forward when it faces the way the person walks (``direction: away``); "ahead"
    drives forward at every one of these headings."""
    half = 0.689
    obs = pack([Segment(11.0, half, -4.0, half, 0.05), Segment(-4.0, -half, 11.0, -half, 0.05),
                Obstacle(1.2, -0.3, -0.6, 0.0, 0.3)])
    from mbcbf.backups.sidestep import control_b4

    tie = math.asin(0.05)  # c = b with g = (0, 1): the default bias
    for theta in np.linspace(tie - 0.1, tie + 0.1, 21):
        u, du = np.zeros(2), np.zeros((2, 4))
        control_b4(np.array([0.0, -0.175, theta, 0.0]), obs, AWAY, u, du)
        assert u[0] < -0.05, theta  # backs out, away from the person walking -x
        control_b4(np.array([0.0, -0.175, math.pi + theta, 0.0]), obs, AWAY, u, du)
        assert u[0] > 0.05, theta  # facing -x (the person's way): forward is away from them
        for heading in (theta, math.pi + theta):
            control_b4(np.array([0.0, -0.175, heading, 0.0]), obs, PARAMS, u, du)
            assert u[0] > 0.05, heading  # ahead: forward, whichever way it faces


def test_a_person_appearing_close_in_the_lane_is_survived_by_the_fallback_with_k_b4_ahead():
    """k_b4 "ahead" needs time to cross the lane: a person appearing 1.3 m ahead in the robot's lane (a door, a
    corner) leaves C_E empty ("away" would still be in C_E^4). The filter's fallback (the flow of least harm) keeps
    the robot's body clear: closed loop, 4 s, the driver pushing forward at 0.8 m/s."""
    from mbcbf import Supervisor
    from mbcbf.reasons import Fallback
    from mbcbf.sim.world import true_h

    half = 0.8
    walls = [Segment(12.0, half, -4.0, half, 0.05), Segment(-4.0, half, -4.0, -half, 0.05),
             Segment(-4.0, -half, 12.0, -half, 0.05)]
    sup = Supervisor(BackupFilter(FilterConfig(backups=BACKUPS, footprint=GVR_BOT, terminal="stop")))
    x, dt, min_h, fallbacks = np.array([0.0, 0.0, 0.0]), 0.02, math.inf, set()
    for k in range(200):
        t = k * dt
        res = sup.step(x, np.array([0.8, 0.0]), walls + [Obstacle(1.3 - 0.6 * t, 0.25, -0.6, 0.0, 0.3)], 0, t=t)
        fallbacks.add(res.fallback)
        x = x + dt * np.array([res.u[0] * math.cos(x[2]), res.u[0] * math.sin(x[2]), res.u[1]])
        min_h = min(min_h, true_h(x, walls + [Obstacle(1.3 - 0.6 * (t + dt), 0.25, -0.6, 0.0, 0.3)], 0.0, GVR_BOT))
    assert Fallback.BEST_FLOW in fallbacks  # C_E was empty at first
    assert min_h >= 0.0

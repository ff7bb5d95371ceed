"""k_b4 sidestep (step out of an approaching person's lane, then stop): its Jacobian and flow sensitivities
against finite differences, its set (k_b3's), and what it does in a corridor with a person walking up."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.backups import SIDESTEP, backup_set
from mbcbf.backups.sidestep import control_b4, flow_b4
from mbcbf.backups.stop import set_b3
from mbcbf.config import SidestepConfig
from mbcbf.footprint import GVR_BOT, kernel_params
from mbcbf.obstacles import Segment, pack

PARAMS = kernel_params(1.0, 1.5, 0.1, GVR_BOT)  # the kernel's defaults: direction "ahead"
DIRECTIONS = {d: kernel_params(1.0, 1.5, 0.1, GVR_BOT, SidestepConfig(direction=d).kernel_values())
              for d in ("ahead", "away")}


def _u(X, obs, params=PARAMS):
    u, du = np.zeros(2), np.zeros((2, 4))
    control_b4(np.asarray(X, dtype=float), obs, params, u, du)
    return u, du


def _scene(rng):
    """A wall above, one below (a corridor of random width) and a person walking toward or away from the robot."""
    half = rng.uniform(0.65, 1.0)
    walls = [Segment(-5.0, half, 12.0, half, 0.05), Segment(-5.0, -half, 12.0, -half, 0.05)]
    person = Obstacle(rng.uniform(1.5, 6.0), rng.uniform(-0.5, 0.5) * half, rng.uniform(-0.8, 0.8), 0.0,
                      rng.uniform(0.2, 0.3) + 0.05)
    return pack(walls + [person])


@pytest.mark.parametrize("direction", sorted(DIRECTIONS))
def test_control_jacobian_matches_finite_differences(rng, direction):
    checked, params = 0, DIRECTIONS[direction]
    for _ in range(80):
        obs = _scene(rng)
        X = np.array([rng.uniform(-0.5, 1.0), rng.uniform(-0.3, 0.3), rng.uniform(-1.0, 1.0), rng.uniform(0, 1)])
        _, du = _u(X, obs, params)
        fd, step = np.zeros((2, 4)), 1e-6
        for a in range(4):
            e = np.zeros(4)
            e[a] = step
            fd[:, a] = (_u(X + e, obs, params)[0] - _u(X - e, obs, params)[0]) / (2 * step)
        checked += bool(np.allclose(du, fd, atol=1e-4, rtol=1e-4))
    assert checked >= 70, checked  # off the switching lines of h_3's minimising pair


@pytest.mark.parametrize("direction", sorted(DIRECTIONS))
def test_flow_sensitivity_matches_finite_differences(rng, direction):
    ok, params = 0, DIRECTIONS[direction]
    for _ in range(12):
        obs = _scene(rng)
        x0 = np.array([rng.uniform(-0.5, 0.5), rng.uniform(-0.2, 0.2), rng.uniform(-0.5, 0.5)])
        phi, S = flow_b4(x0, obs, params, 3.0, 60)
        fd, step = np.zeros((3, 3)), 1e-6
        for a in range(3):
            e = np.zeros(3)
            e[a] = step
            fd[:, a] = (flow_b4(x0 + e, obs, params, 3.0, 60)[0][-1, :3]
                        - flow_b4(x0 - e, obs, params, 3.0, 60)[0][-1, :3]) / (2 * step)
        ok += bool(np.allclose(S[-1, :3, :3], fd, atol=1e-3))
    assert ok >= 10, ok


def test_its_set_is_the_stop_backups_set(rng):
    obs = _scene(rng)
    X = np.array([0.2, 0.1, 0.3, 0.0])
    g3, g4 = np.zeros(4), np.zeros(4)
    assert SIDESTEP.backup_set(X, obs, PARAMS, g4) == set_b3(X, obs, PARAMS, g3)
    np.testing.assert_array_equal(g3, g4)


@pytest.mark.parametrize("direction", sorted(DIRECTIONS))
def test_it_stands_where_standing_is_safe_and_moves_out_of_the_lane_where_not(direction):
    """Away from everything it stands (u ~ 0). In a 1.5 m corridor with a person walking up the robot's lane it
    drives out of the lane and ends where standing is safe (h_3 >= 0), which standing from the start is not:
    "ahead" driving forward (toward the person, who is 4 m off), "away" backing away from them."""
    params = DIRECTIONS[direction]
    far = pack([Segment(-5.0, 3.0, 5.0, 3.0, 0.05)])
    u, _ = _u([0.0, 0.0, 0.0, 0.0], far, params)
    assert abs(u[0]) < 1e-6  # (it may still turn parallel to the wall)
    walls = [Segment(-6.0, 0.75, 12.0, 0.75, 0.05), Segment(-6.0, -0.75, 12.0, -0.75, 0.05)]
    person = Obstacle(4.0, -0.3, -0.5, 0.0, 0.25 + 0.05)
    obs = pack(walls + [person])
    x0 = np.array([0.0, -0.15, 0.05])
    assert set_b3(np.r_[x0, 0.0], obs, params, np.zeros(4)) < 0  # standing here: the person walks into it
    phi, _ = flow_b4(x0, obs, params, 3.0, 60)
    end = phi[-1]
    assert set_b3(end, obs, params, np.zeros(4)) >= 0.0
    assert end[1] > x0[1] + 0.1  # it stepped to the free side, away from the person's line
    assert (end[0] > x0[0] + 0.1) if direction == "ahead" else (end[0] < x0[0] - 0.1)
    hs = [min(set_b3(np.r_[p[:3], p[3]], pack(walls), params, np.zeros(4)), 9.0) for p in phi]
    assert min(hs) > 0.0  # and never into a wall


def test_backup_set_with_sidestep_and_the_filter_uses_it_where_nothing_else_holds():
    names = ["turn_away", "straight_away", "turn_toward_reverse", "stop", "sidestep"]
    assert backup_set(names)[4] is SIDESTEP
    filt = BackupFilter(FilterConfig(backups=names, footprint=GVR_BOT))
    walls = [Segment(-2.5, 0.75, 12.0, 0.75, 0.05), Segment(-2.5, -0.75, 12.0, -0.75, 0.05),
             Segment(-2.5, -0.75, -2.5, 0.75, 0.05)]  # a dead end 2.5 m behind the robot
    person = Obstacle(2.5, -0.3, -0.6, 0.0, 0.3)
    res = filt.filter(np.array([0.0, -0.15, 0.05]), np.array([0.5, 0.0]), walls + [person], 0)
    diag = {d.index: d for d in res.backups}
    assert diag[4].in_ce and not diag[3].in_ce  # stepping aside is safe, standing is not
    assert np.all(np.isfinite(res.u)) and abs(res.u[0]) <= 1.0 and abs(res.u[1]) <= 1.5


def test_no_obstacles_stands():
    u, du = _u([0.0, 0.0, 0.0, 0.0], pack([]))
    assert np.all(u == 0.0) and np.all(du == 0.0)
    assert set_b3(np.zeros(4), pack([]), PARAMS, np.zeros(4)) == pytest.approx(math.inf)


def test_tunables_come_from_the_filter_config():
    """filter.sidestep reaches the kernel through the parameter vector; a step aside at a quarter of v_max quarters
    the speed."""
    from mbcbf.config import SidestepConfig

    obs = pack([Segment(-6.0, 0.75, 12.0, 0.75, 0.05), Segment(-6.0, -0.75, 12.0, -0.75, 0.05),
                Obstacle(4.0, -0.3, -0.5, 0.0, 0.3)])
    X = [0.0, -0.15, 0.3, 0.0]
    base = kernel_params(1.0, 1.5, 0.1, GVR_BOT, SidestepConfig().kernel_values())
    slow = kernel_params(1.0, 1.5, 0.1, GVR_BOT, SidestepConfig(speed=0.25).kernel_values())
    u_default, u_base, u_slow = _u(X, obs, PARAMS)[0], _u(X, obs, base)[0], _u(X, obs, slow)[0]
    np.testing.assert_allclose(u_base, u_default)  # the YAML defaults are the kernel's defaults
    assert u_slow[0] == pytest.approx(0.25 * u_base[0]) and u_slow[1] == pytest.approx(u_base[1])
    filt = BackupFilter(FilterConfig.from_dict({"sidestep": {"speed": 0.25}, "footprint": [[0.0, 0.3]]}))
    assert filt.config.sidestep.speed == 0.25
    for bad in ({"angle": 95.0}, {"speed": 0.0}, {"speed": 1.5}, {"flatten": -1.0}, {"typo": 1.0},
                {"direction": "sideways"}):
        with pytest.raises((ValueError, TypeError)):
            FilterConfig.from_dict({"sidestep": bad})


def test_terminal_stop_refuses_a_retreat_that_ends_in_the_persons_lane():
    """filter.terminal = "stop": an evasive maneuver counts only if it ends where standing is safe for all time.
    Reversing down a corridor ahead of a person walking the same lane is in C_E with the paper's own terminal set
    (safe for 3 s) and not with k_b3's; a far-away moving person the flow cannot reach still enters h_3."""
    walls = [Segment(-3.0, 0.75, 12.0, 0.75, 0.05), Segment(-3.0, -0.75, 12.0, -0.75, 0.05),
             Segment(-3.0, -0.75, -3.0, 0.75, 0.05)]  # a dead end 3 m behind
    person = Obstacle(2.0, -0.1, -0.5, 0.0, 0.3)
    x = np.array([0.0, -0.1, 0.0])
    own = BackupFilter(FilterConfig(footprint=GVR_BOT))
    stop = BackupFilter(FilterConfig(footprint=GVR_BOT, terminal="stop"))
    d_own = own.filter(x, np.array([0.5, 0.0]), walls + [person], 1).backups[1]
    d_stop = stop.filter(x, np.array([0.5, 0.0]), walls + [person], 1).backups[1]
    assert d_own.in_ce and not d_stop.in_ce
    assert d_stop.h_b == pytest.approx(set_b3(np.r_[d_stop.flow[-1], 3.0], pack(walls + [person]), PARAMS,
                                              np.zeros(4)), abs=1e-9)
    far = Obstacle(-30.0, -0.1, 1.0, 0.0, 0.3)  # 30 m behind, walking up the corridor: no flow reaches it in 3 s
    d_far = stop.filter(x, np.array([0.5, 0.0]), walls[:2] + [far], 1).backups[1]
    assert d_far.h_b < 0  # standing in its lane is not safe for all time: the skip kept it for h_3
    with pytest.raises(ValueError, match="terminal"):
        FilterConfig(terminal="later")

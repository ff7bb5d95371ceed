"""The never-block law (mbcbf.unblock.NeverBlock, run by the Supervisor) against brute-force references."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Supervisor, barrier
from mbcbf.config import AssistConfig, UnblockConfig
from mbcbf.reasons import Unblock
from mbcbf.sim.episode import run_episode
from mbcbf.sim.families import family_scenarios
from mbcbf.unblock import NeverBlock


def rk4_pose(x, u, T, n=400):
    """The unicycle pose after holding u for T, by fine RK4 (reference for unicycle_step)."""
    x = np.array(x, dtype=float)
    f = lambda s: np.array([u[0] * math.cos(s[2]), u[0] * math.sin(s[2]), u[1]])  # noqa: E731
    h = T / n
    for _ in range(n):
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def share_ref(cfg, x, u, u_des):
    g, p = rk4_pose(x, u_des, cfg.horizon), rk4_pose(x, u, cfg.horizon)
    s = cfg.heading_scale if abs(u_des[0]) < cfg.v_min else 0.0  # heading counts for turning only
    need = math.hypot(*(g[:2] - x[:2])) + s * abs(g[2] - x[2])
    return 1.0 - (math.hypot(*(g[:2] - p[:2])) + s * abs(g[2] - p[2])) / need


@pytest.fixture()
def law(filt):
    return NeverBlock(filt)


@pytest.fixture(scope="module")
def blocked_case(filt):
    """A hold-their-line driver blocked by k_b0 alone: the state where the robot stands, with its command."""
    sc = family_scenarios("hold-their-line", 1, seed=0)[0]
    ep = run_episode(sc, selector=0, seed=0, filt=filt, duration=8.0)
    k = len(ep.t) - 1
    assert ep.metrics()["blocked_share"] > 0.2 and not ep.reached_goal  # k_b0 alone blocks this driver
    return ep.states[k], ep.u_des[k], sc.obstacles_at(ep.t[k])


def test_progress_share_matches_integration(law, rng):
    cfg = law.config
    for _ in range(10):
        x = rng.uniform([-2, -2, -math.pi], [2, 2, math.pi])
        u_des = rng.uniform([-1, -1.5], [1, 1.5])
        u = rng.uniform([-1, -1.5], [1, 1.5])
        assert law.progress_share(x, u, u_des) == pytest.approx(share_ref(cfg, x, u, u_des), abs=1e-6)
        assert law.progress_share(x, u_des, u_des) == pytest.approx(1.0)
    x = np.array([0.0, 0.0, 0.3])
    assert law.progress_share(x, [0.0, 0.0], [0.8, 0.0]) == pytest.approx(0.0)  # held still: no progress


def test_law_switches_to_the_backup_that_lets_the_driver_go(filt, law, blocked_case):
    x, u_des, obs = blocked_case
    res0 = filt.filter(x, u_des, obs, 0)
    assert res0.backup == 0 and law.blocks(x, res0)
    # brute force: every other backup whose C_E holds x, solved on its own, scored by progress share
    scores = {}
    for j in (1, 2):
        if filt.in_backup_set(x, obs, j):
            r = filt.filter(x, u_des, obs, j)
            if r.backup == j and r.feasible:
                scores[j] = law.progress_share(x, r.u, u_des)
    best = max(scores, key=scores.get)
    assert scores[best] > law.progress_share(x, res0.u, u_des) + law.config.margin
    sup = Supervisor(filt, initial=0)
    res = sup.step(x, u_des, obs, 0, t=0.0)
    assert res.unblocked is Unblock.SWITCH and res.backup == best and res.requested == 0 and sup.active == best
    d = res.backups[best]
    assert d.in_ce  # only into a C_E that holds x
    assert np.all(d.G @ res.u >= d.b - 1e-7 * (1 + np.abs(d.b)))  # exactly that backup's BCBF constraints
    assert np.all(np.abs(res.u) <= [filt.config.v_max + 1e-12, filt.config.w_max + 1e-12])
    np.testing.assert_allclose(res.u, filt.filter(x, u_des, obs, best).u, atol=1e-9)


def test_law_holds_its_choice_then_resumes_and_can_be_turned_off(filt, law, blocked_case):
    x, u_des, obs = blocked_case
    hold = law.config.hold
    sup = Supervisor(filt, initial=0)
    chosen = sup.step(x, u_des, obs, 0, t=0.0).backup
    # within the hold, a request for the blocking backup is not taken (no chatter)
    res = sup.step(x, u_des, obs, 0, t=0.5 * hold)
    assert res.backup == chosen and sup.active == chosen
    # after the hold the request is taken again; here it still blocks, so the law acts again
    res = sup.step(x, u_des, obs, 0, t=hold + 0.01)
    assert res.unblocked and res.backup == chosen
    # a driver who does not ask to move is never "blocked"
    still = Supervisor(filt, initial=0)
    assert still.step(x, [0.0, 0.0], obs, 0, t=0.0).backup == 0
    off = Supervisor(filt, initial=0, unblock=False)
    res = off.step(x, u_des, obs, 0, t=0.0)
    assert res.backup == 0 and res.unblocked is Unblock.NONE
    plain = BackupFilter(FilterConfig(unblock=UnblockConfig(enabled=False)))
    assert Supervisor(plain, initial=0).step(x, u_des, obs, 0).backup == 0


def test_hold_their_line_closed_loop_is_safe_and_reaches_the_goal(filt):
    """The driver that k_b0 blocks, now under the oracle (requests k_b0 throughout) with the law."""
    sc = family_scenarios("hold-their-line", 1, seed=0)[0]
    ep = run_episode(sc, selector="oracle", seed=0, filt=filt)
    assert ep.reached_goal and ep.min_h >= 0.0
    assert np.all(np.abs(ep.u) <= [1.0 + 1e-9, 1.5 + 1e-9])
    assert ep.metrics()["blocked_longest"] <= 2.0
    assert all(barrier(s, sc.obstacles_at(t)) >= 0.0 for s, t in zip(ep.states, ep.t))


@pytest.mark.parametrize("kw,match", [({"input_weight": (1.0, 0.0)}, "input_weight"),
                                      ({"input_weight": (1.0,)}, "input_weight"),
                                      ({"unblock": 1}, "unblock"),
                                      ({"unblock": {"enabled": 1}}, "enabled"),
                                      ({"unblock": {"horizon": 0.0}}, "horizon"),
                                      ({"unblock": {"margin": -0.1}}, "margin"),
                                      ({"unblock": {"hold": math.nan}}, "hold"),
                                      ({"unblock": {"holdd": 1.0}}, "holdd"),
                                      ({"unblock": {"assist": {"clearance": 0.0}}}, "clearance"),
                                      ({"unblock": {"assist": {"hold": -1.0}}}, "hold"),
                                      ({"unblock": {"assist": {"weight": (1.0, 0.0)}}}, "weight"),
                                      ({"unblock": {"assist": 2.5}}, "assist")])
def test_bad_unblock_config_raises(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        FilterConfig.from_dict(kw)


def test_nested_unblock_config_and_the_flat_keys_of_earlier_releases():
    cfg = FilterConfig.from_dict({"unblock": {"hold": 2.0, "assist": {"gain": 0.0}}})
    assert cfg.unblock.hold == 2.0 and cfg.unblock.assist == AssistConfig(gain=0.0)
    assert cfg.unblock.horizon == UnblockConfig().horizon
    with pytest.raises(ValueError, match=r"moved into the nested section filter\.unblock"):
        FilterConfig.from_dict({"unblock_hold": 1.0})


def test_steering_assist_takes_a_driver_round_the_cone_it_heads_into(filt, law):
    """A go-to-goal driver straight at the cone's centre, k_b0 requested (the oracle): switching alone parks the
    robot at the cone (no backup lets it go on); the steering assist takes it round, h >= 0 throughout."""
    from mbcbf import Obstacle
    from mbcbf.sim import Scenario

    sc = Scenario(start=(0.0, 0.0, 0.0), obstacles=[Obstacle(3.0, 0.05, radius=0.6)], goal=(6.0, 0.0), duration=20.0,
                  driver={"intention": "go-to-goal"})
    no_assist = BackupFilter(FilterConfig(unblock={"assist": {"gain": 0.0}}))
    stuck = run_episode(sc, selector="oracle", seed=1, filt=no_assist)
    assert not stuck.reached_goal and stuck.metrics()["blocked_longest"] > 5.0
    ep = run_episode(sc, selector="oracle", seed=1, filt=filt)
    assert ep.reached_goal and ep.min_h >= 0.0 and ep.metrics()["blocked_longest"] <= 2.0
    assert np.all(np.abs(ep.u) <= [1.0 + 1e-9, 1.5 + 1e-9])
    # the assist's target: the driver's speed, a turn along the edge on the side of the driver's heading
    x = np.array([2.2, 0.2, 0.0])
    target = law.assist_command(x, [0.8, 0.0], sc.obstacles)
    assert target[0] == 0.8 and target[1] > 0.5  # the robot is left of the centre line: round the left
    assert law.assist_command(x * [1, -1, 1] + [0, 0.1, 0], [0.8, 0.0], sc.obstacles)[1] < -0.5
    assert law.assist_command([0.0, 0.0, 0.0], [0.8, 0.0], []) is None
    assert law.assist_command([0.0, 0.0, math.pi], [0.8, 0.0], sc.obstacles) is None  # heading away from it


def test_steering_assist_turns_a_robot_pressed_against_the_cone(filt, law):
    """A go-to-goal driver steering into the cone the robot already touches (h ~ 0.03 m), with k_b1 active: k_b1's
    input creeps on without turning, as does the assist's QP under k_b1.  Measured by position alone both
    backups made ~5 % of the assist's progress, so the active one won the tie and the robot stood 7.4 s
    (two-obstacles family, plan 39 of seed 60000).  Counting the heading, the assist turns it along the edge."""
    from mbcbf import Obstacle
    from mbcbf.plant import unicycle_step

    obs = [Obstacle(2.8283, 0.2470, radius=0.5145), Obstacle(1.8365, -2.0633, radius=0.6130)]
    x, u_des = np.array([2.29, 0.34, 0.44]), np.array([0.79, -0.51])
    res = filt.filter(x, u_des, obs, 1)
    assert res.backup == 1 and law.blocks(x, res) and abs(res.u[1]) < 0.1
    alt = law.unblock(x, res, obs)
    assert alt is not None and alt.unblocked is Unblock.ASSIST and alt.u[1] > 1.0 and alt.backups[alt.backup].in_ce
    sup, path, h_min = Supervisor(filt, initial=1), 0.0, math.inf
    for k in range(150):  # 3 s at 50 Hz, the driver pushing into the cone all along
        r = sup.step(x, u_des, obs, None, t=0.02 * k)
        nxt = unicycle_step(x, r.u, 0.02)
        path += math.hypot(*(nxt[:2] - x[:2]))
        x = nxt
        h_min = min(h_min, min(math.hypot(x[0] - o.x, x[1] - o.y) - o.radius for o in obs))
    assert h_min >= 0.0 and path > 0.5  # round the edge, not pressed against it


def test_a_slow_driver_steering_into_the_cone_is_taken_round_it(filt, law):
    """A go-to-goal driver at 0.5 m/s heading for a goal behind the cone (family slow-into-cone, scenario 0).
    At the edge its pure pursuit asks v ~ 0.25-0.4 with a full turn into the cone.  Before the fix, every step
    with |v_des| < unblock_v_min counted the heading as progress, so the driver's turn into the cone was not
    'blocked' and undid the assist's turn: the robot rocked at the edge (oracle 55 % of the run blocked, goal
    not reached).  Now the assist, once on, stays on (same side round) while the driver heads into the cone."""
    from mbcbf import Obstacle
    from mbcbf.plant import unicycle_step
    from mbcbf.sim import Scenario

    obs = [Obstacle(3.0988, -0.0711, radius=0.5290)]
    # at the edge (h ~ 0.03), facing along it; the driver asks 0.34 m/s and a full turn into the cone: blocked
    x = np.array([2.54, -0.04, 1.29])
    sup = Supervisor(filt, initial=1)
    first = sup.step(x, [0.34, -1.5], obs, 0, t=0.0)
    assert first.unblocked is Unblock.ASSIST and first.u[1] > 0.0  # turned along the edge, not into the cone
    x = unicycle_step(x, first.u, 0.02)
    # the next step the driver has slowed to 0.25 m/s (< unblock_v_min) and still turns into the cone: on its own
    # that step does not block (turning counts as progress), so the law alone would let the robot turn in ...
    plain = filt.filter(x, [0.25, -1.5], obs, 1)  # k_b1, the backup in use there in the closed loop
    assert plain.backup == 1 and not law.blocks(x, plain) and law.unblock(x, plain, obs) is None and plain.u[1] < 0.0
    # ... but the assist is still on: the robot keeps turning along the edge, with a C_E-holding backup's QP
    second = sup.step(x, [0.25, -1.5], obs, 0, t=0.02)
    assert second.unblocked is Unblock.ASSIST and second.u[1] > 0.0 and second.backups[second.backup].in_ce
    d = second.backups[second.backup]
    assert np.all(d.G @ second.u >= d.b - 1e-7 * (1 + np.abs(d.b)))  # exactly that backup's BCBF constraints
    # closed loop: the oracle (k_b0 requested throughout) now takes the slow driver round, h >= 0 throughout
    sc = Scenario(start=(0.0, 0.0, 0.0), obstacles=obs, goal=(6.1488, 0.4547), duration=25.0,
                  driver={"intention": "go-to-goal", "speed": 0.5})
    ep = run_episode(sc, selector="oracle", seed=0, filt=filt)
    m = ep.metrics()
    assert ep.reached_goal and ep.min_h >= 0.0, m
    assert m["blocked_share"] <= 0.05 and m["blocked_longest"] <= 2.0, m
    assert np.all(np.abs(ep.u) <= [1.0 + 1e-9, 1.5 + 1e-9])

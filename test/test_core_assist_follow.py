"""The steering assist following the driver's way round (unblock.assist.follow, mbcbf.unblock.NeverBlock).

A driver at full lock who crawls while the assist turns the robot the other way round the obstacle turns it back
in place whenever their speed drops to 0 (a turn in place is safe, so it passes): the robot rocks and the goal is
missed (lab 12 of seed 0, docs/buildings.md).  After ``follow.undos`` such undos within ``follow.window`` the assist
takes the side whose turn has the driver's sign, for ``follow.time``.
"""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor
from mbcbf.config import FollowConfig
from mbcbf.reasons import Unblock

CONE = [Obstacle(3.0, 0.05, radius=0.6)]
X = np.array([2.2, 0.2, 0.0])  # left of the cone's centre line, heading at it: the assist goes round the left
PUSH, UNDO = [0.8, -1.5], [0.0, -1.5]  # the driver pushes on at full right lock, and turns right in place


def follow_filter(**follow):
    return BackupFilter(FilterConfig.from_dict({"unblock": {"assist": {"follow": dict({"undos": 2}, **follow)}}}))


@pytest.fixture(scope="module")
def follow_filt():
    return follow_filter()


def drive(filt, commands, dt=0.02):
    """Supervisor steps at the fixed pose X (the detector's logic without the plant): [(t, result, following after
    the step)], and the law."""
    sup, out = Supervisor(filt, initial=0), []
    for k, u in enumerate(commands):
        r = sup.step(X, u, CONE, 0, t=dt * k)
        out.append((dt * k, r, sup.law.following(dt * k)))
    return out, sup.law


def test_two_undos_give_the_driver_their_way_round(follow_filt):
    steps, law = drive(follow_filt, [[0.8, 0.0], UNDO, PUSH, UNDO, PUSH, PUSH])
    first = steps[0][1]
    assert not any(f for _, _, f in steps[:3]) and all(f for _, _, f in steps[3:])  # from the second undo on
    assert first.unblocked is Unblock.ASSIST and first.u[1] > 1.0  # round the left, the way the robot heads
    assert steps[1][1].u[1] < 0.0 and steps[1][1].unblocked is Unblock.NONE  # the turn in place passes: undo 1
    assert steps[2][1].unblocked is Unblock.ASSIST and steps[2][1].u[1] > 1.0  # still the left: undo 1 of 2
    for _, r, _ in steps[4:]:  # the driver's way round: the right, the sign of their turn, from a C_E-holding backup
        assert r.unblocked is Unblock.ASSIST and r.u[1] < -1.0 and r.assist_side == -first.assist_side
        assert r.backups[r.backup].in_ce
        d = r.backups[r.backup]
        assert np.all(d.G @ r.u >= d.b - 1e-7 * (1 + np.abs(d.b)))  # exactly that backup's BCBF constraints


def test_off_by_default_and_the_assist_keeps_its_side():
    assert FilterConfig().unblock.assist.follow.undos == 0
    steps, law = drive(BackupFilter(FilterConfig()), [[0.8, 0.0], UNDO, PUSH, UNDO, PUSH, PUSH])
    assert not any(f for _, _, f in steps)
    assert all(r.u[1] > 1.0 for _, r, _ in steps[4:])  # the left throughout: the rocking of lab 12


def test_undos_must_fall_within_the_window_and_the_follow_ends(follow_filt):
    # undos 3 s apart with the window 2 s: never two within it
    cmds = [[0.8, 0.0], UNDO] + [[0.8, 0.0]] * 149 + [PUSH, UNDO, PUSH, PUSH]
    steps, law = drive(follow_filter(window=2.0), cmds)
    assert not any(f for _, _, f in steps)
    assert steps[-1][1].u[1] > 1.0
    # an undo is a turn in place: the same turn at 0.3 m/s (creeping) is not one
    steps, law = drive(follow_filt, [[0.8, 0.0], [0.3, -1.5], PUSH, [0.3, -1.5], PUSH])
    assert not any(f for _, _, f in steps)
    # nor a gentle turn, below follow.turn
    steps, law = drive(follow_filt, [[0.8, 0.0], [0.0, -0.5], PUSH, [0.0, -0.5], PUSH])
    assert not any(f for _, _, f in steps)
    # the follow lasts follow.time (0.09 s: five steps) after the second undo; the assist keeps its side while it
    # stays on, and a fresh start after the driver let go takes the way the robot heads again
    steps, law = drive(follow_filter(time=0.09), [[0.8, 0.0], UNDO, PUSH, UNDO] + [PUSH] * 10 + [[0.0, 0.0], PUSH])
    assert [f for _, _, f in steps[3:9]] == [True] * 5 + [False] and not any(f for _, _, f in steps[9:])
    assert all(r.u[1] < -1.0 for _, r, _ in steps[4:14])
    assert steps[-1][1].unblocked is Unblock.ASSIST and steps[-1][1].u[1] > 1.0


def test_a_driver_who_does_not_turn_hard_keeps_the_assists_side(follow_filt):
    """While following, the driver's side is taken only from a hard turn; a driver pushing straight keeps the rule."""
    steps, _ = drive(follow_filt, [[0.8, 0.0], UNDO, PUSH, UNDO, [0.8, 0.0], [0.8, 0.0]])
    assert all(r.unblocked is Unblock.ASSIST and r.u[1] > 1.0 for _, r, _ in steps[4:])


@pytest.mark.parametrize("kw,match", [({"undos": -1}, "undos"), ({"undos": 1.5}, "undos"), ({"undos": True}, "undos"),
                                      ({"window": 0.0}, "window"), ({"time": -1.0}, "time"),
                                      ({"turn": float("nan")}, "turn"), ({"crawl": 0.0}, "crawl"),
                                      ({"undo": 2}, "undo")])
def test_bad_follow_config_raises(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        FilterConfig.from_dict({"unblock": {"assist": {"follow": kw}}})
    with pytest.raises((ValueError, TypeError), match=match):
        FollowConfig.from_dict(kw)


def test_lab_12_no_longer_rocks():
    """Lab 12 of seed 0 (steer-late, intention pass-right), run closed loop as `mbcbf eval --families lab --seed 0
    --overlay config/scene_building.yaml` runs it: without the follow the assist turns the robot left round the crate
    whenever the driver pushes, the driver at full right lock turns it back in place, and the goal is missed (session
    15's trace); with it (the building profile) the goal is reached, h >= 0 throughout."""
    import dataclasses

    from mbcbf.sim.config import SIM_YAML, load_buildings, load_sim_yaml
    from mbcbf.sim.episode import run_episode
    from mbcbf.sim.families import family_episode
    from mbcbf.sim.settings import filter_config_of

    overlay = "config/scene_building.yaml"
    sim, drv, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("lab/12", 0, 25.0, load_buildings(SIM_YAML, overlay))
    cfg = filter_config_of(None, overlay)
    assert cfg.unblock.assist.follow.undos == 2  # on in the building profile
    ep = run_episode(scenario, selector="least-intervention", seed=seed, filter_config=cfg, sim=sim, driver_params=drv)
    assert ep.reached_goal and ep.min_h >= 0.0
    assert ep.metrics()["blocked_longest"] <= 2.0
    off = dataclasses.replace(cfg, unblock=dataclasses.replace(
        cfg.unblock, assist=dataclasses.replace(cfg.unblock.assist, follow=FollowConfig())))
    ref = run_episode(scenario, selector="least-intervention", seed=seed, filter_config=off, sim=sim,
                      driver_params=drv)
    assert not ref.reached_goal and ref.min_h >= 0.0  # the reference: the same episode rocks without the follow

"""``filter.keep_turn``: where the stop backup's QP turns the robot against the driver's (the target's) turn, it is
solved again with the row sign(w_target) w >= 0 (mbcbf.filter.BackupFilter.solve; docs/buildings.md, "Session 25").

The answers are checked against a brute-force optimum over the input box, the rows of the original QP are checked
to hold (the extra row only shrinks the feasible set), and a closed loop of the YAML lab family (lab 11 of seed 0)
is run with and without it."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.filter import BackupDiagnostics

U_MAX = np.array([1.0, 1.5])
WEIGHT = np.array([1.0, 0.02])  # input_weight's default: a turn 50x cheaper than braking
KEEP_TURN = 0.3  # the value measured in docs/buildings.md, "Session 25" (off in the building profile)


def _diag(filt, index, G, b):
    return BackupDiagnostics(index=index, in_ce=True, min_h=0.1, h_b=0.1, flow=np.zeros((2, 3)),
                             G=np.asarray(G, dtype=float), b=np.asarray(b, dtype=float))


def _brute(G, b, u_target, extra=None, n=601):
    """The least (u - u_target)^T W (u - u_target) over an n x n grid of the box with G u >= b (and extra's row)."""
    v, w = np.meshgrid(np.linspace(-U_MAX[0], U_MAX[0], n), np.linspace(-U_MAX[1], U_MAX[1], n))
    u = np.stack([v.ravel(), w.ravel()], axis=1)
    ok = np.all(u @ np.asarray(G, dtype=float).T >= np.asarray(b, dtype=float) - 1e-12, axis=1)
    if extra is not None:
        ok &= u @ np.asarray(extra[0], dtype=float) >= extra[1] - 1e-12
    cost = ((u - u_target) ** 2 * WEIGHT).sum(axis=1)
    cost[~ok] = np.inf
    k = int(np.argmin(cost))
    return u[k], cost[k]


def _filters(**kw):
    stop = FilterConfig(**kw).backups.index("stop")
    return stop, BackupFilter(FilterConfig(**kw)), BackupFilter(FilterConfig(keep_turn=KEEP_TURN, **kw))


def test_off_by_default_in_default_yaml_and_in_the_building_profile():
    assert FilterConfig().keep_turn == 0.0
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).keep_turn == 0.0
    profile = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))
    assert profile.keep_turn == 0.0


def test_the_stop_qp_keeps_the_turn_when_it_can():
    """v + 0.5 w <= 0.1 for a driver asking (1, 0.6): the cheapest answer brakes to 0.85 m/s and turns at -1.5 rad/s,
    against the driver; with keep_turn it brakes to 0.1 m/s and holds w = 0 -- each the brute-force optimum."""
    G, b, u_target = [[-1.0, -0.5]], [-0.1], np.array([1.0, 0.6])
    stop, off, on = _filters()
    got_off = off.solve(_diag(off, stop, G, b), u_target)
    got_on = on.solve(_diag(on, stop, G, b), u_target)
    want_off, _ = _brute(G, b, u_target)
    want_on, _ = _brute(G, b, u_target, extra=([0.0, 1.0], 0.0))
    np.testing.assert_allclose(got_off.u, want_off, atol=0.01)
    np.testing.assert_allclose(got_on.u, want_on, atol=0.01)
    assert got_off.u[1] < -1.0 and got_on.u[1] >= -1e-6  # it turned against the driver; kept, it does not
    assert np.all(np.asarray(G) @ got_on.u >= np.asarray(b) - 1e-6)  # the stop's own row still holds
    assert list(got_on.active) == [0]  # the active rows are diag's rows: not the added one


def test_a_turn_right_is_kept_too_and_small_turns_are_left_alone():
    G, b = [[-1.0, 0.5]], [-0.1]  # v - 0.5 w <= 0.1: the cheap way out turns left
    stop, off, on = _filters()
    assert off.solve(_diag(off, stop, G, b), np.array([1.0, -0.6])).u[1] > 1.0  # left, against a right turn
    right = on.solve(_diag(on, stop, G, b), np.array([1.0, -0.6]))
    np.testing.assert_allclose(right.u, _brute(G, b, np.array([1.0, -0.6]), extra=([0.0, -1.0], 0.0))[0], atol=0.01)
    assert right.u[1] <= 1e-6
    small = np.array([1.0, -0.2])  # |w_target| < keep_turn: the QP's own answer
    np.testing.assert_allclose(on.solve(_diag(on, stop, G, b), small).u, off.solve(_diag(off, stop, G, b), small).u,
                               atol=1e-9)


def test_only_the_stop_backup_and_a_kept_row_without_a_solution_falls_back():
    G, b, u_target = [[-1.0, -0.5]], [-0.1], np.array([1.0, 0.6])
    stop, off, on = _filters()
    for i in range(on.n_backups):  # the evasive backups' QPs are never changed
        if i != stop:
            np.testing.assert_allclose(on.solve(_diag(on, i, G, b), u_target).u,
                                       off.solve(_diag(off, i, G, b), u_target).u, atol=1e-9)
    G, b = [[0.0, -1.0]], [0.5]  # w <= -0.5: no answer turns the driver's way or not at all
    got = on.solve(_diag(on, stop, G, b), u_target)
    assert got.solved
    np.testing.assert_allclose(got.u, off.solve(_diag(off, stop, G, b), u_target).u, atol=1e-9)


def test_the_back_off_is_not_kept():
    """The never-block law's back-off (mbcbf.unblock, step 5) asks BackupFilter.solve with keep_turn false: its reverse
    may need the other turn (YAML lab 11 of seed 0 at 13 s, a person standing by the nose: for the back-off's
    (-0.3, -1.5) the stop QP gives (-0.27, +0.22); kept it gave (-0.01, 0), no back-off, 13 s standing)."""
    G, b, u_target = [[-1.0, -0.5]], [-0.1], np.array([1.0, 0.6])
    stop, off, on = _filters()
    np.testing.assert_allclose(on.solve(_diag(on, stop, G, b), u_target, keep_turn=False).u,
                               off.solve(_diag(off, stop, G, b), u_target).u, atol=1e-9)


@pytest.mark.parametrize("value", [-0.1, math.nan, "fast", True])
def test_bad_values_are_refused(value):
    with pytest.raises((ValueError, TypeError), match="keep_turn"):
        FilterConfig(keep_turn=value)


def test_lab_11_is_reached_with_it():
    """YAML lab 11 of seed 0 (`mbcbf eval --families lab --seed 0 --overlay config/scene_building.yaml`): a driver
    weaving past a stool and a person who walks up and stands by the nose.  Without keep_turn the robot is pinned by
    them from 12 s to the end; with keep_turn 0.3 (and the back-off free to turn, test_the_back_off_is_not_kept) it
    reaches the goal.  True h >= 0 either way.  (The profile keeps it off for its sensed runs: not a YAML matter.)"""
    from dataclasses import replace

    from mbcbf.sim.config import SIM_YAML, load_buildings, load_sim_yaml
    from mbcbf.sim.episode import run_episode
    from mbcbf.sim.families import family_episode
    from mbcbf.sim.settings import filter_config_of

    overlay = repo_path("config", "scene_building.yaml")
    sim, drivers, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("lab/11", 0, 25.0, load_buildings(SIM_YAML, overlay))
    config = filter_config_of(None, overlay)
    assert config.keep_turn == 0.0  # off in the profile: with sensed obstacles a corridor went 0.21 m into a margin
    runs = {k: run_episode(scenario, selector="least-intervention", seed=seed, sim=sim, driver_params=drivers,
                           filter_config=replace(config, keep_turn=k)) for k in (0.0, KEEP_TURN)}
    assert not runs[0.0].reached_goal and runs[KEEP_TURN].reached_goal
    assert runs[0.0].min_h >= 0.0 and runs[KEEP_TURN].min_h >= 0.0

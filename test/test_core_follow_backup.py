"""``filter.follow_backup``: once fallback 3 applied a holding backup's own input k_b(x), the supervisor keeps applying
it for that long while x stays in that backup's C_E and the input passes rule 3's held checks
(mbcbf.filter.BackupFilter.follow, mbcbf.supervisor; docs/filter.md, "Fallbacks")."""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.filter import FOLLOW
from mbcbf.obstacles import as_packed, h_each
from mbcbf.plant import unicycle_step
from mbcbf.reasons import Fallback
from mbcbf.supervisor import LEAST_INTERVENTION, Supervisor

STRAIGHT_AWAY, STOP = 1, 3  # config/default.yaml's backups: k_b1 drives away from the nearest obstacle at v_max
GO = np.array([0.5, 0.0])  # the driver: ahead at 0.5 m/s, away from BEHIND
X = np.array([0.0, 0.0, 0.0])
BEHIND = Obstacle(-0.7, 0.0, radius=0.6)  # h = 0.1 behind: k_b1 drives forward, away from it


def test_follow_is_the_backup_s_own_input_inside_its_c_e():
    filt = BackupFilter()
    res = filt.follow(X, [0.3, 0.0], [BEHIND], STRAIGHT_AWAY)
    assert res is not None and filt.in_backup_set(X, [BEHIND], STRAIGHT_AWAY)
    np.testing.assert_array_equal(res.u, filt.backup_input(X, [BEHIND], STRAIGHT_AWAY))
    assert res.u[0] > 0.99  # forward at v_max, whatever the driver asked (0.3 m/s)
    assert res.fallback is Fallback.BACKUP_INPUT and res.qp_status == FOLLOW and not res.feasible
    assert res.backup == STRAIGHT_AWAY and len(res.backups) == filt.n_backups  # every backup diagnosed
    assert res.h == pytest.approx(0.1, abs=1e-9)


def test_follow_refuses_outside_c_e_and_a_held_step_into_a_margin():
    filt = BackupFilter()
    inside = Obstacle(0.3, 0.0, radius=0.6)  # the robot is inside its margin: in no C_E
    assert filt.follow(X, [0.0, 0.0], [inside], STRAIGHT_AWAY) is None
    # BEHIND nearest (h 0.01) so k_b1 drives forward at 1 m/s; ahead h = 0.015: 20 ms held ends 5 mm inside
    near_behind, ahead = Obstacle(-0.61, 0.0, radius=0.6), Obstacle(0.615, 0.0, radius=0.6)
    u = filt.backup_input(X, [near_behind, ahead], STRAIGHT_AWAY)
    end = unicycle_step(X, u, 0.02)
    assert h_each(end[None, :], np.array([0.02]), as_packed([ahead]), filt._params).min() < 0.0
    assert filt.follow(X, [0.0, 0.0], [near_behind, ahead], STRAIGHT_AWAY) is None
    with pytest.raises(ValueError):
        filt.follow(X, [np.nan, 0.0], [BEHIND], STRAIGHT_AWAY)


class _RuleThreeOnce(BackupFilter):
    """The real filter whose first least-intervention step is reported as fallback 3 on backup ``which`` (u =
    its k_b(x)), as a state in its C_E where no QP solves would give; every later step is the filter's own."""

    calls = 0
    which = STOP

    def least_intervention(self, state, u_des, obstacles):
        res = super().least_intervention(state, u_des, obstacles)
        self.calls += 1
        if self.calls == 1:
            u = self.backup_input(state, obstacles, self.which)
            rule3 = Fallback.BACKUP_INPUT
            res = self.rebuild(res, u=u, backup=self.which, fallback=rule3, qp_status=rule3.value)
        return res


@pytest.mark.parametrize("follow", [0.0, 0.3])
def test_the_supervisor_follows_a_holder_for_follow_backup_seconds_then_filters_again(follow):
    filt = _RuleThreeOnce(FilterConfig(follow_backup=follow))
    sup = Supervisor(filt, unblock=False)  # the law would switch away from the stub's stop: the QPs here solve
    first = sup.step(X, GO, [BEHIND], LEAST_INTERVENTION, t=0.0)
    assert first.fallback is Fallback.BACKUP_INPUT and first.backup == STOP
    later = {t: sup.step(X, GO, [BEHIND], LEAST_INTERVENTION, t=t) for t in (0.1, 0.2, 0.29, 0.31, 0.4)}
    followed = [t for t, r in later.items() if r.qp_status == FOLLOW]
    assert followed == ([0.1, 0.2, 0.29] if follow else [])
    for t in followed:  # the stop's own input, although the driver asks to drive on
        assert np.all(later[t].u == 0.0) and later[t].backup == STOP
    assert later[0.31].qp_status != FOLLOW and later[0.31].u[0] == pytest.approx(GO[0], abs=1e-3)  # the QP again
    assert filt.calls == 1 + 5 - len(followed)  # no QP step while following


def test_an_evasive_backup_s_input_is_not_followed():
    """Following a full-speed evasive maneuver for follow_backup seconds lost room 23 of seed 2 (docs/filter.md):
    only the holders' inputs are kept on."""
    filt = _RuleThreeOnce(FilterConfig(follow_backup=0.3))
    filt.which = STRAIGHT_AWAY
    sup = Supervisor(filt, unblock=False)  # the law would switch away from the stub's stop: the QPs here solve
    assert sup.step(X, GO, [BEHIND], LEAST_INTERVENTION, t=0.0).backup == STRAIGHT_AWAY
    assert sup.following is None
    assert sup.step(X, GO, [BEHIND], LEAST_INTERVENTION, t=0.1).qp_status != FOLLOW


def test_the_supervisor_stops_following_when_x_leaves_c_e():
    filt = _RuleThreeOnce(FilterConfig(follow_backup=1.0))
    sup = Supervisor(filt, unblock=False)  # the law would switch away from the stub's stop: the QPs here solve
    assert sup.step(X, GO, [BEHIND], LEAST_INTERVENTION, t=0.0).backup == STOP
    assert sup.following is not None
    inside = Obstacle(0.3, 0.0, radius=0.6)  # a person the robot is suddenly inside: in no C_E
    res = sup.step(X, GO, [BEHIND, inside], LEAST_INTERVENTION, t=0.1)
    assert res.qp_status != FOLLOW and sup.following is None
    assert sup.step(X, GO, [BEHIND], LEAST_INTERVENTION, t=0.2).qp_status != FOLLOW  # not resumed


def test_config_checks_follow_backup():
    from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path

    assert FilterConfig().follow_backup == 0.0
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).follow_backup == 0.0  # off, and in the building profile too
    profile = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))
    assert profile.follow_backup == 0.0 and profile.hold_reversal
    for bad, err in ((-0.1, ValueError), (float("nan"), ValueError), ("0.3", TypeError)):
        with pytest.raises(err, match="follow_backup"):
            FilterConfig(follow_backup=bad)


@pytest.fixture(scope="module")
def corridor_13():
    """Corridor 13 of seed 0 (`mbcbf eval --families corridor --seed 0 --overlay config/scene_building.yaml`): a
    person walks at the robot down the corridor; the building profile, least intervention, follow_backup 0 and 0.3."""
    from dataclasses import replace

    from mbcbf.config import repo_path
    from mbcbf.sim.config import SIM_YAML, load_buildings, load_sim_yaml
    from mbcbf.sim.episode import run_episode
    from mbcbf.sim.families import family_episode
    from mbcbf.sim.settings import filter_config_of

    overlay = repo_path("config", "scene_building.yaml")
    sim, drivers, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("corridor/13", 0, 25.0, load_buildings(SIM_YAML, overlay))
    config = filter_config_of(None, overlay)
    return {f: run_episode(scenario, selector="least-intervention", seed=seed, sim=sim, driver_params=drivers,
                           filter_config=replace(config, follow_backup=f)) for f in (0.0, 0.3)}


def _reversals(ep):
    """Steps whose speed changes sign by >= 1 m/s (a full-speed shake)."""
    v = np.asarray(ep.u)[:, 0]
    return int(np.sum((v[1:] * v[:-1] < 0) & (np.abs(v[1:] - v[:-1]) >= 1.0)))


def test_corridor_closed_loop_following_k_b4_ends_the_shaking(corridor_13):
    """Without it k_b4's QP and its own input alternate (back off at ~0.5 m/s, forward at 1 m/s): 143 full-speed
    reversals, blocked 10 % of the run, the goal not reached in 25 s; following k_b4's input 0.3 s at a time: 16
    reversals, blocked 4 %, reached; true h >= 0 both ways.  (Since the QP polish takes distinct rows and the
    profile's assist needs progress, session 21, the run without it shakes as much but reaches its goal too; since
    the profile's assist leaves a driver aiming between the corridor's walls alone, ``through_gap``, session 23:
    167 -> 18 reversals, blocked 16.4 -> 10.1 %, goal at 18.8 / 18.0 s; without through_gap 149 -> 16, 14.0 ->
    7.4 %, 20.1 / 19.4 s.)"""
    off, on = corridor_13[0.0], corridor_13[0.3]
    assert _reversals(off) > 100 and _reversals(on) < 30
    assert on.reached_goal
    assert on.metrics()["blocked_share"] < 0.7 * off.metrics()["blocked_share"]
    assert on.min_h >= 0.0 and off.min_h >= 0.0

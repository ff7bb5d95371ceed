"""Fallback 5 (``best_flow``) with ``best_flow_terminal`` (the terminal set's violation ranks right after the depth into
obstacles) and ``best_flow_away`` (k_b4's flow with direction "away" as one more candidate): mbcbf.filter.BackupFilter.
_best_flow; docs/filter.md, "Fallbacks".  The scene is the sensed corridor 3 of the building families: a 1.37 m
corridor closed behind the robot, a person (as the tracker sees them: 0.35 m) walking at it in its lane, no room to
stand beside them: no C_E holds x."""
import dataclasses

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.backups import SIDESTEP
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.obstacles import Segment, as_packed

STRAIGHT_AWAY, STOP = 1, 3
W = 0.6834501359689432  # the corridor's half width
WALLS = [Segment(11.0, W, -4.0, W, margin=0.05), Segment(-4.0, W, -4.0, -W, margin=0.05),
         Segment(-4.0, -W, 11.0, -W, margin=0.05)]
X = np.array([1.74, 0.10, 0.05])
OBS = as_packed(WALLS + [Obstacle(4.79, 0.32, vx=-0.45, radius=0.35)])


@pytest.fixture(scope="module")
def shipped():
    return FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))


@pytest.fixture(scope="module")
def profile(shipped):
    """The building profile without the two rules (they are on in it)."""
    return dataclasses.replace(shipped, best_flow_terminal=False, best_flow_away=False)


def test_the_building_profile_has_both_rules_and_the_open_field_neither(shipped):
    assert shipped.best_flow_terminal and shipped.best_flow_away
    default = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG)
    assert not default.best_flow_terminal and not default.best_flow_away


def _best(config, diags=None):
    filt = BackupFilter(config)
    diags = filt._diagnose_all(X, OBS) if diags is None else diags
    return filt, filt._best_flow(X, OBS, diags, filt._inside(X, OBS))


def test_the_scene_leaves_no_backup_set(profile):
    filt = BackupFilter(profile)
    assert not any(d.in_ce for d in filt._diagnose_all(X, OBS))


def test_without_the_away_candidate_the_robot_backs_straight_down_the_persons_lane(profile):
    _, (i, u) = _best(profile)
    assert i == STRAIGHT_AWAY and u[0] < 0.0 and u[1] == 0.0
    _, (i, u) = _best(dataclasses.replace(profile, best_flow_terminal=True))
    assert i == STRAIGHT_AWAY


def test_the_away_candidate_reverses_out_of_the_lane(shipped):
    cfg = shipped
    filt, (i, u) = _best(cfg)
    assert filt.backups[i] is SIDESTEP
    assert u[0] < 0.0 and u[1] > 0.0  # backing away from the person, the heading turned so that it backs to -y
    away = BackupFilter(dataclasses.replace(cfg, sidestep=dataclasses.replace(cfg.sidestep, direction="away")))
    np.testing.assert_allclose(u, away._backup_input(X, OBS, i))  # k_b4's own input with direction "away"
    assert not np.allclose(u, filt._backup_input(X, OBS, i))  # not its "ahead" one


def test_the_terminal_set_ranks_right_after_the_depth_into_obstacles(profile):
    filt = BackupFilter(profile)
    diags = filt._diagnose_all(X, OBS)
    assert diags[STRAIGHT_AWAY].min_h == pytest.approx(diags[STOP].min_h)  # tied on min h (both stand or back off)
    assert diags[STRAIGHT_AWAY].h_b < 0.0 and diags[STOP].h_b < 0.0
    ends_safe = list(diags)
    ends_safe[STOP] = dataclasses.replace(diags[STOP], h_b=0.1)  # as if standing were safe at the flow's end
    _, (i, _) = _best(profile, ends_safe)
    assert i == STRAIGHT_AWAY  # off: the terminal set is not read, the earlier candidate wins the tie
    _, (i, _) = _best(dataclasses.replace(profile, best_flow_terminal=True), ends_safe)
    assert i == STOP


def test_the_flags_are_checked():
    for name in ("best_flow_terminal", "best_flow_away"):
        assert getattr(FilterConfig(), name) is False
        with pytest.raises(TypeError, match=name):
            FilterConfig(**{name: 1})


def test_the_terminal_value_of_an_extra_candidate_is_what_diagnose_gives(shipped, profile):
    for cfg in (shipped, dataclasses.replace(shipped, terminal="own"), FilterConfig()):
        filt = BackupFilter(cfg)
        diags = filt._diagnose_all(X, OBS)
        for i in range(filt.n_backups):
            end = filt._flow(X, OBS, i)[1][-1]
            assert filt._terminal_h(i, end, OBS) == pytest.approx(diags[i].h_b, abs=1e-9), (cfg.terminal, i)

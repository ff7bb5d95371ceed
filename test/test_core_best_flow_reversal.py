"""Fallback 5, ``best_flow``, with ``hold_reversal``: a candidate whose own input drives the other way at its held
step's end is passed over for the next best whose flow keys are within ``reversal_tol`` (mbcbf.filter.BackupFilter.
_best_flow; docs/filter.md, "Fallbacks")."""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.obstacles import as_packed
from mbcbf.reasons import Fallback

STRAIGHT_AWAY = 1
X = np.array([0.0, 0.0, 0.0])
# a wall-like disc 5 cm behind, a person 6 cm ahead walking at the robot: no C_E holds x, no QP recovers; k_b1
# (straight away from the nearest) drives forward from the one behind, and 20 ms later the person is the nearer
SCENE = [Obstacle(-0.65, 0.0, radius=0.6), Obstacle(0.66, 0.0, vx=-0.5, vy=0.0, radius=0.6)]


def _best(config):
    filt = BackupFilter(config)
    obs = as_packed(SCENE)
    diags = filt._diagnose_all(X, obs)
    assert not any(d.in_ce for d in diags)
    i, u = filt._best_flow(X, obs, diags, filt._inside(X, obs))
    return filt, obs, i, u


def _reverses(filt, obs, i, u):
    return filt._reverses(X, u, obs, i)  # held for hold_check, 0.02 s


def test_without_the_rule_the_best_flow_is_a_straight_away_that_reverses_within_its_held_step():
    filt, obs, i, u = _best(FilterConfig())  # config/default.yaml's hold_reversal: false
    assert i == STRAIGHT_AWAY and u[0] > 0.99
    assert _reverses(filt, obs, i, u)
    filt, obs, i, u = _best(FilterConfig(hold_reversal=True, reversal_tol=0.0))  # nothing within 0 of the best
    assert i == STRAIGHT_AWAY


def test_with_the_rule_the_next_best_that_does_not_reverse_is_taken():
    filt, obs, i, u = _best(FilterConfig(hold_reversal=True))
    assert i != STRAIGHT_AWAY and not _reverses(filt, obs, i, u)
    np.testing.assert_array_equal(u, filt._backup_input(X, obs, i))  # a backup's own input, as fallback 5 gives
    res = filt.filter(X, [0.5, 0.0], SCENE, STRAIGHT_AWAY)  # the public step takes the same rule
    assert res.fallback is Fallback.BEST_FLOW and res.backup == i
    np.testing.assert_array_equal(res.u, u)


def test_config_checks_reversal_tol():
    from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path

    assert FilterConfig().reversal_tol == 0.05
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).reversal_tol == 0.05
    profile = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))
    assert profile.hold_reversal  # the rule is on in the building profile
    for bad, err in ((-0.1, ValueError), (float("nan"), ValueError), ("0.05", TypeError)):
        with pytest.raises(err, match="reversal_tol"):
            FilterConfig(reversal_tol=bad)

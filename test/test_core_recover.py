"""Fallback rule 4, ``recover``: x in no C_E but outside every obstacle -> the least-intervention BCBF-QP over
every backup (mbcbf.filter, docs/filter.md), checked against a brute-force optimum over the input box."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.obstacles import Segment
from mbcbf.reasons import Fallback

WALL = Segment(-2.0, 1.0, 6.0, 1.0)
# found by a seeded search (person faster than v_max, coming from behind): no backup's C_E holds x, h = 1.13 m
X = np.array([0.837, -0.532, 3.035])
PERSON = Obstacle(2.469, -0.6, vx=-1.552, vy=0.0, radius=0.5)
U_DES = np.array([0.8, 0.0])


@pytest.fixture(scope="module")
def filt():
    return BackupFilter()


def _objective(filt, u):
    w = filt.config.input_weight
    d = u - U_DES
    return w[0] * d[0] ** 2 + w[1] * d[1] ** 2


def _brute_force(filt, diag, n=201):
    """min objective over a grid of the input box of the points that meet every row of ``diag`` (inf: none)."""
    v = np.linspace(-filt.config.v_max, filt.config.v_max, n)
    w = np.linspace(-filt.config.w_max, filt.config.w_max, n)
    U = np.stack(np.meshgrid(v, w), -1).reshape(-1, 2)
    ok = np.all(U @ diag.G.T >= diag.b - 1e-9, axis=1)
    return min((_objective(filt, u) for u in U[ok]), default=math.inf)


def test_recover_is_the_least_intervention_qp_over_every_backup(filt):
    res = filt.filter(X, U_DES, [WALL, PERSON], 0)
    assert not any(d.in_ce for d in res.backups) and res.h > 1.0  # no C_E, far from everything
    assert res.fallback is Fallback.RECOVER and res.feasible
    used = res.backups[res.backup]
    assert np.all(used.G @ res.u >= used.b - 1e-6)  # the used backup's rows hold
    best = min(_brute_force(filt, d) for d in res.backups)
    assert math.isfinite(best)
    assert _objective(filt, res.u) <= best + 1e-3  # no grid point of any backup's rows does better
    # the reference can tell: the driver's own command breaks the rows of every backup
    assert all(np.any(d.G @ U_DES < d.b - 1e-6) for d in res.backups)


def test_recover_off_is_the_best_flow(filt):
    off = BackupFilter(FilterConfig(recovery=False))
    res = off.filter(X, U_DES, [WALL, PERSON], 0)
    assert res.fallback is Fallback.BEST_FLOW and not res.feasible
    best = int(np.argmax([d.min_h for d in res.backups]))
    assert res.backup == best
    np.testing.assert_allclose(res.u, off.backup_input(X, [WALL, PERSON], best))


def test_an_obstacle_that_contains_x_is_still_the_best_flow(filt):
    inside = Obstacle(X[0] + 0.1, X[1], radius=0.5)  # x inside it
    res = filt.filter(X, U_DES, [WALL, PERSON, inside], 0)
    assert res.h < 0 and res.fallback is Fallback.BEST_FLOW


def test_recovery_must_be_a_bool():
    with pytest.raises(TypeError, match="FilterConfig.recovery must be true or false"):
        FilterConfig(recovery="yes")
    assert FilterConfig.from_dict({"recovery": False}).recovery is False

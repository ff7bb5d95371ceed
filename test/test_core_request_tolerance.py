"""FilterConfig.request_tolerance: the requested backup's input only while it costs the driver little more than
least intervention (mbcbf.supervisor).  Checked against a brute force over every backup's QP."""
import math

import numpy as np
import pytest
from test_core_closed_loop import episode, random_scene

from mbcbf import LEAST_INTERVENTION, BackupFilter, FilterConfig, Supervisor
from mbcbf.obstacles import as_packed
from mbcbf.reasons import Fallback


def objective(u, u_des, w=(1.0, 0.02)):
    return w[0] * (u[0] - u_des[0]) ** 2 + w[1] * (u[1] - u_des[1]) ** 2


def cases(n, seed=3):
    """Random scenes, states near the obstacles and commands into them, with a request."""
    rng = np.random.default_rng(seed)
    for _ in range(n):
        obs = random_scene(rng)
        o = obs[0]
        r, a = rng.uniform(0.1, 1.5), rng.uniform(-math.pi, math.pi)
        x = np.array([o.x + (o.radius + r) * math.cos(a), o.y + (o.radius + r) * math.sin(a),
                      rng.uniform(-math.pi, math.pi)])
        yield x, rng.uniform([-1.2, -2.0], [1.2, 2.0]), obs, int(rng.integers(3))


def brute_force(filt, x, u_des, obs, request, tolerance):
    """(backup, u) by the rule written out: every C_E-holding evasive backup's QP, the request kept within the
    tolerance of the smallest objective; None where no evasive backup holds (the filter's fallbacks decide)."""
    solved = {}
    for i in range(3):
        d = filt.diagnose(x, as_packed(obs), i)
        if d.in_ce:
            sol = filt.solve(d, u_des)
            if sol.solved:
                solved[i] = sol.u
    if not solved:
        return None
    best = min(solved, key=lambda i: objective(solved[i], u_des))
    if request in solved and objective(solved[request], u_des) <= objective(solved[best], u_des) + tolerance:
        return request, solved[request]
    return best, solved[best]


@pytest.mark.parametrize("tolerance", [1e-9, 0.02, 0.2, 1e9])
def test_the_choice_matches_the_rule_written_out(tolerance):
    filt = BackupFilter(FilterConfig(request_tolerance=tolerance))
    checked = kept = 0
    for x, u_des, obs, request in cases(150):
        want = brute_force(filt, x, u_des, obs, request, tolerance)
        res = Supervisor(filt, unblock=False).step(x, u_des, obs, request)
        assert res.requested == request
        if want is None:
            continue
        checked += 1
        backup, u = want
        if res.backup != backup:  # only a tie of objectives may pick another backup
            assert objective(res.u, u_des) == pytest.approx(objective(u, u_des), abs=1e-9)
        else:
            np.testing.assert_allclose(res.u, u, atol=1e-9)
        kept += res.backup == request
        assert res.fallback is (Fallback.NONE if res.backup == request else Fallback.OTHER_BACKUP)
    assert checked >= 100
    if tolerance <= 1e-9:
        assert kept < 0.9 * checked  # the scenes do make the request cost more than least intervention
    if tolerance >= 1e9:
        assert kept > 0.9 * checked  # and most requests are kept when cost does not count


def test_an_unlimited_tolerance_gives_the_request_first_filter_where_the_request_holds():
    tolerant = BackupFilter(FilterConfig(request_tolerance=1e9))
    plain = BackupFilter(FilterConfig())
    same = 0
    for x, u_des, obs, request in cases(120, seed=5):
        a = Supervisor(tolerant, unblock=False).step(x, u_des, obs, request)
        b = Supervisor(plain, unblock=False, initial=request).step(x, u_des, obs, request)
        if b.fallback is Fallback.NONE:
            same += 1
            assert a.backup == b.backup == request
            np.testing.assert_allclose(a.u, b.u, atol=1e-9)
    assert same >= 60


def test_a_zero_tolerance_is_the_request_first_filter():
    """The default (0) takes the old path: the same results as a supervisor without the key, step by step."""
    filt = BackupFilter(FilterConfig())
    assert filt.config.request_tolerance == 0.0
    for x, u_des, obs, request in cases(40, seed=7):
        a = Supervisor(filt, unblock=False, initial=1).step(x, u_des, obs, request)
        b = filt.filter(x, u_des, obs, request, prefer=1)
        assert (a.backup, a.fallback) == (b.backup, b.fallback)
        np.testing.assert_array_equal(a.u, b.u)


def test_least_intervention_requests_and_no_obstacles_are_unchanged():
    filt = BackupFilter(FilterConfig(request_tolerance=0.05))
    x, u_des, obs, _ = next(cases(1, seed=11))
    a = Supervisor(filt).step(x, u_des, obs, LEAST_INTERVENTION)
    b = filt.least_intervention(x, u_des, obs)
    assert a.backup == b.backup
    np.testing.assert_array_equal(a.u, b.u)
    free = Supervisor(filt).step(x, u_des, [], 2)
    assert free.fallback is Fallback.NO_OBSTACLES and free.requested == free.backup == 2
    np.testing.assert_array_equal(free.u, np.clip(u_des, [-1.0, -1.5], [1.0, 1.5]))


def test_closed_loops_stay_safe_with_a_tolerance():
    """The closed loops of test_core_closed_loop (adversarial drivers, random requests) with the tolerance on."""
    filt = BackupFilter(FilterConfig(request_tolerance=0.05))
    rng = np.random.default_rng(21)
    for _ in range(12):
        min_h, _ = episode(filt, rng)
        assert min_h >= -1e-3


@pytest.mark.parametrize("bad", [-0.1, math.nan, math.inf])
def test_a_bad_tolerance_is_refused_by_name(bad):
    with pytest.raises(ValueError, match="request_tolerance"):
        FilterConfig(request_tolerance=bad)
    with pytest.raises(TypeError, match="request_tolerance"):
        FilterConfig(request_tolerance="0.1")

"""BackupFilter and Supervisor behaviour: pass-through when safe, fallbacks, bad input."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor, barrier
from mbcbf.reasons import Fallback

CONE = [Obstacle(3.0, 0.0, radius=0.6)]


def test_no_active_constraint_gives_u_des(filt):
    res = filt.filter([-6.0, 0.0, math.pi], [0.5, 0.2], CONE, 0)  # far away, driving away
    assert res.feasible and res.fallback is Fallback.NONE
    np.testing.assert_allclose(res.u, [0.5, 0.2], atol=1e-9)
    assert res.intervention == pytest.approx(0.0, abs=1e-9)
    assert res.h == pytest.approx(barrier([-6.0, 0.0, 0.0], CONE))


def test_driving_at_the_cone_is_slowed(filt):
    res = filt.filter([1.6, 0.3, 0.0], [1.0, 0.0], CONE, 0)
    assert res.feasible and res.backup == 0
    assert res.intervention > 0.05
    assert len(res.active) >= 1


def test_inputs_never_exceed_bounds(filt, rng):
    for _ in range(100):
        x = [rng.uniform(0.0, 2.5), rng.uniform(-1.5, 1.5), rng.uniform(-4, 4)]
        res = filt.filter(x, rng.uniform(-5, 5, size=2), CONE, int(rng.integers(3)))
        assert abs(res.u[0]) <= 1.0 + 1e-9 and abs(res.u[1]) <= 1.5 + 1e-9


def test_heading_at_the_centre_is_not_in_ce0_and_another_backup_is_used(filt):
    """Pitfall: n.r = 0, so k_b0 never turns and its flow runs into the cone."""
    x = [1.8, 0.0, 0.0]  # 0.6 m from the cone's edge, pointing at its centre
    assert not filt.in_backup_set(x, CONE, 0)
    res = filt.filter(x, [1.0, 0.0], CONE, 0)
    assert res.backup != 0 and res.fallback in (Fallback.OTHER_BACKUP, Fallback.BACKUP_INPUT)
    assert filt.in_backup_set(x, CONE, res.backup)
    assert res.u[0] < 1.0  # never the desired command unfiltered


def test_no_backup_set_holds_x_applies_the_best_flow(filt):
    x = [1.5, 0.0, 0.0]
    charging = [Obstacle(3.0, 0.0, vx=-1.5, radius=0.6)]  # faster than v_max: nothing escapes it
    res = filt.filter(x, [1.0, 0.0], charging, 0)
    assert not any(d.in_ce for d in res.backups)
    assert res.fallback is Fallback.BEST_FLOW and not res.feasible
    best = int(np.argmax([d.min_h for d in res.backups]))
    assert res.backup == best
    np.testing.assert_allclose(res.u, filt.backup_input(x, charging, best))


def test_inside_an_obstacle_drives_out(filt):
    x = np.array([2.8, 0.1, 0.5])
    res = filt.filter(x, [1.0, 0.0], CONE, 1)
    assert res.h < 0 and res.fallback is Fallback.BEST_FLOW
    v, w = res.u
    moved = x + 0.05 * np.array([v * math.cos(x[2]), v * math.sin(x[2]), w])
    assert barrier(moved, CONE) > res.h


def test_no_obstacles_is_clipped_u_des(filt):
    res = filt.filter([0, 0, 0], [3.0, -0.2], [], 2)
    assert res.fallback is Fallback.NO_OBSTACLES and res.h == math.inf
    np.testing.assert_allclose(res.u, [1.0, -0.2])
    assert filt.in_backup_set([0, 0, 0], [], 1)


@pytest.mark.parametrize("state,u_des,backup", [  # backup 4: out of range for the four backups
    ([np.nan, 0, 0], [0, 0], 0), ([0, np.inf, 0], [0, 0], 0), ([0, 0], [0, 0], 0),
    ([0, 0, 0], [np.nan, 0], 0), ([0, 0, 0], [0, -np.inf], 0), ([0, 0, 0], [0, 0], 4), ([0, 0, 0], [0, 0], -1),
    ([0, 0, 0], [0, 0], True),
])
def test_bad_input_raises(filt, state, u_des, backup):
    with pytest.raises(ValueError):
        filt.filter(state, u_des, CONE, backup)


def test_bad_obstacles_raise():
    with pytest.raises(ValueError, match="radius"):
        Obstacle(0, 0, radius=-1)
    with pytest.raises(ValueError, match="finite"):
        Obstacle(np.nan, 0)


@pytest.mark.parametrize("kwargs,match", [
    ({"v_max": 0}, "v_max"), ({"w_max": -1}, "w_max"), ({"eps": float("nan")}, "eps"),
    ({"n_samples": 0}, "n_samples"), ({"n_samples": 2.5}, "n_samples"), ({"horizon": float("inf")}, "horizon"),
    ({"alpha": "1"}, "alpha"), ({"membership_tol": -1.0}, "membership_tol"),
])
def test_bad_config_raises(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        FilterConfig(**kwargs)


def test_config_yaml_matches_defaults_and_rejects_unknown_keys(tmp_path):
    assert FilterConfig.from_yaml("config/default.yaml") == FilterConfig()
    bad = tmp_path / "bad.yaml"
    bad.write_text("filter:\n  v_maxx: 1.0\n")
    with pytest.raises(ValueError, match="v_maxx"):
        FilterConfig.from_yaml(str(bad))


def test_config_changes_the_bounds():
    f = BackupFilter(FilterConfig(v_max=0.5, w_max=0.5))
    res = f.filter([-5, 0, math.pi], [1.0, 1.0], CONE, 0)
    np.testing.assert_allclose(res.u, [0.5, 0.5], atol=1e-9)


def test_supervisor_switches_only_into_a_backup_set(filt):
    sup = Supervisor(filt, initial=1)
    x = [1.8, 0.0, 0.0]  # not in C_E^0 (pointing at the centre)
    res = sup.step(x, [0.3, 0.0], CONE, request=0)
    assert sup.active != 0 and res.requested == 0
    x_ok = [1.8, 0.5, 0.6]  # turned away: C_E^0 holds it
    assert filt.in_backup_set(x_ok, CONE, 0)
    sup.step(x_ok, [0.3, 0.0], CONE, request=0)
    assert sup.active == 0
    sup.step(x_ok, [0.3, 0.0], CONE, request=None)
    assert sup.active == 0


def test_least_intervention_picks_the_smallest_change(filt):
    x, u_des = [1.6, 0.4, 0.3], [1.0, 0.0]
    res = filt.least_intervention(x, u_des, CONE)
    others = [filt.filter(x, u_des, CONE, i) for i in range(3)]
    w = np.array(filt.config.input_weight)  # the QP objective (u - u_des)^T W (u - u_des)
    cost = lambda r: float(w @ (r.u - u_des) ** 2)  # noqa: E731
    best = min(cost(r) for r in others if r.feasible and r.fallback is Fallback.NONE)
    assert cost(res) == pytest.approx(best, abs=1e-9)


def test_diagnostics_are_complete(filt):
    res = filt.filter([0.5, 0.5, 0.2], [0.8, 0.1], CONE + [Obstacle(1.0, 3.0, vx=0.1, radius=0.5)], 0)
    assert len(res.backups) == filt.n_backups == len(FilterConfig().backups)
    for d in res.backups:
        assert d.flow.shape == (61, 3)
        assert d.G.shape == (2 * 61 + 1, 2)
        assert d.in_ce == (d.min_h >= -1e-4 and d.h_b >= -1e-4)
    assert res.solve_time > 0 and res.qp_status

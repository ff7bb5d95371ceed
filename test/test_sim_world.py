"""The simulated plant against reference integrations."""
import math

import numpy as np
import pytest

from mbcbf.geometry import wrap_angle
from mbcbf.plant import unicycle_step
from mbcbf.sim import SimConfig, World


def rk4_unicycle(x, v, w, dt, n=2000):
    """Reference: RK4 with n steps of x' = v cos, y' = v sin, theta' = w (inputs as functions of time)."""
    x = np.array(x, dtype=float)
    h = dt / n
    for k in range(n):
        def f(s, tt):
            return np.array([v(tt) * math.cos(s[2]), v(tt) * math.sin(s[2]), w(tt)])
        t = k * h
        k1 = f(x, t)
        k2 = f(x + 0.5 * h * k1, t + 0.5 * h)
        k3 = f(x + 0.5 * h * k2, t + 0.5 * h)
        k4 = f(x + h * k3, t + h)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


@pytest.mark.parametrize("v,w", [(1.0, 0.0), (0.7, 1.5), (-0.5, -1.2), (0.0, 1.0), (0.9, 1e-12)])
def test_arc_is_exact(v, w):
    x0 = np.array([0.3, -0.2, 0.8])
    ref = rk4_unicycle(x0, lambda t: v, lambda t: w, 0.4)
    np.testing.assert_allclose(unicycle_step(x0, (v, w), 0.4), ref, atol=1e-10)


def test_world_step_without_lag_equals_one_arc_and_wraps():
    world = World((0.0, 0.0, 3.0), dt=0.02, config=SimConfig(substeps=7))
    for _ in range(50):
        world.step((0.8, 1.5))
    ref = np.array([0.0, 0.0, 3.0])
    for _ in range(50):
        ref = unicycle_step(ref, (0.8, 1.5), 0.02)
    np.testing.assert_allclose(world.state[:2], ref[:2], atol=1e-12)
    assert world.state[2] == pytest.approx(wrap_angle(ref[2]))
    assert -math.pi <= world.state[2] < math.pi


def test_actuation_lag_follows_first_order_response():
    tau, dt = 0.3, 0.02
    world = World((0.0, 0.0, 0.0), dt=dt, config=SimConfig(actuation_lag=tau, substeps=10))
    for _ in range(25):  # 0.5 s
        world.step((1.0, 0.0))
    assert world.u_applied[0] == pytest.approx(1.0 - math.exp(-0.5 / tau), rel=1e-9)
    # distance = integral of 1 - exp(-t/tau) = t - tau (1 - exp(-t/tau))
    assert world.state[0] == pytest.approx(0.5 - tau * (1.0 - math.exp(-0.5 / tau)), rel=1e-9)


def test_odometry_noise_off_by_default_and_seeded_when_on():
    assert np.array_equal(World((1.0, 2.0, 0.5), 0.02).measure(), [1.0, 2.0, 0.5])
    cfg = SimConfig(odom_noise_xy=0.05, odom_noise_theta=0.01)
    a = World((1.0, 2.0, 0.5), 0.02, cfg, np.random.default_rng(3))
    b = World((1.0, 2.0, 0.5), 0.02, cfg, np.random.default_rng(3))
    za, zb = a.measure(), b.measure()
    assert np.array_equal(za, zb) and not np.array_equal(za, a.state)
    zs = np.array([a.measure() for _ in range(4000)])
    assert np.std(zs[:, 0]) == pytest.approx(0.05, rel=0.1)
    assert np.array_equal(a.state, [1.0, 2.0, 0.5])  # the true state is untouched


@pytest.mark.parametrize("bad", [(1.0, float("nan")), (1.0,), "fast"])
def test_bad_command_is_rejected(bad):
    with pytest.raises(ValueError):
        World((0.0, 0.0, 0.0), 0.02).step(bad)


def test_bad_config_is_rejected():
    with pytest.raises(ValueError, match="substeps"):
        SimConfig(substeps=0)
    with pytest.raises(ValueError, match="actuation_lag"):
        SimConfig(actuation_lag=-1.0)
    with pytest.raises(ValueError, match="unknown SimConfig keys"):
        SimConfig.from_dict({"lag": 0.1})

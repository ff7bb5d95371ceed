"""training.time_stretch: a window replayed in slow motion (mbcbf.intention.training.train._Stretch) against
the features of the same drive made by a slower driver in a slower world (mbcbf.intention.features)."""
import math

import numpy as np
import pytest
import torch

from mbcbf.intention.config import FeatureConfig, TrainConfig
from mbcbf.intention.features import features
from mbcbf.intention.training.dataset import normalisation
from mbcbf.intention.training.train import _Stretch
from mbcbf.obstacles import Obstacle

RATE, STEPS = 10.0, 15
FEAT = FeatureConfig(obstacle_point="edge")  # config/intention.yaml's, which time_stretch needs


def _window(speed: float, t_end: float, v=0.8, w=0.25, obstacle=(3.0, 0.6, -0.1, 0.05, 0.5)):
    """The 15 feature steps ending at t_end of a unicycle holding (v, w) * speed from the origin, beside a
    disc moving at its velocity * speed: the world played at ``speed``."""
    ox, oy, ovx, ovy, r = obstacle
    rows = []
    for j in range(STEPS):
        t = t_end - (STEPS - 1 - j) / RATE
        vs, ws = v * speed, w * speed
        th = ws * t
        x, y = (vs / ws) * math.sin(th), (vs / ws) * (1.0 - math.cos(th))
        vel = [vs * math.cos(th), vs * math.sin(th), 0.0, ws]
        disc = Obstacle(ox + ovx * speed * t, oy + ovy * speed * t, ovx * speed, ovy * speed, r)
        rows.append(features([x, y, 0.0, th], vel, [vs, ws], [disc], FEAT))
    return np.array(rows)


def _stretched(window: np.ndarray, k: float, stats: np.ndarray) -> np.ndarray:
    mean, std = normalisation(stats)
    st = _Stretch(mean, std)
    xn = torch.from_numpy(((window - mean) / std).astype(np.float32))[None]
    out = st(xn, torch.tensor([k], dtype=torch.float32))[0].numpy().astype(np.float64)
    return np.where(np.isfinite(std), out * np.where(np.isfinite(std), std, 1.0) + mean, 0.0)


STILL, MOVING = (3.0, 0.6, 0.0, 0.0, 0.5), (3.0, 0.6, -0.1, 0.05, 0.5)


@pytest.mark.parametrize("k", [1.25, 1.6])
@pytest.mark.parametrize("obstacle, goal_tol", [(STILL, 2e-3), (MOVING, 0.06)])
def test_slow_motion_matches_the_slower_world(k, obstacle, goal_tol):
    t_end = 2.5
    fast = _window(1.0, t_end, obstacle=obstacle)
    slow = _window(1.0 / k, t_end * k, obstacle=obstacle)  # the same place, reached by the slower world k times later
    stats = np.concatenate([_window(1.0, t, obstacle=obstacle)[None] for t in (1.6, 2.5, 3.4)] +
                           [_window(0.7, t, obstacle=obstacle)[None] for t in (2.0, 3.0)])
    got = _stretched(fast, k, stats)
    live = np.isfinite(normalisation(stats)[1])
    err = np.abs(got - slow)[:, live]
    plain = np.abs(fast - slow)[:, live]  # the unstretched window, as a yardstick the check must beat
    # positions and bearing (interpolated on a 0.1 s grid of a curved, moving scene): millimetres
    assert err[:, :4].max() < 5e-3, err[:, :4].max()
    names = ("x", "y", "z", "theta", "xdot", "ydot", "zdot", "thetadot", "v_des", "w_des", "h", "h_goal")
    cols = [n for n, on in zip(names, live) if on]
    for name in ("xdot", "thetadot", "v_des", "w_des", "h"):
        c = cols.index(name)
        assert err[:, c].max() < 5e-3, (name, err[:, c].max())
        assert plain[:, c].max() > 10 * max(err[:, c].max(), 1e-4), name  # the stretch is what makes them agree
    # h(x_g) from the disc through the edge point: exact for a still disc; a moving one (0.11 m/s, whose motion
    # the features do not hold) centimetres off, under two thirds of the unstretched window's error
    c = cols.index("h_goal")
    assert err[:, c].max() < goal_tol, err[:, c].max()
    assert plain[:, c].max() > 1.5 * err[:, c].max()


def test_k_one_is_the_identity_and_the_bearing_wraps():
    win = _window(1.0, 2.5)
    win[:, 3] = np.linspace(3.0, 3.0 + 0.6, STEPS)
    win[:, 3] = np.arctan2(np.sin(win[:, 3]), np.cos(win[:, 3]))  # crosses +-pi
    stats = np.concatenate([win[None], _window(0.7, 3.0)[None]])
    assert np.allclose(_stretched(win, 1.0, stats), np.where(np.isfinite(normalisation(stats)[1]), win, 0.0),
                       atol=1e-5)
    got = _stretched(win, 1.5, stats)[:, 3]
    # along the shorter arc: the window's last 0.93 s, 3.2 .. 3.6 rad wrapped to (-pi, pi], never near 0
    arc = np.mod(got - 3.0, 2.0 * np.pi)
    assert np.all((arc > 0.2 - 1e-4) & (arc < 0.6 + 1e-4)), got
    assert np.all(np.abs(got) <= np.pi)


@pytest.mark.parametrize("bad", [0.9, float("nan"), True, "2"])
def test_time_stretch_below_one_is_refused(bad):
    with pytest.raises(ValueError, match="time_stretch"):
        TrainConfig(time_stretch=bad)

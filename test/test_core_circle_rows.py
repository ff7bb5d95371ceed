"""A row at the current state for every footprint circle besides each obstacle's nearest (mbcbf.flow.circle_rows,
added by BackupFilter.diagnose; filter.circle_lead): the rows against finite differences of each circle's h, and
the closed loop they exist for -- a turn in place beside a stool that sits between two of the GVR-Bot's circles."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Supervisor
from mbcbf.flow import circle_rows
from mbcbf.footprint import GVR_BOT
from mbcbf.obstacles import Obstacle, Segment, as_packed, circle_h
from mbcbf.plant import unicycle, unicycle_step


def _circle_hs(x, obs, params, t=0.0):
    """h_kj of every (obstacle j, circle k) pair at pose x and time t, shape (n_obs, K)."""
    X = np.array([x[0], x[1], x[2], t])
    c, s = math.cos(x[2]), math.sin(x[2])
    return np.array([[circle_h(X, c, s, obs, params, j, k)[0] for k in range(3)] for j in range(obs.shape[0])])


def _rows(filt, x, obs):
    xdot, G = np.zeros(3), np.zeros((3, 2))
    unicycle(x, np.zeros(2), xdot, np.zeros((3, 3)), G)
    X = np.array([x[0], x[1], x[2], 0.0])
    return circle_rows(xdot, G, X, np.eye(4), obs, filt._params, filt.config.alpha, filt.config.circle_lead)


def test_each_row_is_its_circles_cbf_condition_against_finite_differences():
    """Row (j, k) reads dh_kj/dt >= -alpha h_k*j - (h_kj - h_k*j) / lead (k* the nearest circle): its left side
    checked for random poses and inputs against a central difference of h_kj along the exact unicycle step and the
    obstacles' own motion."""
    filt = BackupFilter(FilterConfig(footprint=GVR_BOT))
    rng = np.random.default_rng(4)
    obs = as_packed([Obstacle(0.9, 0.7, radius=0.1), Obstacle(-0.6, -0.9, radius=0.2, vx=0.3, vy=0.4),
                     Segment(-1.5, 1.2, 1.5, 1.0, margin=0.05)])
    eps = 1e-6
    for _ in range(20):
        x = np.array([*rng.uniform(-0.3, 0.3, 2), rng.uniform(-math.pi, math.pi)])
        u = rng.uniform([-1.0, -1.5], [1.0, 1.5])
        G, b = _rows(filt, x, obs)
        hs = _circle_hs(x, obs, filt._params)
        near = np.argmin(hs, axis=1)
        assert G.shape == (2 * obs.shape[0], 2)
        dh = (_circle_hs(unicycle_step(x, u, eps), obs, filt._params, eps)
              - _circle_hs(unicycle_step(x, u, -eps), obs, filt._params, -eps)) / (2 * eps)
        row, c = 0, filt.config
        for j in range(obs.shape[0]):
            h_near = hs[j, near[j]]
            for k in range(3):
                if k == near[j]:
                    continue
                allowed = c.alpha * h_near + (hs[j, k] - h_near) / c.circle_lead
                assert G[row] @ u - b[row] == pytest.approx(dh[j, k] + allowed, abs=1e-5)
                row += 1


def test_circle_lead_is_checked():
    with pytest.raises(ValueError, match="circle_lead"):
        FilterConfig(footprint=GVR_BOT, circle_lead=0.0)


def test_no_rows_for_the_point_robot():
    filt = BackupFilter(FilterConfig())
    G, b = _rows(filt, np.zeros(3), as_packed([Obstacle(1.0, 0.0, radius=0.3)]))
    assert G.shape == (0, 2) and b.shape == (0,)


STOOL = [Obstacle(0.12, 0.332, radius=0.05)]  # beside the left side, nearer the middle circle than the front one


def _turn_in_place(with_rows: bool, steps: int = 100):
    """min over the closed loop of every circle's h, and the heading turned: a driver holding a full turn in place
    (w = 1.5) with the stool beside the robot's side between its middle and front circles."""
    filt = BackupFilter(FilterConfig(footprint=GVR_BOT))
    if not with_rows:
        filt._circles = 1  # the filter as it was: one row per obstacle, for its nearest circle
    sup, x = Supervisor(filt), np.zeros(3)
    obs = as_packed(STOOL)
    h0 = _circle_hs(x, obs, filt._params)[0]
    assert np.argmin(h0) == 1 and 0.0 < h0[1] < h0[2] < 0.06  # the middle circle is the nearest, the front close
    lowest = math.inf
    for k in range(steps):
        res = sup.step(x, [0.0, 1.5], STOOL, None, t=0.02 * k)
        x = unicycle_step(x, res.u, 0.02)
        lowest = min(lowest, float(_circle_hs(x, obs, filt._params).min()))
    return lowest, x[2]


def test_closed_loop_a_turn_beside_a_stool_between_two_circles_keeps_every_circle_clear():
    """The middle circle's row does not see the turn (its offset is 0), so alone it allows the full turn that swings
    the front circle into the stool; with every circle's row h stays >= 0."""
    before, _ = _turn_in_place(with_rows=False)
    after, turned = _turn_in_place(with_rows=True)
    print(f"min h beside the stool: {before:.4f} m with the nearest circle's rows only, {after:.4f} m with every "
          f"circle's; turned {turned:.2f} rad")
    assert before < -1e-3  # the defect the rows remove (the front circle enters the margin)
    assert after >= -1e-4

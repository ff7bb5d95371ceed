"""Backup flows, controller Jacobians and sensitivities against references."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mbcbf import Obstacle
from mbcbf.backups import DEFAULT_BACKUPS
from mbcbf.flow import backup_flow, constraint_rows
from mbcbf.footprint import GVR_BOT, Footprint, kernel_params
from mbcbf.obstacles import nearest_point, pack
from mbcbf.plant import UNICYCLE

PARAMS = np.array([1.0, 1.5, 0.1])  # the point robot
# the point robot, and a multi-circle footprint (h depends on theta: the controllers' and sets' theta terms)
FOOTPRINTS = {"point": PARAMS, "gvr": kernel_params(1.0, 1.5, 0.1, GVR_BOT)}
SCENES = {
    "static": pack([Obstacle(3.0, 0.4, radius=0.6)]),
    "moving": pack([Obstacle(3.0, 0.4, vx=-0.2, vy=0.1, radius=0.6)]),
    "two": pack([Obstacle(3.0, 0.4, radius=0.6), Obstacle(1.0, 2.5, vx=0.1, vy=-0.15, radius=0.5)]),
}
STATES = [np.array([0.0, 0.0, 0.3]), np.array([1.2, -0.5, 2.0]), np.array([0.5, 1.0, -1.2])]
# more states for the footprint's flows, along which the nearest circle must not switch: heading away, side-on
MORE_STATES = [np.array([0.0, 0.0, 3.0]), np.array([1.0, -1.0, -1.9]), np.array([0.5, 1.2, 1.8]),
               np.array([-0.5, 0.3, -2.6])]


def control(bk, X, obs, params=PARAMS):
    u, du = np.zeros(2), np.zeros((2, 4))
    bk.control(np.asarray(X, dtype=float), obs, params, u, du)
    return u, du


def flow(bk, x, obs, horizon=3.0, n=60, params=PARAMS):
    return backup_flow(UNICYCLE.dynamics, bk.control, np.asarray(x, dtype=float), obs, params, horizon, n)


def nearest_circle_switches(phi, obs, params):
    """Whether the nearest footprint circle switches along the flow (there n, hence k_b, jumps)."""
    if len(params) == 3:
        return False
    fp = Footprint(tuple((params[4 + 2 * i], params[5 + 2 * i]) for i in range(int(params[3]))))
    return len({nearest_point(X[:3], obs, X[3], fp).circle for X in phi}) > 1


def fd_jacobian(fun, X, eps=1e-6):
    X = np.asarray(X, dtype=float)
    cols = []
    for k in range(X.size):
        e = np.zeros_like(X)
        e[k] = eps
        cols.append((fun(X + e) - fun(X - e)) / (2 * eps))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_controller_jacobian_matches_finite_differences(bk, scene, fp):
    obs, params = SCENES[scene], FOOTPRINTS[fp]
    for x in STATES:
        X = np.append(x, 0.7)
        _, du = control(bk, X, obs, params)
        np.testing.assert_allclose(du, fd_jacobian(lambda z: control(bk, z, obs, params)[0], X), atol=1e-6)


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_backup_set_gradient_matches_finite_differences(bk, scene, fp):
    obs, params = SCENES[scene], FOOTPRINTS[fp]

    def hb(z):
        return np.array([bk.backup_set(z, obs, params, np.zeros(4))])

    for x in STATES:
        X = np.append(x, 0.7)
        grad = np.zeros(4)
        bk.backup_set(X, obs, params, grad)
        np.testing.assert_allclose(grad, fd_jacobian(hb, X)[0], atol=1e-6)


def test_paper_backup_sets_static():
    """h_0 = n.(q v_max), h_1 = |p - p_o| - R, h_2 = -h_0 for a static obstacle (paper's formulas)."""
    obs = SCENES["static"]
    X = np.array([1.0, -0.5, 0.8, 0.0])
    n = (X[:2] - obs[0, :2]) / np.linalg.norm(X[:2] - obs[0, :2])
    q = np.array([np.cos(X[2]), np.sin(X[2])])
    h = [bk.backup_set(X, obs, PARAMS, np.zeros(4)) for bk in DEFAULT_BACKUPS]
    assert h[0] == pytest.approx(n @ q * PARAMS[0])
    assert h[1] == pytest.approx(np.linalg.norm(X[:2] - obs[0, :2]) - obs[0, 4])
    assert h[2] == pytest.approx(-h[0])
    u0, u2 = control(DEFAULT_BACKUPS[0], X, obs)[0], control(DEFAULT_BACKUPS[2], X, obs)[0]
    r = np.array([-np.sin(X[2]), np.cos(X[2])])
    np.testing.assert_allclose(u0, [1.0, 1.5 * np.tanh(n @ r / 0.1)])
    np.testing.assert_allclose(u2, -u0)


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("scene", ["static", "moving"])  # one obstacle: the nearest never switches
def test_flow_matches_solve_ivp(bk, scene):
    obs = SCENES[scene]
    x0 = STATES[0]
    phi, _ = flow(bk, x0, obs)

    def rhs(t, X):
        u, _ = control(bk, X, obs)
        return [np.cos(X[2]) * u[0], np.sin(X[2]) * u[0], u[1], 1.0]

    ref = solve_ivp(rhs, (0, 3.0), np.append(x0, 0.0), t_eval=np.linspace(0, 3.0, 61), rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(phi, ref.y.T, atol=2e-4)


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_sensitivity_matches_finite_differences(bk, scene, fp):
    """S = dphi/dX at every sample, including the time column that moving obstacles need."""
    obs, params = SCENES[scene], FOOTPRINTS[fp]
    checked = 0
    for x in STATES + (MORE_STATES if fp != "point" else []):
        phi, sens = flow(bk, x, obs, params=params)
        if nearest_circle_switches(phi, obs, params):
            continue  # k_b jumps where the nearest circle switches: S is not the flow's derivative across it
        checked += 1
        fd = fd_jacobian(lambda z: flow(bk, z, obs, params=params)[0], x)  # (N+1, 4, 3)
        np.testing.assert_allclose(sens[:, :, :3], fd, atol=2e-5)

        def shifted(ds, x=x):  # starting at time ds == obstacles moved on by v_o ds (a disc: both end points)
            moved = obs.copy()
            moved[:, [0, 5]] += obs[:, 2:3] * ds[0]
            moved[:, [1, 6]] += obs[:, 3:4] * ds[0]
            phi = flow(bk, x, moved, params=params)[0]
            return phi[:, :3]

        fd_t = fd_jacobian(shifted, np.array([0.0]))[..., 0]
        np.testing.assert_allclose(sens[:, :3, 3], fd_t, atol=2e-5)
    assert checked >= 1


@pytest.mark.parametrize("bk", DEFAULT_BACKUPS, ids=lambda b: b.name)
@pytest.mark.parametrize("fp", FOOTPRINTS)
def test_constraint_rows_are_the_time_derivative_of_h_along_the_flow(bk, fp):
    """G u - b = d/dt h(phi(tau_i, x(t)), t) + alpha h, by finite differences in t."""
    obs, params = SCENES["two"], FOOTPRINTS[fp]
    u = np.array([0.4, -0.7])
    checked = 0
    for x in STATES + (MORE_STATES if fp != "point" else []):
        phi, sens = flow(bk, x, obs, params=params)
        if (fp == "point" and x is not STATES[1]) or nearest_circle_switches(phi, obs, params):
            continue  # the point robot: the original case; the footprint: a flow whose nearest circle never switches
        G, b, hs, hb = constraint_rows(UNICYCLE.dynamics, bk.backup_set, x, phi, sens, obs, params, 1.0, 1.0)
        xdot = np.array([np.cos(x[2]) * u[0], np.sin(x[2]) * u[0], u[1]])

        def h_rows(dt, x=x, xdot=xdot):
            moved = obs.copy()
            moved[:, [0, 5]] += obs[:, 2:3] * dt
            moved[:, [1, 6]] += obs[:, 3:4] * dt
            xs = x + dt * xdot
            p, s = flow(bk, xs, moved, params=params)
            return constraint_rows(UNICYCLE.dynamics, bk.backup_set, xs, p, s, moved, params, 1.0, 1.0)[2]

        dt = 1e-6
        hdot = (h_rows(dt) - h_rows(-dt)) / (2 * dt)
        np.testing.assert_allclose(G @ u - b, hdot + hs, atol=1e-5, rtol=1e-6)
        assert hb == hs[-1]
        checked += 1
    assert checked >= 1

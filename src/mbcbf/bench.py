"""``make bench``: timing figures of the filter step, beside a naive baseline in the same run.

A full step = all three backup flows with sensitivities, their C_E checks, and the QP for the
backup used (BackupFilter.filter); then the Supervisor's step, which adds the anti-blocking law
(extra QP solves while the driver is blocked).  The naive baseline does the same with scipy's solve_ivp on
state plus sensitivity (per backup) and a fresh OSQP workspace each step.  Then the area
benchmarks (simulation, intention, ROS latency) that exist are run too.  Figures are printed,
never asserted: the machine is shared, so compare the ratio, measured side by side.
"""
import importlib
import math
import time

import numpy as np
import osqp
from scipy import sparse
from scipy.integrate import solve_ivp

from . import BackupFilter, FilterConfig, Obstacle, Supervisor
from .obstacles import pack

AREA_BENCHES = ["mbcbf.sim.bench", "mbcbf.intention.bench", "mbcbf.ros.bench", "mbcbf.perception.bench"]


def trajectory(filt, n=1500):
    """States of a closed-loop run that keeps the filter busy (driving at and around a cone)."""
    obs = [Obstacle(3.0, 0.2, radius=0.6), Obstacle(0.5, 3.0, vx=0.1, vy=-0.05, radius=0.5)]
    sup, x, out = Supervisor(filt), np.array([0.0, 0.0, 0.0]), []
    for k in range(n):
        t = k / 50.0
        now = [o.at(t) for o in obs]
        u_des = np.array([1.0, 0.8 * math.sin(0.4 * t)])
        out.append((x.copy(), u_des, now, k // 250 % 3))
        res = sup.step(x, u_des, now, request=k // 250 % 3)
        v, w = res.u
        x = x + 0.02 * np.array([v * math.cos(x[2]), v * math.sin(x[2]), w])
    return out


def naive_step(filt, x, u_des, obstacles, backup):
    """The same step with solve_ivp (RK45) on (phi, S) and a fresh OSQP; stiff near k_b0's bifurcation."""
    c, obs = filt.config, pack(obstacles)
    params = np.array([c.v_max, c.w_max, c.eps])
    taus = np.linspace(0.0, c.horizon, c.n_samples + 1)
    rows = []
    for bk in filt.backups:
        def rhs(t, z, bk=bk):
            X, S = z[:4], z[4:].reshape(4, 4)
            u, du = np.zeros(2), np.zeros((2, 4))
            bk.control(X, obs, params, u, du)
            g = np.array([[math.cos(X[2]), 0.0], [math.sin(X[2]), 0.0], [0.0, 1.0], [0.0, 0.0]])
            J = g @ du
            J[0, 2] -= math.sin(X[2]) * u[0]
            J[1, 2] += math.cos(X[2]) * u[0]
            return np.concatenate([g @ u + [0, 0, 0, 1], (J @ S).ravel()])

        z0 = np.concatenate([x, [0.0], np.eye(4).ravel()])
        sol = solve_ivp(rhs, (0.0, c.horizon), z0, t_eval=taus, rtol=1e-6, atol=1e-8)
        G, b = [], []
        g0 = np.array([[math.cos(x[2]), 0.0], [math.sin(x[2]), 0.0], [0.0, 1.0], [0.0, 0.0]])
        f0 = np.array([0.0, 0.0, 0.0, 1.0])
        for k in range(sol.y.shape[1]):
            X, S = sol.y[:4, k], sol.y[4:, k].reshape(4, 4)
            for o in obs:
                d = X[:2] - (o[:2] + o[2:4] * X[3])
                dist = np.linalg.norm(d)
                n = d / dist
                dh = np.array([n[0], n[1], 0.0, -(n @ o[2:4])])
                G.append(dh @ S @ g0)
                b.append(-c.alpha * (dist - o[4]) - dh @ S @ f0)
        grad = np.zeros(4)
        hb = bk.backup_set(sol.y[:4, -1].copy(), obs, params, grad)
        S = sol.y[4:, -1].reshape(4, 4)
        G.append(grad @ S @ g0)
        b.append(-c.alpha_b * hb - grad @ S @ f0)
        rows.append((np.array(G), np.array(b)))
    G, b = rows[backup]
    A = sparse.csc_matrix(np.vstack([G, np.eye(2)]))
    u_max = np.array([c.v_max, c.w_max])
    solver = osqp.OSQP()
    solver.setup(P=sparse.identity(2, format="csc"), q=-np.asarray(u_des), A=A,
                 l=np.concatenate([b, -u_max]), u=np.concatenate([np.full(len(b), 1e30), u_max]),
                 verbose=False, polishing=False, eps_abs=1e-7, eps_rel=1e-7)
    return solver.solve(raise_error=False).x


def stats(times):
    t = np.asarray(times) * 1e6
    return float(np.median(t)), float(np.percentile(t, 99))


def main():
    filt = BackupFilter(FilterConfig())
    steps = trajectory(filt)
    fast = []
    for x, u_des, obs, bk in steps:
        t0 = time.perf_counter()
        filt.filter(x, u_des, obs, bk)
        fast.append(time.perf_counter() - t0)
    naive = []
    for x, u_des, obs, bk in steps[::30]:
        t0 = time.perf_counter()
        naive_step(filt, x, u_des, obs, bk)
        naive.append(time.perf_counter() - t0)
    (fm, fp), (nm, npc) = stats(fast), stats(naive)
    print("filter step (3 backup flows + sensitivities, C_E checks, QP of the backup used), 2 obstacles")
    print(f"  mbcbf  : median {fm:9.1f} us   p99 {fp:9.1f} us   ({len(fast)} steps)")
    print(f"  naive  : median {nm:9.1f} us   p99 {npc:9.1f} us   ({len(naive)} steps; solve_ivp + fresh OSQP)")
    print(f"  ratio naive/mbcbf (median): {nm / fm:.0f}x")
    sup, full = Supervisor(filt), []
    for k, (x, u_des, obs, bk) in enumerate(steps):
        t0 = time.perf_counter()
        sup.step(x, u_des, obs, bk, t=k / 50.0)
        full.append(time.perf_counter() - t0)
    sm, sp = stats(full)
    print(f"  supervisor step (the same + the anti-blocking law): median {sm:9.1f} us   p99 {sp:9.1f} us   "
          f"(law acted on {sup.unblocks} of {len(full)} steps)")
    for name in AREA_BENCHES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name != name:
                raise
            print(f"{name}: not present")
            continue
        print(f"\n== {name}")
        mod.main()


if __name__ == "__main__":
    main()

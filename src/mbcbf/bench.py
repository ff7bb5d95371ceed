"""``make bench``: timing figures of the filter step, beside a naive baseline in the same run.

A full step = all three backup flows with sensitivities, their C_E checks, and the QP for the
backup used (BackupFilter.filter); then the Supervisor's step, which adds the anti-blocking law
(extra QP solves while the driver is blocked).  The naive baseline does the same with scipy's solve_ivp on
state plus sensitivity (per backup) and a fresh OSQP workspace each step.  Then the area
benchmarks (simulation, intention, ROS latency) that exist are run too.  Figures are printed,
never asserted: the machine is shared, so compare the ratio, measured side by side.
"""
import collections
import importlib
import math
import time

import numpy as np
import osqp
from scipy import sparse
from scipy.integrate import solve_ivp

from . import BackupFilter, FilterConfig, Obstacle, Supervisor
from .config import DEFAULT_FILTER_CONFIG, repo_path
from .footprint import GVR_BOT
from .obstacles import Segment, pack

# config/scene_building.yaml: what the building families, the building demo and a robot in a building run
# (the GVR-Bot footprint, the paper's three backups + stop + sidestep, terminal stop, the never-block law's extras)
BUILDING_PROFILE = ("config", "scene_building.yaml")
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
        res = sup.step(x, u_des, now, request=k // 250 % 3, t=t)  # the run's own clock: the never-block law's
        v, w = res.u                                                 # holds must not count the machine's speed
        x = x + 0.02 * np.array([v * math.cos(x[2]), v * math.sin(x[2]), w])
    return out


def building(margin: float, crowd: str = "lanes"):
    """40 wall segments (a 1.6 m corridor with a doorway, two rooms, three boxes) and 5 people, at t = 0;
    ``margin``: each wall's and box's clearance [m] (0.5 for the point robot, 0.05 beside a footprint).

    ``crowd``: "lanes" -- four walk along the corridor, from ahead and from behind, in lanes that together cover
    its width, one in the room: with the building profile's terminal set ("then stand safely", h_3) no pose in
    the corridor is safe to stand in, so its C_E is empty and nearly every step ends in fallback 5 (the
    filter's slowest path: every QP tried first); "beside" -- one walks at the robot in one lane, one ahead of it
    in the other, the same way, two in the room, one stands there: the profile's C_E holds the robot."""
    walls = []
    for y in (-0.8, 0.8):  # the corridor, 20 m in 2 m pieces, a 0.9 m doorway on the left at x = 8
        for x in range(-2, 18, 2):
            if y > 0 and x == 8:
                walls += [(x, y, x + 0.55, y), (x + 1.45, y, x + 2, y)]
            else:
                walls.append((x, y, x + 2, y))
    walls += [(8.55, 0.8, 8.55, 4.8), (9.45, 0.8, 9.45, 4.8), (8.55, 4.8, 5.0, 4.8), (9.45, 4.8, 13.0, 4.8),
              (5.0, 4.8, 5.0, 0.8), (13.0, 4.8, 13.0, 0.8)]  # a room through the door
    for cx, cy, w, d in ((6.0, 3.5, 0.8, 0.6), (11.5, 2.5, 1.2, 0.8), (4.0, -0.5, 0.5, 0.4)):  # boxes: their edges
        c = [(cx - w / 2, cy - d / 2), (cx + w / 2, cy - d / 2), (cx + w / 2, cy + d / 2), (cx - w / 2, cy + d / 2)]
        walls += [(*c[i], *c[(i + 1) % 4]) for i in range(4)]
    walls.append((-2.0, -0.8, -2.0, 0.8))  # the corridor's closed end behind the start
    assert len(walls) == 40, len(walls)
    r = margin + 0.25  # a person's own size 0.25 m
    if crowd == "lanes":
        people = [Obstacle(12.0, 0.3, vx=-0.5, radius=r), Obstacle(16.0, -0.3, vx=-0.3, radius=r),
                  Obstacle(9.0, 3.5, vx=0.2, vy=-0.1, radius=r), Obstacle(-1.0, 0.0, vx=0.4, radius=r),
                  Obstacle(20.0, 0.0, vx=-0.6, radius=r)]
    elif crowd == "beside":
        people = [Obstacle(14.0, 0.4, vx=-0.5, radius=r), Obstacle(2.0, -0.4, vx=0.3, radius=r),
                  Obstacle(9.0, 3.5, vx=0.2, vy=-0.1, radius=r), Obstacle(7.0, 2.5, vx=-0.1, vy=0.2, radius=r),
                  Obstacle(11.0, 1.8, radius=r)]
    else:
        raise ValueError(f"crowd must be 'lanes' or 'beside'; got {crowd!r}")
    return [Segment(*w, margin=margin) for w in walls], people


def building_trajectory(filt, margin, n=1500, crowd="lanes"):
    """States of a closed-loop run down the building's corridor, weaving into the walls, among the people."""
    walls, people = building(margin, crowd)
    sup, x, out = Supervisor(filt), np.array([0.0, 0.0, 0.0]), []
    for k in range(n):
        t = k / 50.0
        now = walls + [o.at(t) for o in people]
        u_des = np.array([0.8, 1.2 * math.sin(0.7 * t) - 1.0 * x[1]])
        out.append((x.copy(), u_des, now, k // 250 % 3))
        res = sup.step(x, u_des, now, request=k // 250 % 3, t=t)
        v, w = res.u
        x = x + 0.02 * np.array([v * math.cos(x[2]), v * math.sin(x[2]), w])
    return out


def timed_steps(filt, steps, paths=None):
    """The filter step's time along ``steps``; ``paths`` (a Counter) counts the path each step took: "QP" (the
    requested backup's) or the fallback's name (mbcbf.reasons.Fallback)."""
    times = []
    for x, u_des, obs, bk in steps:
        t0 = time.perf_counter()
        res = filt.filter(x, u_des, obs, bk)
        times.append(time.perf_counter() - t0)
        if paths is not None:
            paths[res.fallback.value or "QP"] += 1
    return times


def path_shares(paths) -> str:
    """'QP 43 %, other_backup 57 %': the steps' paths (timed_steps) as shares, largest first."""
    n = sum(paths.values())
    return ", ".join(f"{k} {100.0 * v / n:.0f} %" for k, v in paths.most_common())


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
    print("filter step, open field vs a building (40 wall segments + 5 people), side by side")
    rows = [("open field, 2 discs, point robot", filt, steps)]
    profile = FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path(*BUILDING_PROFILE))
    for label, margin, cfg, crowd in (
            ("building, point robot (margins 0.5 m)", 0.5, None, "lanes"),
            ("building, GVR-Bot footprint (margins 0.05 m)", 0.05, FilterConfig(footprint=GVR_BOT), "lanes"),
            ("building, the building profile (5 backups)", 0.05, profile, "lanes"),
            ("the same, people beside the robot's lanes", 0.05, profile, "beside")):
        bf = filt if cfg is None else BackupFilter(cfg)
        rows.append((label, bf, building_trajectory(bf, margin, crowd=crowd)))
    for label, bf, st in rows:
        timed_steps(bf, st[:20])  # warm the QP workspaces of this filter
        paths = collections.Counter()
        m, p = stats(timed_steps(bf, st, paths))
        x_end = st[-1][0]
        print(f"  {label:45s}: median {m:8.1f} us   p99 {p:8.1f} us   ({len(st)} steps, ends at x = {x_end[0]:.1f} m)")
        print(f"  {'':45s}  paths: {path_shares(paths)}")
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

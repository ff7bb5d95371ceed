"""k_b4: step aside, then stop -- the backup for a person walking toward the robot in a corridor.

k_b3 (stop and hold) is safe only where standing still is safe for all time: out of the lane of every person
who walks toward the robot.  In a corridor the robot is often in that lane when the person appears, and the
paper's three backups (turn away / straight away / turn toward and reverse at v_max for T) run into a wall.
k_b4 moves the robot out of the lane, slowly, and stops there:

    g = dh_3/dp_k       the direction in which standing becomes safer (mbcbf.backups.stop.h3_min: the normal
                        of the nearest wall, or of an approaching person's line, away from it); for an
                        approaching person, the normal of their line toward the side with room for the robot
                        (free_side), whichever side the minimising footprint circle is on
    c = g . q,  s = g . r            (q = [cos, sin], r = [-sin, cos] of the heading)
    a = (1 - tanh((h_3 - h_t) / eps_h)) / 2   how much it still has to move: ~1 where standing is unsafe,
                                               ~0 once h_3 is past the target h_t
    v = a v_s tanh(m / eps_c)        along the heading: with ``direction: ahead`` (the default) m = 1, forward;
                                     with ``away``, forward or backward: m = c - b against a wall (whichever
                                     increases h_3; b: a slight preference for backing out), m = q . v_j/|v_j| - b
                                     against an approaching person j (away from them along their walk)
    w = w_max tanh((c_t - c) s / eps_w),   c_t = sin(beta) tanh((h_t - h_3) / delta) tanh(m / eps_c) t_s
    t_s = tanh(max(h_s, 0) / eps_h)  h_s: the clearance to the static structure it steps toward (far_clearance)

The heading is turned to ``beta`` off the lane (the diagonal that faces g; not across the corridor: a
robot 0.89 m long turned across a 1.3 m corridor would block it), so the robot drives diagonally out of
the lane at v_s, forward or backward as it already faces; as h_3 nears h_t the diagonal flattens (c_t ->
0: it turns back parallel to the lane, within ``delta`` of the target), and it stands once h_3 > h_t; it
flattens too as the wall it steps toward comes within a few ``eps_h`` (t_s), so that the far end of a long robot does
not swing into that wall in a narrow free lane.

Why ahead by default: "away" outruns an approaching person (v_s = v_max > their walk), so its flow stays safe
from deep in their lane and the filter kept the robot there, reversing ahead of them for up to 9 s while the
driver pushed forward; "ahead" is safe only while the robot can still cross the lane before the person arrives,
so the filter moves it out early, and it stands beside the lane as they pass (issue 18's corridor family, n = 30,
least intervention: 50 % -> 90 % of goals, true h >= 0 in every episode either way; docs/buildings.md).

Backup set: h_b4 = h_3 (k_b3's set).  The backup is "k_b4 for T, then k_b3": C_E^4 holds the states
whose k_b4 flow is safe on [0, T] and ends where standing is safe for all time, and {h_3 >= 0} is forward
invariant under k_b3 (proof in mbcbf.backups.stop), so C_E^4 is a valid backup-set construction whatever
k_b4 does in between.  Like k_b3 it is a holding backup (``evasive = False``): the filter tries it after
every evasive one, and the anti-blocking law when the others block the driver; the model never asks for it.

Jacobian: dg/dX = [P, d_k P r, -P v_j] with P = kappa (I - g g^T) (h3_min; 0 for an approaching person),
dc/dX = q^T dg/dX + s e_theta, ds/dX = r^T dg/dX - c e_theta, da/dX = -(1 - tanh^2)/(2 eps_h) dh_3/dX,
dt_s/dX = (1 - t_s^2)/eps_h [n, d_k n . r, 0] (far_clearance's pair; 0 inside the margin); checked against finite
differences in test/test_core_sidestep.py.  Obstacles are not skipped (h_3 uses every moving one).
Tunables: config/default.yaml, filter.sidestep (mbcbf.config.SidestepConfig).
"""
import math

import numpy as np
from numba import njit

from ..flow import backup_flow, constraint_rows
from ..obstacles import OR, OVX, OVY, OX, OX2, OY, OY2, circle, circle_h, n_circles
from ..plant import unicycle
from .sidestep_candidates import candidates
from .sidestep_params import EPS_W, tunables
from .stop import HoldingController, h3_min, set_b3

__all__ = ["SIDESTEP", "candidates", "control_b4", "far_clearance", "flow_b4", "free_side", "room", "rows_b4",
           "set_b4", "tunables"]

@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def room(ox, oy, dx, dy, obs, skip):
    """How far the ray o + l d (|d| = 1) runs before it meets the margin of a static obstacle (not ``skip``):
    a disc's by its closest approach, a segment's where the ray crosses the segment's line offset by its margin
    (end caps ignored); inf when it meets none."""
    best = np.inf
    for i in range(obs.shape[0]):
        if i == skip or obs[i, OVX] != 0.0 or obs[i, OVY] != 0.0:
            continue
        ax, ay, ex, ey, rad = obs[i, OX], obs[i, OY], obs[i, OX2] - obs[i, OX], obs[i, OY2] - obs[i, OY], obs[i, OR]
        if ex == 0.0 and ey == 0.0:  # a disc
            t = (ax - ox) * dx + (ay - oy) * dy
            e2 = (ax - ox) ** 2 + (ay - oy) ** 2 - t * t
            if t > 0.0 and e2 < rad * rad:
                best = min(best, max(t - math.sqrt(rad * rad - e2), 0.0))
            continue
        den = dx * ey - dy * ex  # o + l d = a + m e: l = ((a - o) x e) / (d x e), m = ((a - o) x d) / (d x e)
        if den == 0.0:
            continue
        lam = ((ax - ox) * ey - (ay - oy) * ex) / den
        mu = ((ax - ox) * dy - (ay - oy) * dx) / den
        if lam > 0.0 and 0.0 <= mu <= 1.0:
            best = min(best, max(lam - rad * math.sqrt(ex * ex + ey * ey) / abs(den), 0.0))
    return best


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def free_side(X, obs, params, j):
    """+1 or -1: the side of approaching disc j's line (its left normal n = (-v_y, v_x)/|v| times this) that k_b4
    steps to -- the side with room for the robot beside the person: room_+- (room() from the person's centre along
    +-n, less its radius) capped at the footprint's width 2 max_k r_k; the larger one, and where both are equal
    (both fit, or neither) the side of the robot's centre p (base_link; +1 on the line).

    Why not the minimising circle's side (dh_3/dp_k): the footprint's circles straddle the person's line while
    the robot turns out of the lane, and the minimising circle flips sides -- k_b4's direction g, forward/backward
    choice and turn flipped with it, and its flow stalled in the lane (issue 18's corridor episode 4: C_E^4 lost
    at t = 14.96 s, h < 0 in the dead end).  The side is piecewise constant in X (dg/dX = 0 there, as for
    h3_min's approaching branch); k_b4's set, and so C_E^4's validity, do not depend on it."""
    vx, vy = obs[j, OVX], obs[j, OVY]
    v = math.sqrt(vx * vx + vy * vy)
    nx, ny = -vy / v, vx / v
    px, py = obs[j, OX] + vx * X[3], obs[j, OY] + vy * X[3]
    width = 0.0
    for k in range(n_circles(params)):
        width = max(width, 2.0 * circle(params, k)[1])
    plus = min(room(px, py, nx, ny, obs, j) - obs[j, OR], width)
    minus = min(room(px, py, -nx, -ny, obs, j) - obs[j, OR], width)
    if plus > minus:
        return 1.0
    if minus > plus:
        return -1.0
    return 1.0 if (X[0] - px) * nx + (X[1] - py) * ny >= 0.0 else -1.0


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def far_clearance(X, obs, params, gx, gy):
    """(h_s, dh_s/dX as a 4-tuple): the smallest clearance of a footprint circle to static structure (walls, box
    edges, standing discs) that lies ahead in the step direction g (the pair's normal n = (p_k - c)/|p_k - c|
    has n . g < 0: the robot steps toward it); (inf, 0) when there is none.  dh_s/dX = [n, d_k n . r, 0]."""
    best, bx, by, bd = np.inf, 0.0, 0.0, 0.0
    c, s = math.cos(X[2]), math.sin(X[2])
    for j in range(obs.shape[0]):
        if obs[j, OVX] != 0.0 or obs[j, OVY] != 0.0:
            continue
        for k in range(n_circles(params)):
            h, dx, dy, dist, _ = circle_h(X, c, s, obs, params, j, k)
            if h < best and dx * gx + dy * gy < 0.0:
                dist = max(dist, 1e-9)
                best, bx, by, bd = h, dx / dist, dy / dist, circle(params, k)[0]
    if best == np.inf:
        return best, (0.0, 0.0, 0.0, 0.0)
    return best, (bx, by, bd * (-bx * s + by * c), 0.0)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def control_b4(X, obs, params, u, du):
    v_max, w_max = params[0], params[1]
    speed, sin_beta, h_t, delta, eps_h, eps_c, bias, ahead_value = tunables(params)
    ahead = ahead_value > 0.5
    h, gx, gy, kap, d, vx, vy, j, approaching = h3_min(X, obs, params)
    if h == np.inf:  # no obstacle: stand
        u[0], u[1] = 0.0, 0.0
        for i in range(4):
            du[0, i], du[1, i] = 0.0, 0.0
        return
    cs, sn = math.cos(X[2]), math.sin(X[2])
    # dh_3/dX (as set_b3), with the minimising pair's own g
    G = (gx, gy, d * (-gx * sn + gy * cs), -(gx * vx + gy * vy))
    jvx, jvy, jv = 0.0, 0.0, 1.0
    if approaching:  # step to the person's free side (free_side), not the minimising circle's (then kap = 0)
        side = free_side(X, obs, params, j)
        jvx, jvy = obs[j, OVX], obs[j, OVY]
        jv = math.sqrt(jvx * jvx + jvy * jvy)
        gx, gy = -side * jvy / jv, side * jvx / jv
    c = gx * cs + gy * sn  # g . q
    s = -gx * sn + gy * cs  # g . r
    # dg/dX = [P, d P r, -P v] with P = kap (I - g g^T)
    p00, p01, p11 = kap * (1.0 - gx * gx), -kap * gx * gy, kap * (1.0 - gy * gy)
    rx, ry = -sn, cs
    dgx = (p00, p01, d * (p00 * rx + p01 * ry), -(p00 * vx + p01 * vy))
    dgy = (p01, p11, d * (p01 * rx + p11 * ry), -(p01 * vx + p11 * vy))
    ta = math.tanh((h - h_t) / eps_h)
    a = 0.5 * (1.0 - ta)
    da_k = -0.5 * (1.0 - ta * ta) / eps_h
    # forward or backward: against a wall, whichever faces g (c - b); against an approaching person, whichever
    # moves away from them along their walk (q . v_j/|v_j| - b): the choice c - b had its tie where the QP held
    # the heading, parallel to the lane (c = b), and the flow switched between backing out and driving at the person
    cm, dcm_th = c - bias, 0.0
    if ahead:
        cm = 1.0
    elif approaching:
        cm = (cs * jvx + sn * jvy) / jv - bias
        dcm_th = (-sn * jvx + cs * jvy) / jv
    tc = math.tanh(cm / eps_c)
    dtc_k = (1.0 - tc * tc) / eps_c
    tl = math.tanh((h_t - h) / delta)
    dtl_k = -(1.0 - tl * tl) / delta
    # the diagonal also flattens as the structure it steps toward comes within a few eps_h: the far end swings
    # out by d_k sin(angle off the lane), and in a narrow free lane that end met the far wall first (corridor
    # episode 3: 1.37 m, 5.6 cm of play beside the person)
    hs, dhs = far_clearance(X, obs, params, gx, gy)
    ts, dts_k = 1.0, 0.0
    if hs < np.inf:
        ts = math.tanh(max(hs, 0.0) / eps_h)
        dts_k = (1.0 - ts * ts) / eps_h if hs > 0.0 else 0.0
    ct = sin_beta * tl * tc * ts
    z = (ct - c) * s / EPS_W
    tz = math.tanh(z)
    v_s = speed * v_max
    u[0] = a * v_s * tc
    u[1] = w_max * tz
    for i in range(4):
        dc = cs * dgx[i] + sn * dgy[i]
        dsv = rx * dgx[i] + ry * dgy[i]
        if i == 2:
            dc += s
            dsv -= c
        da = da_k * G[i]
        dcm = 0.0 if ahead else (dc if not approaching else (dcm_th if i == 2 else 0.0))
        dct = sin_beta * (ts * (tc * dtl_k * G[i] + tl * dtc_k * dcm) + tl * tc * dts_k * dhs[i])
        dz = ((dct - dc) * s + (ct - c) * dsv) / EPS_W
        du[0, i] = v_s * (tc * da + a * dtc_k * dcm)
        du[1, i] = w_max * (1.0 - tz * tz) * dz


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def set_b4(X, obs, params, grad):
    return set_b3(X, obs, params, grad)


@njit(cache=True)
def flow_b4(x0, obs, params, horizon, n_samples):
    """k_b4's flow, each stage on the obstacles that can change its input there (candidates)."""
    return backup_flow(unicycle, control_b4, x0, obs, params, horizon, n_samples, False, candidates)


@njit(cache=True)
def rows_b4(x0, phi, sens, obs, params, alpha, alpha_b, pass_by=0.0, pass_heading=0.0):
    return constraint_rows(unicycle, set_b4, x0, phi, sens, obs, params, alpha, alpha_b, pass_by, pass_heading)


def reachable(flow, x0, obs, params, config):
    """``(obs, phi, S)``: every obstacle is kept (k_b4's input and set use all of them)."""
    phi, sens = flow(x0, obs, params, config.horizon, config.n_samples)
    return obs, phi, sens


SIDESTEP = HoldingController("step aside, then stop", control_b4, set_b4, flow_b4, rows_b4, reachable=reachable)

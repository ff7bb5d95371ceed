"""Which obstacles can change k_b4's input near a state: its flow reads only these at each stage
(mbcbf.flow.backup_flow's ``select``; mbcbf.backups.sidestep.flow_b4), bit for bit the flow on every obstacle
(test/test_core_fast_kernels.py)."""
import math

import numpy as np
from numba import njit

from ..obstacles import OR, OVX, OVY, OX, OX2, OY, OY2, circle, min_circle_h, n_circles
from ..reach import BUDGET_DIST, BUDGET_TIME, NEAR_SLACK
from .sidestep_params import CANDIDATE_SLACK, SATURATED, tunables


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _point_segment(px, py, ax, ay, bx, by):
    """The distance from (px, py) to the segment [a, b] (a point when a = b)."""
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = 0.0 if ee == 0.0 else min(max(((px - ax) * ex + (py - ay) * ey) / ee, 0.0), 1.0)
    return math.hypot(px - ax - t * ex, py - ay - t * ey)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _segment_gap(ax, ay, bx, by, cx, cy, dx, dy):
    """The distance between the segments [a, b] and [c, d]: 0 where they cross, else the least of the four end
    points' distances to the other segment."""
    ex, ey, fx, fy = bx - ax, by - ay, dx - cx, dy - cy
    den = ex * fy - ey * fx
    if den != 0.0:
        t = ((cx - ax) * fy - (cy - ay) * fx) / den
        m = ((cx - ax) * ey - (cy - ay) * ex) / den
        if 0.0 <= t <= 1.0 and 0.0 <= m <= 1.0:
            return 0.0
    return min(min(_point_segment(ax, ay, cx, cy, dx, dy), _point_segment(bx, by, cx, cy, dx, dy)),
               min(_point_segment(cx, cy, ax, ay, bx, by), _point_segment(dx, dy, ax, ay, bx, by)))


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _box_gap(ax, ay, bx, by, cx, cy, dx, dy):
    """The distance between the axis-aligned boxes round the segments [a, b] and [c, d]: a lower bound of
    _segment_gap."""
    gx = max(max(min(cx, dx) - max(ax, bx), min(ax, bx) - max(cx, dx)), 0.0)
    gy = max(max(min(cy, dy) - max(ay, by), min(ay, by) - max(cy, dy)), 0.0)
    return math.sqrt(gx * gx + gy * gy)


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def _h3_term(X, c, s, obs, params, j, n_k):
    """Obstacle j's term of h3_min at X (the least over the footprint's circles; its value only): a static one's
    distance now (min_circle_h), a moving disc's closest approach while it approaches a circle, else its distance
    now.  Within the budget it changes by at most BUDGET_DIST + |v_j| BUDGET_TIME (1-Lipschitz in the circle's
    centre and in the disc's, and continuous where approaching turns to receding: there the two are equal)."""
    vx, vy = obs[j, OVX], obs[j, OVY]
    vv = vx * vx + vy * vy
    if vv == 0.0:
        return min_circle_h(X, c, s, obs, params, j, n_k)
    best = np.inf
    for k in range(n_k):
        d, r = circle(params, k)
        dx = X[0] + d * c - (obs[j, OX] + vx * X[3])
        dy = X[1] + d * s - (obs[j, OY] + vy * X[3])
        dv = dx * vx + dy * vy
        if dv > 0.0:
            dx, dy = dx - dv / vv * vx, dy - dv / vv * vy
        best = min(best, math.sqrt(dx * dx + dy * dy) - obs[j, OR] - r)
    return best


@njit(cache=True)
def candidates(X, obs, params, h_ref, cand):
    """Write into cand[:m] (in their order) every obstacle that can change control_b4's u and du at a state Y
    within mbcbf.reach's budget of X (within_budget); returns m (backup_flow's ``select``).  h_ref is scratch.

    control_b4 reads the obstacles through h3_min, far_clearance and free_side.  Kept: every moving obstacle, and a
    static one (wall, box edge, standing disc) unless all three tests rule it out.  With e = BUDGET_DIST (a
    static obstacle's h_j changes by at most that within the budget, mbcbf.reach.near_candidates):
    - h3_min: h_j(X) - e > min_i (h_i(X) + e_i) over every term (_h3_term, e_i = e + |v_i| BUDGET_TIME; +
      NEAR_SLACK): never the minimum nor tied with it, and every moving term is kept, so the pair is the same;
    - far_clearance: h_j(X) - e >= SATURATED eps_h: its h_s at Y is then past t_s's saturation, so whether it or
      a kept one (or none) is the minimum, t_s = 1 exactly and its derivative 0;
    - free_side, for every moving disc i that can be h3_min's minimiser by the same test (its centre on the walk
      segment W_i over s_ref +- BUDGET_TIME): room() is read only below L = R_i + the footprint's width (capped
      there); a ray from W_i along +-n_i meets a disc's margin no nearer than dist(W_i, centre) - R_j, and a
      segment's offset line no nearer than (the crossing point's distance, >= dist(W_i, segment)) - R_j / sin(the
      ray's angle to the segment), never (a ray parallel to it) for sin = 0.  Farther than L (+ CANDIDATE_SLACK),
      it cannot change the side.
    So control_b4 on cand[:m] returns u and du of control_b4 on obs, bit for bit (test_core_fast_kernels).  A NaN
    state keeps every obstacle."""
    c, s = math.cos(X[2]), math.sin(X[2])
    n_k = n_circles(params)
    eps_h = tunables(params)[4]
    width = 0.0
    for k in range(n_k):
        width = max(width, 2.0 * circle(params, k)[1])
    upper = np.inf  # of min over every term of h3_min (its value at X + the term's budget e_j)
    for j in range(obs.shape[0]):
        h_ref[j] = _h3_term(X, c, s, obs, params, j, n_k)
        upper = min(upper, h_ref[j] + BUDGET_DIST + math.hypot(obs[j, OVX], obs[j, OVY]) * BUDGET_TIME)
    m = 0
    for j in range(obs.shape[0]):
        keep = obs[j, OVX] != 0.0 or obs[j, OVY] != 0.0
        if not keep:
            low = h_ref[j] - BUDGET_DIST
            keep = not (low > upper + NEAR_SLACK and low >= SATURATED * eps_h)
        if not keep:
            ex, ey = obs[j, OX2] - obs[j, OX], obs[j, OY2] - obs[j, OY]
            ee = math.sqrt(ex * ex + ey * ey)
            for i in range(obs.shape[0]):
                vx, vy = obs[i, OVX], obs[i, OVY]
                if vx == 0.0 and vy == 0.0:
                    continue
                if h_ref[i] - BUDGET_DIST - math.hypot(vx, vy) * BUDGET_TIME > upper + NEAR_SLACK:
                    continue  # never h3_min's minimiser within the budget: free_side is not asked about it
                reach = obs[i, OR] + width + CANDIDATE_SLACK
                wx0, wy0 = obs[i, OX] + vx * (X[3] - BUDGET_TIME), obs[i, OY] + vy * (X[3] - BUDGET_TIME)
                wx1, wy1 = obs[i, OX] + vx * (X[3] + BUDGET_TIME), obs[i, OY] + vy * (X[3] + BUDGET_TIME)
                # the boxes round W_i and obstacle j's core first: their gap is <= the cores' (cheap, most walls)
                box = _box_gap(wx0, wy0, wx1, wy1, obs[j, OX], obs[j, OY], obs[j, OX2], obs[j, OY2])
                if ee == 0.0:
                    keep = not (box - obs[j, OR] > reach) and not (
                        _point_segment(obs[j, OX], obs[j, OY], wx0, wy0, wx1, wy1) - obs[j, OR] > reach)
                else:
                    sin = abs(vx * ex + vy * ey) / (math.sqrt(vx * vx + vy * vy) * ee)  # |n_i x e| / |e|
                    if sin > 0.0:
                        far = reach + obs[j, OR] / sin
                        keep = not (box > far) and not (
                            _segment_gap(wx0, wy0, wx1, wy1, obs[j, OX], obs[j, OY], obs[j, OX2], obs[j, OY2]) > far)
                if keep:
                    break
        if keep:
            cand[m, :] = obs[j, :]
            m += 1
    return m

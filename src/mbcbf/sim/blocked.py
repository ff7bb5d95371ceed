"""The blocked-driver metric: the driver asks to move and the robot does not (config/sim.yaml, section blocked)."""
from typing import List, Optional

import numpy as np

from ..geometry import wrap_angle
from .config import BlockedConfig

_DEFAULT_BLOCKED: List[BlockedConfig] = []


def default_blocked() -> BlockedConfig:
    """The ``blocked`` section of config/sim.yaml (read once)."""
    if not _DEFAULT_BLOCKED:
        from .config import load_blocked

        _DEFAULT_BLOCKED.append(load_blocked())
    return _DEFAULT_BLOCKED[0]


def blocked_mask(t, states, u_des, label=None, config: Optional[BlockedConfig] = None, final_state=None,
                 dt: Optional[float] = None) -> np.ndarray:
    """(N,) bool: the driver asks to move and the robot does not (the blocked-driver metric).

    The odometry speed and yaw rate at step k come from the poses over [t_k, t_k + ``window``]
    (``final_state`` closes the last step; near the end the window shrinks).  Step k is blocked
    when the robot moves slower than ``speed_max`` while the driver asks |v_des| >= ``v_des_min``,
    or asks |w_des| >= ``w_des_min`` and the robot turns slower than ``yaw_rate_max`` -- unless the
    driver's label at k is one of ``exclude_labels`` (stopping near is meant to stop).

    A robot that dithers -- turns back and forth, or rocks forward and back, while the driver holds a
    command -- moves on every short window and gets nowhere.  So step k is blocked too when, over
    [t_k, t_k + ``net_window``], the driver's mean command asks to move (|mean v_des| >= ``v_des_min``)
    or to turn (|mean w_des| >= ``w_des_min``) and the robot's net displacement and net heading change
    over that window fall below ``speed_max`` and ``yaw_rate_max`` times its length although its gross
    motion (path length, heading swept) does not (``_dithers``; ``net_window`` 0: off).
    """
    c = config if config is not None else default_blocked()
    t = np.asarray(t, dtype=float)
    x = np.asarray(states, dtype=float).reshape(-1, 3)
    n = len(t)
    if n == 0:
        return np.zeros(0, dtype=bool)
    step = float(np.median(np.diff(t))) if n > 1 else (dt if dt is not None else 0.02)
    last = np.asarray(final_state, dtype=float).reshape(1, 3) if final_state is not None else x[-1:]
    xs = np.vstack([x, last])
    ts = np.append(t, t[-1] + (dt if dt is not None else step))
    if final_state is None and n > 1:
        xs, ts = xs[:-1], ts[:-1]  # no pose after the last step
    m = max(int(round(c.window / step)), 1)  # rates over [t_k, t_k+m] (noisy odometry), clipped at the end
    i, j, span = _windows(ts, n, m)
    speed = np.hypot(xs[j, 0] - xs[i, 0], xs[j, 1] - xs[i, 1]) / span
    yaw_rate = np.abs(wrap_angle(xs[j, 2] - xs[i, 2])) / span
    u_des = np.asarray(u_des, dtype=float).reshape(-1, 2)
    still = speed < c.speed_max
    mask = still & ((np.abs(u_des[:, 0]) >= c.v_des_min) | ((np.abs(u_des[:, 1]) >= c.w_des_min)
                                                           & (yaw_rate < c.yaw_rate_max)))
    if c.net_window > 0.0:
        mask |= _dithers(ts, xs, u_des, n, max(int(round(c.net_window / step)), 1), c)
    if label is not None and c.exclude_labels:
        mask &= ~np.isin(np.asarray(label, dtype=int), c.exclude_labels)
    return mask


def _windows(ts, n, m):
    """(i, j, span) of the windows [t_i, t_j] that start at each of the n steps and span m of them, clipped at the
    end (the last pose closes the last step)."""
    j = np.minimum(np.arange(n) + m, len(ts) - 1)
    i = np.minimum(np.arange(n), j - 1) if len(ts) > 1 else np.arange(n)
    return i, j, np.maximum(ts[j] - ts[i], 1e-9)


def _dithers(ts, xs, u_des, n, m, c) -> np.ndarray:
    """(n,) bool: the net-window rule of ``blocked_mask`` over m steps (clipped at the end): the driver's mean
    command asks to move (or turn), the robot's gross motion over the window reaches the rates and its net motion
    does not.  A robot slowing to a stand moves as far gross as net, so this never flags a stop early."""
    i, j, span = _windows(ts, n, m)
    step = np.hypot(np.diff(xs[:, 0]), np.diff(xs[:, 1]))
    turn = np.abs(wrap_angle(np.diff(xs[:, 2])))
    path = np.concatenate([[0.0], np.cumsum(step)])
    swept = np.concatenate([[0.0], np.cumsum(turn)])
    gross_speed, gross_yaw = (path[j] - path[i]) / span, (swept[j] - swept[i]) / span
    net_speed = np.hypot(xs[j, 0] - xs[i, 0], xs[j, 1] - xs[i, 1]) / span
    net_yaw = np.abs(wrap_angle(xs[j, 2] - xs[i, 2])) / span
    # the driver's mean command over the window's steps i .. j-1 (cumulative sums)
    cum = np.vstack([np.zeros((1, 2)), np.cumsum(u_des, axis=0)])
    stop = np.minimum(j, n)
    mean = (cum[stop] - cum[i]) / np.maximum(stop - i, 1)[:, None]
    moved = (gross_speed >= c.speed_max) | (gross_yaw >= c.yaw_rate_max)
    nowhere = (net_speed < c.speed_max) & ((np.abs(mean[:, 0]) >= c.v_des_min)
                                          | ((np.abs(mean[:, 1]) >= c.w_des_min) & (net_yaw < c.yaw_rate_max)))
    return moved & nowhere


def stalled_longest(t, states, u_des, label=None, config: Optional[BlockedConfig] = None, final_state=None,
                    dt: Optional[float] = None) -> float:
    """The longest stall [s]: the longest stretch [t_a, t_b] over which the driver asks to move at every step
    (|v_des| >= ``v_des_min`` or |w_des| >= ``w_des_min``, labels in ``exclude_labels`` never count) and
    every pose of the robot stays within ``stall_radius`` of its pose at t_a and its heading within
    ``stall_heading`` of the heading there (the pose closing the stretch included).

    ``blocked_mask`` judges motion over windows of at most ``net_window``: a robot that rocks forward and
    back (or turns to and fro) with a longer period moves enough in every such window and counts as blocked in
    short bits only (a 17 s stand in a door counted a longest blocked stretch of 0.66 s).  The stall is
    anchored at its start instead, so it measures how long the driver pushed and the robot got nowhere,
    whatever the motion in between.  0.0 for ``stall_radius`` 0 (off) or a driver who never asks.
    """
    c = config if config is not None else default_blocked()
    t = np.asarray(t, dtype=float)
    n = len(t)
    if n == 0 or c.stall_radius <= 0.0:
        return 0.0
    x = np.asarray(states, dtype=float).reshape(-1, 3)
    step = float(np.median(np.diff(t))) if n > 1 else (dt if dt is not None else 0.02)
    close = np.asarray(final_state, dtype=float).reshape(1, 3) if final_state is not None else x[-1:]
    xs = np.vstack([x, close])  # pose k + 1 closes step k
    ts = np.append(t, t[-1] + (dt if dt is not None else step))
    u_des = np.asarray(u_des, dtype=float).reshape(-1, 2)
    asks = (np.abs(u_des[:, 0]) >= c.v_des_min) | (np.abs(u_des[:, 1]) >= c.w_des_min)
    if label is not None and c.exclude_labels:
        asks &= ~np.isin(np.asarray(label, dtype=int), c.exclude_labels)
    best = 0.0
    k = 0
    while k < n:
        if not asks[k]:
            k += 1
            continue
        # steps k .. stop - 1 ask; the stall from k lasts until the last pose before the first that leaves k's ball
        stop = n if asks[k:].all() else k + int(np.argmin(asks[k:]))
        rest = xs[k + 1:stop + 1]  # the poses closing steps k .. stop - 1
        away = (np.hypot(rest[:, 0] - xs[k, 0], rest[:, 1] - xs[k, 1]) > c.stall_radius) \
            | (np.abs(wrap_angle(rest[:, 2] - xs[k, 2])) > c.stall_heading)
        end = k + int(np.argmax(away)) if away.any() else stop  # poses k .. end stay in the ball
        best = max(best, float(ts[end] - ts[k]))
        k = stop + 1 if ts[stop] - ts[k] <= best else k + 1  # a later start in this run cannot do better
    return best


def longest_run(mask: np.ndarray) -> int:
    """Length of the longest run of True in a bool array."""
    best = run = 0
    for m in np.asarray(mask, dtype=bool):
        run = run + 1 if m else 0
        best = max(best, run)
    return best

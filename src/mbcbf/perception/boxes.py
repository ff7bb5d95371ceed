"""Boxes: a 2D laser sees one or two faces of a car (mbcbf.perception.tracker).

A box detection carries its visible rectangle (yaw, extents l1, l2, and which side the sensor is on).
A track remembers the largest extents it has shown (a high quantile of the last ``box_memory``
detections, never shrinking: a rigid box does not get shorter when it is seen end-on), and the
detection's centre is moved away from the sensor along each axis by half the hidden extent, so the
centre is the box's, not the visible face's.  The long axis is the one nearer the track's velocity when
it moves, else the longer visible extent.

When the remembered extents grow (a car seen whole after a partial view, or a deeper face seen), the
track's centre is moved with its box (:func:`learn_shapes`): by the change in the completion of the
detection its estimate rests on (the previous one).  Otherwise the filter would take the centre's step
for motion (a velocity kick of the step over a frame's time).
"""
import math
from typing import List

import numpy as np
from numba import njit

from .track import Track
from .tracker_config import TrackerConfig


def box_centres(tracks: List[Track], z: np.ndarray, bx: np.ndarray) -> np.ndarray:
    """Detections (K, 3) as each track (T) would see them, shape (T, K, 3): each box completed to the
    track's remembered extents (module docstring, :func:`completion`); round detections unchanged.  The long
    axis of a moving track (with a velocity) is the one nearer its velocity."""
    T = len(tracks)
    z = np.asarray(z, dtype=float).reshape(-1, 3)
    if T == 0 or not (bx[:, 0] == 1).any():
        return np.broadcast_to(z, (T,) + z.shape).copy()
    state = np.empty((T, 5))  # per track: long and short extents, velocity, moving
    for i, tr in enumerate(tracks):
        state[i, 0], state[i, 1] = tr.dims
        state[i, 2], state[i, 3] = tr.s[2], tr.s[3]
        state[i, 4] = tr.moving
    return _centres(state, z, np.asarray(bx, dtype=float))


@njit(cache=True)
def _centres(state, z, bx):
    """:func:`box_centres` for tracks' state (T, 5) = (long, short, vx, vy, moving), compiled."""
    T, K = len(state), len(z)
    out = np.empty((T, K, 3))
    for i in range(T):
        vx, vy = state[i, 2], state[i, 3]
        use_v, heading = state[i, 4] != 0.0 and math.hypot(vx, vy) > 0, math.atan2(vy, vx)
        for k in range(K):
            out[i, k, 0], out[i, k, 1], out[i, k, 2] = z[k, 0], z[k, 1], z[k, 2]
            if bx[k, 0] != 1:
                continue
            dx, dy, cover = _complete(state[i, 0], state[i, 1], use_v, heading, bx[k, 1], bx[k, 2], bx[k, 3],
                                      int(bx[k, 4]))
            out[i, k, 0] += dx
            out[i, k, 1] += dy
            out[i, k, 2] = max(z[k, 2] + math.hypot(dx, dy), cover)
    return out


@njit(cache=True)
def _complete(L, W, use_v, heading, yaw, l1, l2, side):
    """:func:`completion` of one box (yaw, l1, l2, side), compiled."""
    a = yaw - heading
    long1 = abs(math.cos(a)) >= abs(math.sin(a)) if use_v else l1 >= l2
    e1, e2 = (max(l1, L), max(l2, W)) if long1 else (max(l1, W), max(l2, L))
    s1 = (-0.5 if side & 1 else 0.5) * (e1 - l1)
    s2 = (-0.5 if side & 2 else 0.5) * (e2 - l2)
    cs, sn = math.cos(yaw), math.sin(yaw)
    return s1 * cs - s2 * sn, s1 * sn + s2 * cs, 0.5 * math.hypot(e1, e2)


def remember_shape(config: TrackerConfig, tr: Track, box) -> None:
    """Remember a box detection's (long, short) extents.  The track's dims: the 0.9 quantile of the
    long extents, and of the short ones among detections that showed two faces (deeper than
    ``flat_width``): one face says nothing of the depth behind it; never below the dims it had."""
    shape, yaw, l1, l2 = box[0], box[1], box[2], box[3]
    tr.face = (shape, yaw, l1, l2)
    if shape == 1:
        extents = tr.extents
        extents.append((max(l1, l2), min(l1, l2)))
        del extents[:-config.box_memory]
        n, (L0, W0) = len(extents), tr.dims
        if n > 10 and n % 4 and extents[-1][0] <= L0 and extents[-1][1] <= W0:
            return  # the quantiles move slowly: refreshed every 4th detection once there are 10, and at once
            # when a detection shows more than the remembered box (its centre moves with it: learn_shapes)
        flat = config.flat_width
        longs = sorted([e[0] for e in extents])
        shorts = sorted([e[1] for e in extents if e[1] > flat])
        L = longs[int(0.9 * (len(longs) - 1))]
        W = shorts[int(0.9 * (len(shorts) - 1))] if shorts else 0.0
        L, W = max(L, L0), max(W, W0)  # a rigid box does not shrink when seen end-on
        tr.dims = (L, min(max(W, config.depth_prior * L), L))


def learn_shapes(config: TrackerConfig, tracks: List[Track], z: np.ndarray, boxes: np.ndarray,
                 completed: np.ndarray) -> np.ndarray:
    """:func:`remember_shape` of each track's detection (T, 3) with its box (T, 5), and a track's centre moved
    with its box when its extents changed: by the change in the completion of the detection its estimate
    rests on (the previous one), so that learning the extent (a car seen whole after a partial view, or
    deeper) is not taken for motion.  completed (T, 3): the detections completed to the extents the tracks
    had (:func:`box_centres`); returns them completed to what each track learnt."""
    out = None
    rows = boxes.tolist()
    for j, tr in enumerate(tracks):
        box = boxes[j]
        dims, prev = tr.dims, tr.box
        remember_shape(config, tr, rows[j])
        tr.box = box
        if tr.dims == dims:
            continue
        v = tr.s[2:].tolist()
        use_v, heading = tr.moving and (v[0] != 0.0 or v[1] != 0.0), math.atan2(v[1], v[0])  # as box_centres
        (L, W), (L0, W0) = tr.dims, dims
        if prev is not None and prev[0] == 1:  # the previous detection with the new and the old extents
            p = prev.tolist()
            dx, dy, _ = completion(L, W, use_v, heading, p)
            dx0, dy0, _ = completion(L0, W0, use_v, heading, p)
            tr.s = tr.s.copy()
            tr.s[:2] += (dx - dx0, dy - dy0)
            if tr.ms is not None:
                tr.ms = tr.ms.copy()
                tr.ms[:, :2] += (dx - dx0, dy - dy0)
        if rows[j][0] == 1:  # this detection with the new extents
            out = np.array(completed, dtype=float) if out is None else out
            dx, dy, cover = completion(L, W, use_v, heading, rows[j])
            zj = z[j]
            out[j] = (zj[0] + dx, zj[1] + dy, max(zj[2] + math.hypot(dx, dy), cover))
    return completed if out is None else out


def completion(L: float, W: float, use_v: bool, heading: float, box) -> tuple:
    """How far a box detection (shape, yaw, l1, l2, side) moves when completed to extents L x W, and the radius
    that covers the completed box: (dx, dy, cover).  The long axis is l1 when (use_v) the track's ``heading``
    [rad] is nearer yaw than yaw + pi/2, else (not use_v) when l1 >= l2.  Each visible extent grows to its
    remembered one, away from the sensor (``side``: bit 0 set when the sensor is on the high side of axis 1,
    bit 1 of axis 2)."""
    _, yaw, l1, l2, side = box
    return _complete(float(L), float(W), bool(use_v), float(heading), float(yaw), float(l1), float(l2), int(side))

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
from typing import List

import numpy as np

from .track import Track
from .tracker_config import TrackerConfig


def box_centres(tracks: List[Track], z: np.ndarray, bx: np.ndarray) -> np.ndarray:
    """Detections (K, 3) as each track (T) would see them, shape (T, K, 3): each box completed to the
    track's remembered extents (module docstring); round detections unchanged."""
    T = len(tracks)
    out = np.broadcast_to(z, (T,) + z.shape).copy()
    box = bx[:, 0] == 1
    if not box.any() or T == 0:
        return out
    dims = np.array([tr.dims for tr in tracks])  # (T, 2)
    use_v, heading = _axes(tracks)
    dx, dy, cover = _completion(dims[:, 0:1], dims[:, 1:2], use_v[:, None], heading[:, None], bx[box][None])
    out[:, box, 0] += dx
    out[:, box, 1] += dy
    out[:, box, 2] = np.maximum(z[box, 2][None] + np.hypot(dx, dy), cover)
    return out


def _axes(tracks: List[Track]):
    """Per track: (its velocity gives the long axis (T,), that heading (T,) [rad])."""
    vel = np.array([tr.s[2:] for tr in tracks]).reshape(-1, 2)
    use_v = np.array([tr.moving for tr in tracks], dtype=bool) & (np.hypot(vel[:, 0], vel[:, 1]) > 0)
    return use_v, np.arctan2(vel[:, 1], vel[:, 0])


def _completion(L, W, use_v, heading, bx):
    """How far box detections bx (..., 5) move when completed to extents L x W (broadcast against them),
    and the radius that covers the completed box: (dx, dy, cover)."""
    yaw, l1, l2, side = bx[..., 1], bx[..., 2], bx[..., 3], bx[..., 4].astype(int)
    long1 = np.where(use_v, np.abs(np.cos(yaw - heading)) >= np.abs(np.sin(yaw - heading)), l1 >= l2)
    e1 = np.where(long1, np.maximum(l1, L), np.maximum(l1, W))
    e2 = np.where(long1, np.maximum(l2, W), np.maximum(l2, L))
    s1 = np.where(side & 1, -0.5, 0.5) * (e1 - l1)
    s2 = np.where(side & 2, -0.5, 0.5) * (e2 - l2)
    cs, sn = np.cos(yaw), np.sin(yaw)
    return s1 * cs - s2 * sn, s1 * sn + s2 * cs, 0.5 * np.hypot(e1, e2)


def remember_shape(config: TrackerConfig, tr: Track, box) -> None:
    """Remember a box detection's (long, short) extents.  The track's dims: the 0.9 quantile of the
    long extents, and of the short ones among detections that showed two faces (deeper than
    ``flat_width``): one face says nothing of the depth behind it; never below the dims it had."""
    tr.face = (box[0], box[1], box[2], box[3])
    if box[0] == 1:
        tr.extents.append((max(box[2], box[3]), min(box[2], box[3])))
        del tr.extents[:-config.box_memory]
        if len(tr.extents) > 10 and len(tr.extents) % 4 and tr.extents[-1][0] <= tr.dims[0] \
                and tr.extents[-1][1] <= tr.dims[1]:
            return  # the quantiles move slowly: refreshed every 4th detection once there are 10, and at once
            # when a detection shows more than the remembered box (its centre moves with it: learn_shapes)
        longs = sorted(e[0] for e in tr.extents)
        shorts = sorted(e[1] for e in tr.extents if e[1] > config.flat_width)
        L = longs[int(0.9 * (len(longs) - 1))]
        W = shorts[int(0.9 * (len(shorts) - 1))] if shorts else 0.0
        L, W = max(L, tr.dims[0]), max(W, tr.dims[1])  # a rigid box does not shrink when seen end-on
        tr.dims = (L, min(max(W, config.depth_prior * L), L))

def learn_shapes(config: TrackerConfig, tracks: List[Track], z: np.ndarray, boxes: np.ndarray,
                 completed: np.ndarray) -> np.ndarray:
    """:func:`remember_shape` of each track's detection (T, 3) with its box (T, 5), and a track's centre moved
    with its box when its extents changed: by the change in the completion of the detection its estimate
    rests on (the previous one), so that learning the extent (a car seen whole after a partial view, or
    deeper) is not taken for motion.  completed (T, 3): the detections completed to the extents the tracks
    had (:func:`box_centres`); returns them completed to what each track learnt."""
    out = np.array(completed, dtype=float).reshape(-1, 3)
    changed, before, last = [], [], []
    for j, (tr, box) in enumerate(zip(tracks, boxes)):
        dims, prev = tr.dims, tr.box
        remember_shape(config, tr, box)
        tr.box = box
        if tr.dims != dims:
            changed.append(j)
            before.append(dims)
            last.append(prev if prev is not None and prev[0] == 1 else np.zeros(5))  # no box: no shift
    if not changed:
        return out
    trs = [tracks[j] for j in changed]
    use_v, heading = _axes(trs)
    new, old = np.array([tr.dims for tr in trs]), np.array(before)
    last = np.array(last, dtype=float)
    # at once: the previous detections with the new and the old extents, this one with the new
    L, W = np.r_[new[:, 0], old[:, 0], new[:, 0]], np.r_[new[:, 1], old[:, 1], new[:, 1]]
    dx, dy, cover = _completion(L, W, np.tile(use_v, 3), np.tile(heading, 3),
                                np.concatenate([last, last, boxes[changed]]))
    n = len(trs)
    was = last[:, 0] == 1
    shift = np.column_stack([dx[:n] - dx[n:2 * n], dy[:n] - dy[n:2 * n]]) * was[:, None]
    for tr, d in zip(trs, shift):
        tr.s = tr.s + np.r_[d, 0.0, 0.0]
        if tr.ms is not None:
            tr.ms = tr.ms + np.r_[d, 0.0, 0.0][None]
    box = boxes[changed, 0] == 1
    c = np.array(changed)[box]
    dx, dy = dx[2 * n:][box], dy[2 * n:][box]
    out[c] = np.column_stack([z[c, 0] + dx, z[c, 1] + dy,
                              np.maximum(z[c, 2] + np.hypot(dx, dy), cover[2 * n:][box])])
    return out

"""Multi-target tracking of the detections: gating, assignment, birth, death, and what is published.

Each track is an IMM of a still and a constant-velocity Kalman filter (mbcbf.perception.imm; with
``motion_model: cv``, one constant-velocity filter, mbcbf.perception.track).  Each frame:
1. every track is predicted to the frame's time;
2. gating: detection k may go to track i only when the squared Mahalanobis distance
   d^2 = nu^T (H P H^T + R)^-1 nu <= ``gate`` (chi-square, 2 dof; 9.21 is the 99 % quantile);
   a box detection is first completed to the track's remembered extents (mbcbf.perception.boxes); with
   ``held_jump`` a track published where it was last seen (kept beside the robot, or still with ``hold_still``)
   that missed frames is gated only to detections within ``held_jump`` of that place: its covariance grew while
   unseen (a held person's gate covered 0.6 m after 0.8 s), it took a neighbouring stool's detection and jumped
   onto it, and the filter turned the robot into the person it had erased (sensed lab 11, 2026-12-25);
3. assignment: scipy's linear_sum_assignment on the d^2 matrix (gated pairs at a large cost,
   dropped afterwards); an assigned track learns its detection's extents first (its centre moved with
   its box when they change, mbcbf.perception.boxes.learn_shapes), and is corrected with the detection
   completed to what it learnt;
4. birth: an unassigned detection starts a track with zero velocity and std ``init_vel_std``;
   a track is published (confirmed) once it has ``min_hits`` detections;
5. death: a track with no detection for ``lost_time`` is dropped (a tentative one after one missed
   frame).  Until then it is kept and published, predicted at constant velocity (with ``hold_still``, a still
   track where it was last seen: its velocity is no evidence of motion, and a chair whose visible faces
   changed as the robot turned coasted 0.3-0.5 m toward it, 2026-12-24): its growing
   position uncertainty enlarges its radius (see below), so an obstacle that leaves the field of
   view, or is hidden for a moment, stays in the filter.  Coasting is bounded: a missed track whose
   predicted centre a laser sees through (``seen_free``, mbcbf.perception.scan.free_space) is dropped
   at once, so it never drifts into space the laser sees as free; a missed moving track whose centre
   lies on static structure (``static_at``) is held still.  *Beside the robot* (``blind_radius``, given the
   robot's position, as Perception.frame does for the cameras' clouds): a published track last seen within
   ``blind_radius`` of the robot's base is not dropped at ``lost_time`` but kept, still where it was last
   seen, until ``blind_time`` after its last detection: a person who walks up to the robot leaves the cameras'
   view (nearer than their range_min, or in the unseen rear wedge) while still there, and dropping them let
   the filter drive into them (sensed corridor, 2026-12-24).
Static versus moving (which tracks carry a velocity): mbcbf.perception.motion.

The published obstacle (:meth:`Tracker.obstacles`): centre and velocity of the track, and

    radius = min(r_track, max_object_radius) + robot_buffer + min(k_sigma sqrt(lambda_max(P_xy)), max_margin)

(never above the configured limit max_object_radius + robot_buffer + max_margin; the velocity of a moving
track is its velocity given that it moves, ``Track.velocity``), where r_track is an
exponential average (``radius_smoothing``) of the detections' radii, the robot buffer stands for half
the robot's length (as in the YAML obstacles) and the last term covers the position uncertainty
(k_sigma standard deviations along the worst axis, capped so that a long-lost track cannot grow to
contain the robot).  Velocities above ``max_speed`` are clipped to it.
"""
import math
from dataclasses import dataclass, field
from typing import List

import numpy as np
from numba import njit
from scipy.optimize import linear_sum_assignment

from ..obstacles import Obstacle
from . import imm, motion
from .boxes import box_centres, learn_shapes, remember_shape
from .track import Track, correct_all, predict_all
from .tracker_config import TrackerConfig

__all__ = ["Tracker", "TrackerConfig", "Track"]
NO_MATCH = 1e9  # assignment cost of a gated-out pair


def _inputs(z: np.ndarray, boxes, dynamic, owned):
    """Tracker.update's per-detection inputs as arrays, defaults filled in, rows with a NaN (or r <= 0)
    dropped: (kept mask, z, boxes, dynamic, owner, own)."""
    n = len(z)
    bx = np.zeros((n, 5)) if boxes is None else np.asarray(boxes, dtype=float).reshape(-1, 5)
    dyn = np.ones(n) if dynamic is None else np.asarray(dynamic, dtype=float).reshape(-1)
    own_id, own = ((np.full(n, -1), np.zeros(n)) if owned is None
                   else (np.asarray(owned[0]).reshape(-1), np.asarray(owned[1], dtype=float).reshape(-1)))
    keep = np.isfinite(z).all(axis=1) & (z[:, 2] > 0) & np.isfinite(bx).all(axis=1) & np.isfinite(dyn)
    return keep, z[keep], bx[keep], dyn[keep], own_id[keep], own[keep]


@njit(cache=True)
def _gated(centred, pos, S, gate, gate_distance, max_jump):
    """Assignment costs (T, K): d^2 = nu^T S^-1 nu of each track's innovation nu (the 2 x 2 inverse written
    out), NO_MATCH where the pair is gated out (module docstring, step 2)."""
    T, K = centred.shape[0], centred.shape[1]
    cost = np.empty((T, K))
    for i in range(T):
        a, b, c, d = S[i, 0, 0], S[i, 0, 1], S[i, 1, 0], S[i, 1, 1]
        det = a * d - b * c
        for k in range(K):
            n0, n1 = centred[i, k, 0] - pos[i, 0], centred[i, k, 1] - pos[i, 1]
            d2 = (d * n0 ** 2 - 2 * b * n0 * n1 + a * n1 ** 2) / det
            dist = math.hypot(n0, n1)
            cost[i, k] = d2 if (d2 <= gate or dist <= gate_distance) and dist <= max_jump else NO_MATCH
    return cost


@dataclass
class Tracker:
    """Multi-target tracker: :meth:`update` with each frame's detections, :meth:`obstacles` to publish."""

    config: TrackerConfig = field(default_factory=TrackerConfig)
    tracks: List[Track] = field(default_factory=list)
    next_id: int = 0
    t: float = -math.inf  # time of the last frame [s]
    moving_detections: list = field(default_factory=list)  # the last frame's detections given to moving tracks
    detection_ids: np.ndarray = None  # the last frame's track id per detection as given (-1: dropped row)

    def update(self, t: float, detections, boxes=None, dynamic=None, seen_free=None, ego_velocity=None,
               sensor=None, owned=None, static_at=None, occluded=None, robot=None) -> None:
        """One frame at time t [s]: detections (K, 3) = (x, y, r) in the filter's frame.

        boxes (K, 5) = (shape, yaw, l1, l2, side) per detection (mbcbf.perception.scan; None: all round);
        dynamic (K,) = fraction of each detection's returns off static structure (None: 1, unknown);
        seen_free(xy (n, 2)) -> bool (n,): the laser sees through these points (None: never);
        ego_velocity (2,), sensor (2,): the sensor's velocity and position in the filter's frame (None: unknown);
        owned = (owner (K,), own (K,)): per detection, the track owning most of its static cells and the fraction
        of its returns static only by that owner's cells (mbcbf.perception.staticmap.StaticMap.static_owned);
        static_at(xy (n, 2)) -> bool (n,): these points lie on static structure (None: never);
        occluded (K,): the detection has an end hidden by something nearer (None: none);
        robot (2,): the robot's base position in the filter's frame (None: unknown, no track is kept as blind).
        A frame older than the last one is ignored (out-of-order message); NaN rows are dropped.
        """
        t = float(t)
        self.moving_detections = []
        z = np.asarray(detections, dtype=float).reshape(-1, 3)
        self.detection_ids = np.full(len(z), -1, dtype=np.int64)
        if not math.isfinite(t) or t < self.t:
            return
        keep, z, bx, dyn, own_id, own = _inputs(z, boxes, dynamic, owned)
        occ = np.zeros(len(z), dtype=bool) if occluded is None else np.asarray(occluded, dtype=bool).reshape(-1)[keep]
        self.t = t
        self._predict(t)
        assigned, centred = self._assign(z, bx)
        if assigned:
            c = self.config
            fix = imm.correct_all if c.motion_model == "imm" else correct_all
            learnt = self._learn(assigned, z, bx, centred)
            fix([self.tracks[i] for i in assigned], learnt, c.meas_std, c.radius_smoothing)
            for i, zk in zip(assigned, learnt):
                motion.remember(c, self.tracks[i], t, zk)
        missed = self._classify(t, assigned, (dyn.tolist(), own_id.tolist(), own.tolist(), occ.tolist()),
                                ego_velocity, sensor)
        index = np.flatnonzero(keep)  # detections as given (rows dropped above are not counted)
        for i, k in assigned.items():
            self.detection_ids[index[k]] = self.tracks[i].id
        self.moving_detections = sorted(int(index[k]) for i, k in assigned.items() if self.tracks[i].moving)
        gone = self._coast(missed, seen_free, static_at)
        near = None if robot is None else np.asarray(robot, dtype=float).reshape(2)
        self.tracks = [tr for i, tr in enumerate(self.tracks) if i not in gone]
        self._hold_beside(t, near)
        self.tracks = [tr for tr in self.tracks if self._alive(tr, t)]
        used = set(assigned.values())
        for k in range(len(z)):
            if k not in used:
                self.detection_ids[index[k]] = self._birth(z[k], bx[k], float(dyn[k]), t)

    def _classify(self, t: float, assigned, inputs, ego_velocity, sensor) -> List[int]:
        """Each track after the frame's corrections: counts, dynamic fraction, occlusion of the detected ones
        (inputs: per detection, its dynamic fraction, owner, own fraction and occluded flag), static or moving
        (mbcbf.perception.motion); the indices of the tracks missed."""
        dyn, own_id, own, occ = inputs
        missed = []
        for i, tr in enumerate(self.tracks):
            if i in assigned:
                k = assigned[i]
                self._detected(tr, t, dyn[k], int(own_id[k]), own[k])
                tr.occluded = bool(occ[k])
            else:
                tr.misses += 1
                missed.append(i)
            motion.classify(self.config, tr, ego_velocity, sensor)
        return missed

    def _predict(self, t: float) -> None:
        c = self.config
        if c.motion_model == "imm":
            imm.predict_all(self.tracks, t, c.accel_std, c.still_std, c.switch_rate)
        else:
            predict_all(self.tracks, t, c.accel_std)

    def _assign(self, z: np.ndarray, bx: np.ndarray):
        """Gating and assignment (module docstring): {track index: detection index}, and the detections
        as each track sees them (T, K, 3) (None when there is nothing to assign)."""
        if not self.tracks or not len(z):
            return {}, None
        c = self.config
        centred = box_centres(self.tracks, z, bx)  # (T, K, 3)
        # an IMM track is gated by its constant-velocity model (the widest: a standing target that starts to
        # move stays in its gate); a plain CV track by its filter
        pos = np.array([tr.s[:2] if tr.ms is None else tr.ms[1, :2] for tr in self.tracks])
        S = np.array([tr.P[:2, :2] if tr.mP is None else tr.mP[1, :2, :2] for tr in self.tracks]) \
            + np.eye(2) * c.meas_std ** 2
        cost = _gated(centred, pos, S, float(c.gate), float(c.gate_distance), float(c.max_jump))
        if c.held_jump > 0:  # a held track is re-acquired only where it was last seen (module docstring, step 2)
            for i, tr in enumerate(self.tracks):
                if tr.misses > 0 and tr.seen_xy is not None and (tr.blind or (c.hold_still and not tr.moving)):
                    far = np.hypot(centred[i, :, 0] - tr.seen_xy[0], centred[i, :, 1] - tr.seen_xy[1]) > c.held_jump
                    cost[i, far] = NO_MATCH
        rows, cols = linear_sum_assignment(cost)
        return {int(i): int(k) for i, k in zip(rows, cols) if cost[i, k] < NO_MATCH}, centred

    def _learn(self, assigned, z: np.ndarray, bx: np.ndarray, centred: np.ndarray) -> np.ndarray:
        """Each assigned track learns its detection's box (mbcbf.perception.boxes.learn_shapes); the detections
        (T, 3) completed to what their tracks learnt."""
        ks = list(assigned.values())
        return learn_shapes(self.config, [self.tracks[i] for i in assigned], z[ks], bx[ks],
                            np.array([centred[i, k] for i, k in assigned.items()]))

    def _detected(self, tr: Track, t: float, dynamic: float, owner: int, own: float) -> None:
        """A corrected track's dynamic fraction and counts after its detection at t."""
        c = self.config
        motion.update_dynamic(c, tr, dynamic, owner, own)
        tr.last_seen, tr.hits, tr.misses, tr.seen_xy = t, tr.hits + 1, 0, tr.s[:2].copy()
        tr.seen_sigma, tr.blind, tr.walked = tr.sigma, False, None

    def _coast(self, missed: List[int], seen_free, static_at) -> set:
        """Missed tracks: held still on static structure; the indices of those a laser sees through."""
        held = [i for i in missed if self.tracks[i].moving] if static_at is not None else []
        if held:  # a coasting mover where the map has structure is that structure
            for i, on in zip(held, static_at(np.array([self.tracks[i].s[:2] for i in held]))):
                if on:
                    self.tracks[i].moving, self.tracks[i].moved = False, 0
        if seen_free is None or not missed:
            return set()
        free = seen_free(np.array([self.tracks[i].s[:2] for i in missed]))
        return {i for i, f in zip(missed, free) if f}

    def _hold_beside(self, t: float, robot) -> None:
        """Mark the published tracks past ``lost_time`` that were last seen within ``blind_radius`` of the robot's
        base (robot (2,); None: unknown, none is) and not longer ago than ``blind_time`` as held (``blind``,
        module docstring); one held from now on stands where it was seen (:meth:`_stand`)."""
        c = self.config
        for tr in self.tracks:
            age = t - tr.last_seen
            if tr.hits < c.min_hits or age <= c.lost_time:
                continue
            blind = (c.blind_radius > 0 and robot is not None and age <= c.blind_time
                     and math.hypot(tr.seen_xy[0] - robot[0], tr.seen_xy[1] - robot[1]) <= c.blind_radius)
            if blind and not tr.blind:
                self._stand(tr)
            tr.blind = blind

    def _alive(self, tr: Track, t: float) -> bool:
        """Kept after this frame: seen recently enough, or held beside the robot (``blind``, :meth:`_hold_beside`)."""
        c, age = self.config, t - tr.last_seen
        if tr.hits < c.min_hits:
            return age <= c.tentative_time
        return age <= c.lost_time or tr.blind

    def _stand(self, tr: Track) -> None:
        """A track kept beside the robot stands where it was last seen: its state restarts there with zero velocity
        (std ``init_vel_std``, its position covariance kept), so a new detection of the person gates to it; its
        published radius keeps the position margin it had when last seen (seen_sigma): what stands there does not
        grow."""
        c = self.config
        tr.walked = tr.velocity.copy() if c.blind_walk and tr.moving else None
        P = np.zeros((4, 4))
        P[:2, :2] = tr.P[:2, :2]
        P[2, 2] = P[3, 3] = c.init_vel_std ** 2
        tr.s, tr.P = np.r_[tr.seen_xy, 0.0, 0.0], P
        tr.moving, tr.moved, tr.anchor, tr.trail = False, 0, tr.seen_xy.copy(), []
        if c.motion_model == "imm":
            imm.start(tr)

    def _birth(self, zk, box, dynamic: float, t: float) -> int:
        """A new track from a detection (a box completed from its first view, as later views will be); its id."""
        c = self.config
        P = np.diag([c.meas_std ** 2, c.meas_std ** 2, c.init_vel_std ** 2, c.init_vel_std ** 2])
        tr = Track(self.next_id, np.array([zk[0], zk[1], 0.0, 0.0]), P, float(zk[2]), t, t)
        self.next_id += 1
        remember_shape(c, tr, box.tolist())
        tr.box = box
        tr.dynamic = dynamic
        if box[0] == 1:
            zc = box_centres([tr], zk[None], box[None])[0, 0]
            tr.s[:2], tr.radius = zc[:2], float(zc[2])
        tr.anchor, tr.seen_xy = tr.s[:2].copy(), tr.s[:2].copy()
        if c.motion_model == "imm":
            imm.start(tr)
        self.tracks.append(tr)
        return tr.id

    def confirmed(self) -> List[Track]:
        return [tr for tr in self.tracks if tr.hits >= self.config.min_hits]

    def radius(self, tr: Track) -> float:
        """Published radius: r_track + robot_buffer + min(k_sigma sigma, max_margin) (module docstring)."""
        c = self.config
        sigma = tr.seen_sigma if tr.blind else tr.sigma
        return min(tr.radius, c.max_object_radius) + c.robot_buffer + min(c.k_sigma * sigma, c.max_margin)

    def obstacles(self, t: float) -> List[Obstacle]:
        """Confirmed tracks as core obstacles predicted to time t [s] (no state change); still ones with v = 0."""
        tracks = self.confirmed()
        if not tracks:
            return []
        c = self.config
        rows = np.zeros((len(tracks), 8))  # x, y, vx, vy (0: still), radius, and the track's x, y, time
        for k, tr in enumerate(tracks):
            # a still one coasts where last seen (hold_still); one kept beside the robot stands there (blind)
            held = tr.blind or (c.hold_still and not tr.moving and tr.seen_xy is not None)
            rows[k, 5:] = (tr.seen_xy if held else tr.s[:2]).tolist() + [tr.t]
            if tr.moving and not tr.blind:
                rows[k, 2:4] = tr.velocity
        rows[:, 4] = [self.radius(tr) for tr in tracks]
        walks = [(tr, tr.walked) for tr in tracks if tr.blind and tr.walked is not None]
        if walks:  # blind_walk: a walker kept beside the robot also walks on from where it was last seen
            extra = np.array([tr.seen_xy.tolist() + list(v) + [self.radius(tr)] + tr.seen_xy.tolist() + [tr.last_seen]
                              for tr, v in walks])
            rows = np.vstack([rows, extra])
        v = rows[:, 2:4]
        speed = np.hypot(v[:, 0], v[:, 1])
        fast = speed > c.max_speed
        if fast.any():
            v[fast] *= (c.max_speed / speed[fast])[:, None]
        rows[:, :2] = rows[:, 5:7] + v * np.maximum(t - rows[:, 7], 0.0)[:, None]
        return [Obstacle(*row[:5]) for row in rows.tolist()]

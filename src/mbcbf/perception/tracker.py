"""Constant-velocity Kalman tracks of circle detections, with gating, assignment, birth and death.

State of a track s = [x, y, vx, vy] in the filter's frame, covariance P (4, 4).  Between frames
(dt) the white-acceleration model predicts

    s <- F s,  P <- F P F^T + Q,   F = [[I, dt I], [0, I]],
    Q = a^2 [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]     (a = ``accel_std``),

and a detection z = (x, y) with R = ``meas_std``^2 I updates it (Joseph form).

Each frame:
1. every track is predicted to the frame's time;
2. gating: detection k may go to track i only when the squared Mahalanobis distance
   d^2 = nu^T (H P H^T + R)^-1 nu <= ``gate`` (chi-square, 2 dof; 9.21 is the 99 % quantile);
3. assignment: scipy's linear_sum_assignment on the d^2 matrix (gated pairs at a large cost,
   dropped afterwards);
4. birth: an unassigned detection starts a track with zero velocity and std ``init_vel_std``;
   a track is published (confirmed) once it has ``min_hits`` detections;
5. death: a track with no detection for ``lost_time`` is dropped (a tentative one after one missed
   frame).  Until then it is kept and published, predicted at constant velocity: its growing
   position uncertainty enlarges its radius (see below), so an obstacle that leaves the field of
   view, or is hidden for a moment, stays in the filter.  Coasting is bounded: a missed track whose
   predicted centre a laser sees through (``seen_free``, mbcbf.perception.scan.free_space) is dropped
   at once, so it never drifts into space the laser sees as free.

Boxes (a 2D laser sees one or two faces of a car): a box detection carries its visible rectangle
(yaw, extents l1, l2, and which side the sensor is on).  A track remembers the largest extents it has
shown (``box_memory`` detections, a high quantile), and the detection's centre is moved away from the
sensor along each axis by half the hidden extent, so the centre is the box's, not the visible face's.
The long axis is the one nearer the track's velocity when it moves, else the longer visible extent.

Static versus moving: a track is *moving* when its speed exceeds ``moving_speed``, its velocity is
significant (v^T P_v^-1 v > ``moving_gate``: two jittery detections of a new track are no motion), it
has ``moving_hits`` detections, its detections
are mostly not on static structure (``dynamic``: an average of the fraction of each detection's returns
that fall on cells the local map has seen occupied for long, mbcbf.perception.staticmap); it stays
moving until its speed falls below half that.  Released from the static cells it made itself: a
car that stood still made its own cells static, and its returns stay on them for a car's length after it
drives off.  A track keeps an *anchor*, where it stood (its position while slower than half ``moving_speed``,
the speed below which a moving track is stilled); once it moves significantly (faster than
``moving_speed`` with v^T P_v^-1 v > ``moving_gate``) and is more than ``release_distance`` from its
anchor, along its velocity, the static cells
it owns (mbcbf.perception.staticmap) no longer count against it: only other structure does (and the
average restarts at the release: it was measured against its own cells).  Only moving tracks are published with a velocity;
the others are published still (v = 0): structure stays still in the fixed frame.

The published obstacle (:meth:`Tracker.obstacles`): centre and velocity of the track, and

    radius = min(r_track, max_object_radius) + robot_buffer + min(k_sigma sqrt(lambda_max(P_xy)), max_margin)

(never above the configured limit max_object_radius + robot_buffer + max_margin), where r_track is an
exponential average (``radius_smoothing``) of the detections' radii, the robot buffer stands for half
the robot's length (as in the YAML obstacles) and the last term covers the position uncertainty
(k_sigma standard deviations along the worst axis, capped so that a long-lost track cannot grow to
contain the robot).  Velocities above ``max_speed`` are clipped to it.
"""
import math
from dataclasses import dataclass, field
from typing import List

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..config import FromDict
from ..obstacles import Obstacle

H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])
NO_MATCH = 1e9  # assignment cost of a gated-out pair


@dataclass(frozen=True)
class TrackerConfig(FromDict):
    """Parameters of the tracker (config/perception.yaml, section tracker)."""

    meas_std: float = 0.03  # std of a detection's centre [m]
    accel_std: float = 0.5  # white-acceleration std of the constant-velocity model [m/s^2]
    init_vel_std: float = 1.0  # velocity std of a new track [m/s]
    gate: float = 9.21  # chi-square gate on d^2 (2 dof; 9.21 = 99 %)
    min_hits: int = 2  # detections before a track is published
    lost_time: float = 0.5  # a confirmed track with no detection for this long is dropped [s]
    radius_smoothing: float = 0.2  # weight of a new detection's radius in the track's average
    robot_buffer: float = 0.45  # added to every radius: half the robot's length [m]
    k_sigma: float = 2.0  # position-uncertainty margin, in standard deviations
    max_margin: float = 0.3  # cap of that margin [m]
    max_speed: float = 2.0  # published velocities are clipped to this [m/s]
    gate_distance: float = 0.0  # detections within this of a track's centre are always gated in [m] (0 = none)
    max_jump: float = 0.6  # ... and detections farther than this never are, whatever the covariance [m]
    tentative_time: float = 0.15  # a tentative track not seen for longer than this is dropped [s]
    ego_match: float = 0.25  # a flat face moving as the sensor's foot on it moves (within this) is still [m/s]
    flat_width: float = 0.1  # a box detection at most this deep is a flat face [m]
    normal_incidence: float = 0.25  # ... seen at normal incidence when |cos(ray, face)| is below this
    induced_min_range: float = 1.5  # ... and farther than this (a near wall returns at any incidence: a segment) [m]
    prove_frames: int = 8  # a track moving this many frames in a row unexplained by the sensor's motion
                           # is a proven mover: the sensor-motion test no longer stills it
    moving_speed: float = 0.15  # a track faster than this (and not on static structure) is moving [m/s]
    moving_gate: float = 4.0  # ... and its velocity significant: v^T P_v^-1 v above this (chi-square, 2 dof: 86 %)
    moving_hits: int = 5  # ... and it has been detected this often
    release_distance: float = 0.15  # a track moving significantly this far from where it stood, along its
                                    # velocity, is no longer held still by the static cells it made [m]
    dynamic_threshold: float = 0.5  # ... "not on static structure": average dynamic fraction above this
    dynamic_smoothing: float = 0.3  # weight of a new detection's dynamic fraction in that average
    box_memory: int = 40  # box extents remembered per track (detections)
    depth_prior: float = 0.5  # a box is taken at least this fraction of its length deep (its far faces are
                              # hidden from a 2D laser; a car is about half as wide as long)
    max_object_radius: float = 0.6  # published radius = min(r_track, this) + robot_buffer + margin [m]

    def __post_init__(self):
        for name in ("meas_std", "accel_std", "init_vel_std", "gate", "lost_time", "max_speed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number > 0; got {value!r}")
        for name in ("robot_buffer", "k_sigma", "max_margin", "gate_distance", "moving_speed", "max_jump",
                     "induced_min_range",
                     "moving_gate", "tentative_time", "ego_match", "flat_width", "release_distance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number >= 0; got {value!r}")
        if not 0 < self.radius_smoothing <= 1:
            raise ValueError(f"TrackerConfig.radius_smoothing must be in (0, 1]; got {self.radius_smoothing!r}")
        for name in ("dynamic_threshold", "dynamic_smoothing", "depth_prior"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"TrackerConfig.{name} must be in [0, 1]; got {getattr(self, name)!r}")
        if not 0 <= self.normal_incidence <= 1:
            raise ValueError(f"TrackerConfig.normal_incidence must be in [0, 1]; got {self.normal_incidence!r}")
        if not 0 < self.max_object_radius < math.inf:
            raise ValueError(f"TrackerConfig.max_object_radius must be > 0; got {self.max_object_radius!r}")
        if isinstance(self.moving_hits, bool) or not isinstance(self.moving_hits, int) or self.moving_hits < 1:
            raise ValueError(f"TrackerConfig.moving_hits must be an integer >= 1; got {self.moving_hits!r}")
        if isinstance(self.prove_frames, bool) or not isinstance(self.prove_frames, int) or self.prove_frames < 1:
            raise ValueError(f"TrackerConfig.prove_frames must be an integer >= 1; got {self.prove_frames!r}")
        if isinstance(self.box_memory, bool) or not isinstance(self.box_memory, int) or self.box_memory < 1:
            raise ValueError(f"TrackerConfig.box_memory must be an integer >= 1; got {self.box_memory!r}")
        if isinstance(self.min_hits, bool) or not isinstance(self.min_hits, int) or self.min_hits < 1:
            raise ValueError(f"TrackerConfig.min_hits must be an integer >= 1; got {self.min_hits!r}")


@dataclass
class Track:
    id: int
    s: np.ndarray  # [x, y, vx, vy], shape (4,)
    P: np.ndarray  # shape (4, 4)
    radius: float  # averaged detection radius [m] (no buffer)
    t: float  # time of s and P [s]
    last_seen: float  # time of the last detection [s]
    hits: int = 1
    misses: int = 0  # frames in a row without a detection
    dynamic: float = 1.0  # average fraction of a detection's returns off static structure
    moving: bool = False  # published with its velocity (module docstring: static versus moving)
    extents: list = field(default_factory=list)  # box: recent (long, short) visible extents [m]
    dims: tuple = (0.0, 0.0)  # box: remembered (long, short) extents [m] (Tracker._shape)
    face: tuple = (0.0, 0.0, 0.0, 0.0)  # last detection: (shape, yaw, l1, l2)
    moved: int = 0  # frames in a row it moved in a way the sensor's motion does not explain (<= prove_frames)
    anchor: np.ndarray = None  # where it stood: its position while not significantly moving (module docstring)
    released: bool = False  # the last detection's own static cells did not count against it

    @property
    def sigma(self) -> float:
        """sqrt of the largest eigenvalue of the position covariance [m]."""
        a, b, d = self.P[0, 0], self.P[0, 1], self.P[1, 1]  # largest eigenvalue of a symmetric 2 x 2
        return math.sqrt(max(0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b * b), 0.0))


@dataclass
class Tracker:
    """Multi-target tracker: :meth:`update` with each frame's detections, :meth:`obstacles` to publish."""

    config: TrackerConfig = field(default_factory=TrackerConfig)
    tracks: List[Track] = field(default_factory=list)
    next_id: int = 0
    t: float = -math.inf  # time of the last frame [s]
    moving_detections: list = field(default_factory=list)  # the last frame's detections given to moving tracks
    detection_ids: np.ndarray = None  # the last frame's track id per detection as given (-1: dropped row)

    def _q(self, dt):
        a2 = self.config.accel_std ** 2
        q = np.zeros((4, 4))
        q[:2, :2] = np.eye(2) * dt ** 3 / 3
        q[:2, 2:] = q[2:, :2] = np.eye(2) * dt ** 2 / 2
        q[2:, 2:] = np.eye(2) * dt
        return a2 * q

    def _predict(self, tr: Track, t: float):
        dt = t - tr.t
        if dt <= 0:
            return
        F = np.eye(4)
        F[0, 2] = F[1, 3] = dt
        tr.s = F @ tr.s
        tr.P = F @ tr.P @ F.T + self._q(dt)
        tr.t = t

    def update(self, t: float, detections, boxes=None, dynamic=None, seen_free=None, ego_velocity=None,
               sensor=None, owned=None, static_at=None) -> None:
        """One frame at time t [s]: detections (K, 3) = (x, y, r) in the filter's frame.

        boxes (K, 5) = (shape, yaw, l1, l2, side) per detection (mbcbf.perception.scan; None: all round);
        dynamic (K,) = fraction of each detection's returns off static structure (None: 1, unknown);
        seen_free(xy (n, 2)) -> bool (n,): the laser sees through these points (None: never);
        ego_velocity (2,), sensor (2,): the sensor's velocity and position in the filter's frame (None: unknown);
        owned = (owner (K,), own (K,)): per detection, the track owning most of its static cells and the fraction
        of its returns static only by that owner's cells (mbcbf.perception.staticmap.StaticMap.static_owned).
        A frame older than the last one is ignored (out-of-order message); NaN rows are dropped.
        """
        t = float(t)
        self.moving_detections = []
        z = np.asarray(detections, dtype=float).reshape(-1, 3)
        self.detection_ids = np.full(len(z), -1, dtype=np.int64)
        if not math.isfinite(t) or t < self.t:
            return
        bx = np.zeros((len(z), 5)) if boxes is None else np.asarray(boxes, dtype=float).reshape(-1, 5)
        dyn = np.ones(len(z)) if dynamic is None else np.asarray(dynamic, dtype=float).reshape(-1)
        own_id, own = ((np.full(len(z), -1), np.zeros(len(z))) if owned is None
                       else (np.asarray(owned[0]).reshape(-1), np.asarray(owned[1], dtype=float).reshape(-1)))
        keep = np.isfinite(z).all(axis=1) & (z[:, 2] > 0) & np.isfinite(bx).all(axis=1) & np.isfinite(dyn)
        z, bx, dyn, own_id, own = z[keep], bx[keep], dyn[keep], own_id[keep], own[keep]
        self.t = t
        c = self.config
        self._predict_all(t)
        R = np.eye(2) * c.meas_std ** 2
        assigned, centred = {}, None
        if self.tracks and len(z):
            centred = self.box_centres(z, bx)  # (T, K, 3)
            pos = np.array([tr.s[:2] for tr in self.tracks])
            S = np.array([tr.P[:2, :2] for tr in self.tracks]) + R
            nu = centred[:, :, :2] - pos[:, None, :]
            det = S[:, 0, 0] * S[:, 1, 1] - S[:, 0, 1] * S[:, 1, 0]  # d^2 = nu^T S^-1 nu, 2 x 2 inverse written out
            d2 = (S[:, None, 1, 1] * nu[..., 0] ** 2 - 2 * S[:, None, 0, 1] * nu[..., 0] * nu[..., 1]
                  + S[:, None, 0, 0] * nu[..., 1] ** 2) / det[:, None]
            dist = np.hypot(nu[..., 0], nu[..., 1])
            ok = ((d2 <= c.gate) | (dist <= c.gate_distance)) & (dist <= c.max_jump)
            cost = np.where(ok, d2, NO_MATCH)
            rows, cols = linear_sum_assignment(cost)
            assigned = {int(i): int(k) for i, k in zip(rows, cols) if cost[i, k] < NO_MATCH}
        missed = []
        for i, tr in enumerate(self.tracks):
            if i in assigned:
                k = assigned[i]
                self._correct(tr, centred[i, k], R)
                self._shape(tr, bx[k])
                a = c.dynamic_smoothing
                released = own_id[k] == tr.id and self._released(tr)
                frac = float(dyn[k]) + (float(own[k]) if released else 0.0)
                # the average so far counted its own cells against it: it restarts at release
                tr.dynamic = frac if released and not tr.released else (1.0 - a) * tr.dynamic + a * frac
                tr.released = released
                tr.last_seen, tr.hits, tr.misses = t, tr.hits + 1, 0
            else:
                tr.misses += 1
                missed.append(i)
            self._classify(tr, ego_velocity, sensor)
        index = np.flatnonzero(keep)  # detections as given (rows dropped above are not counted)
        for i, k in assigned.items():
            self.detection_ids[index[k]] = self.tracks[i].id
        self.moving_detections = sorted(int(index[k]) for i, k in assigned.items() if self.tracks[i].moving)
        gone = set()
        if static_at is not None and missed:  # a coasting mover where the map has structure is that structure
            held = [i for i in missed if self.tracks[i].moving]
            if held:
                for i, on in zip(held, static_at(np.array([self.tracks[i].s[:2] for i in held]))):
                    if on:
                        self.tracks[i].moving, self.tracks[i].moved = False, 0
        if seen_free is not None and missed:
            free = seen_free(np.array([self.tracks[i].s[:2] for i in missed]))
            gone = {i for i, f in zip(missed, free) if f}
        self.tracks = [tr for i, tr in enumerate(self.tracks) if i not in gone and self._alive(tr, t)]
        used = set(assigned.values())
        for k in range(len(z)):
            if k not in used:
                self._birth(z[k], t)
                tr = self.tracks[-1]
                self.detection_ids[index[k]] = tr.id
                self._shape(tr, bx[k])
                tr.dynamic = float(dyn[k])
                if bx[k, 0] == 1:  # the box completed from its first view, as later views will be
                    saved, self.tracks = self.tracks, [tr]
                    zc = self.box_centres(z[k:k + 1], bx[k:k + 1])[0, 0]
                    self.tracks = saved
                    tr.s[:2], tr.radius = zc[:2], float(zc[2])
                tr.anchor = tr.s[:2].copy()

    def _predict_all(self, t: float):
        """Every track predicted to t (they share the last frame's time; see :meth:`_predict`)."""
        late = [tr for tr in self.tracks if t > tr.t]
        if not late:
            return
        dts = {tr.t for tr in late}
        if len(dts) > 1:
            for tr in late:
                self._predict(tr, t)
            return
        dt = t - late[0].t
        F = np.eye(4)
        F[0, 2] = F[1, 3] = dt
        Q = self._q(dt)
        s = np.array([tr.s for tr in late]) @ F.T
        P = np.einsum("ij,njk,lk->nil", F, np.array([tr.P for tr in late]), F) + Q
        for k, tr in enumerate(late):
            tr.s, tr.P, tr.t = s[k], P[k], t

    def box_centres(self, z: np.ndarray, bx: np.ndarray) -> np.ndarray:
        """Detections (K, 3) as each track (T) would see them, shape (T, K, 3): each box completed to the
        track's remembered extents (module docstring); round detections unchanged."""
        T = len(self.tracks)
        out = np.broadcast_to(z, (T,) + z.shape).copy()
        box = bx[:, 0] == 1
        if not box.any() or T == 0:
            return out
        dims = np.array([tr.dims for tr in self.tracks])  # (T, 2)
        L, W = dims[:, 0:1], dims[:, 1:2]
        vel = np.array([tr.s[2:] for tr in self.tracks])
        use_v = np.array([tr.moving for tr in self.tracks])[:, None] & (np.hypot(vel[:, 0], vel[:, 1]) > 0)[:, None]
        heading = np.arctan2(vel[:, 1], vel[:, 0])[:, None]
        yaw, l1, l2, side = bx[box, 1][None], bx[box, 2][None], bx[box, 3][None], bx[box, 4].astype(int)[None]
        long1 = np.where(use_v, np.abs(np.cos(yaw - heading)) >= np.abs(np.sin(yaw - heading)), l1 >= l2)
        e1 = np.where(long1, np.maximum(l1, L), np.maximum(l1, W))
        e2 = np.where(long1, np.maximum(l2, W), np.maximum(l2, L))
        s1 = np.where(side & 1, -0.5, 0.5) * (e1 - l1)
        s2 = np.where(side & 2, -0.5, 0.5) * (e2 - l2)
        cs, sn = np.cos(yaw), np.sin(yaw)
        out[:, box, 0] += s1 * cs - s2 * sn
        out[:, box, 1] += s1 * sn + s2 * cs
        out[:, box, 2] = np.maximum(z[box, 2][None] + np.hypot(s1, s2), 0.5 * np.hypot(e1, e2))
        return out

    def _shape(self, tr: Track, box):
        """Remember a box detection's (long, short) extents.  The track's dims: the 0.9 quantile of the
        long extents, and of the short ones among detections that showed two faces (deeper than
        ``flat_width``): one face says nothing of the depth behind it."""
        tr.face = (box[0], box[1], box[2], box[3])
        if box[0] == 1:
            tr.extents.append((max(box[2], box[3]), min(box[2], box[3])))
            del tr.extents[:-self.config.box_memory]
            if len(tr.extents) > 10 and len(tr.extents) % 4:
                return  # the quantiles move slowly: refreshed every 4th detection once there are 10
            longs = sorted(e[0] for e in tr.extents)
            shorts = sorted(e[1] for e in tr.extents if e[1] > self.config.flat_width)
            L = longs[int(0.9 * (len(longs) - 1))]
            W = shorts[int(0.9 * (len(shorts) - 1))] if shorts else 0.0
            tr.dims = (L, min(max(W, self.config.depth_prior * L), L))

    def ego_induced(self, tr: Track, ego_velocity, sensor) -> bool:
        """A flat face whose motion is the sensor's own along it: the foot of the laser's view on a long
        wall (the only part a dark or shiny wall returns: near normal incidence) slides with the sensor
        at (v_e . u) u, u the face's direction.  True when the face is seen at normal incidence (within
        ``normal_incidence`` of cos), farther than ``induced_min_range`` (a near wall returns at every
        incidence, so it is a long segment, not a patch), and the track moves so, within ``ego_match``."""
        c = self.config
        shape, yaw, l1, l2 = tr.face
        if (ego_velocity is None or sensor is None or shape != 1 or min(l1, l2) > c.flat_width
                or math.hypot(ego_velocity[0], ego_velocity[1]) <= c.ego_match):
            return False
        u = np.array([math.cos(yaw), math.sin(yaw)]) if l1 >= l2 else np.array([-math.sin(yaw), math.cos(yaw)])
        ray = tr.s[:2] - np.asarray(sensor, dtype=float)
        dist = float(np.hypot(*ray))
        if dist < c.induced_min_range or abs(float(ray @ u)) / dist > c.normal_incidence:
            return False
        along = float(np.dot(ego_velocity, u))
        return abs(along) > c.ego_match and float(np.hypot(*(tr.s[2:] - along * u))) <= c.ego_match

    def _significant(self, tr: Track) -> bool:
        """Faster than ``moving_speed`` with a significant velocity (v^T P_v^-1 v > ``moving_gate``)."""
        v, Pv = tr.s[2:], tr.P[2:, 2:]
        if math.hypot(v[0], v[1]) <= self.config.moving_speed:
            return False
        det = Pv[0, 0] * Pv[1, 1] - Pv[0, 1] * Pv[1, 0]
        d2 = (Pv[1, 1] * v[0] ** 2 - 2 * Pv[0, 1] * v[0] * v[1] + Pv[0, 0] * v[1] ** 2) / det if det > 0 else 0.0
        return d2 > self.config.moving_gate

    def _released(self, tr: Track) -> bool:
        """The track drove off from where it stood (module docstring); its anchor follows it while it stands."""
        if tr.anchor is None or math.hypot(tr.s[2], tr.s[3]) <= 0.5 * self.config.moving_speed:
            tr.anchor = tr.s[:2].copy()
        if not self._significant(tr):
            return False
        d = tr.s[:2] - tr.anchor
        return math.hypot(d[0], d[1]) > self.config.release_distance and float(d @ tr.s[2:]) > 0

    def _classify(self, tr: Track, ego_velocity=None, sensor=None):
        c = self.config
        speed = math.hypot(tr.s[2], tr.s[3])
        induced = tr.moved < c.prove_frames and self.ego_induced(tr, ego_velocity, sensor)
        if tr.dynamic < c.dynamic_threshold or induced:
            tr.moving = False
        elif tr.moving:
            tr.moving = speed > 0.5 * c.moving_speed
        else:
            tr.moving = self._significant(tr) and tr.hits >= c.moving_hits
        if not tr.moving:
            tr.moved = 0
        elif not induced:
            tr.moved = min(tr.moved + 1, c.prove_frames)


    def _correct(self, tr: Track, zk, R):
        S = tr.P[:2, :2] + R
        det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
        K = tr.P[:, :2] @ (np.array([[S[1, 1], -S[0, 1]], [-S[1, 0], S[0, 0]]]) / det)  # S^-1 of a 2 x 2
        tr.s = tr.s + K @ (zk[:2] - tr.s[:2])
        IKH = np.eye(4) - K @ H
        tr.P = IKH @ tr.P @ IKH.T + K @ R @ K.T
        a = self.config.radius_smoothing
        tr.radius = (1.0 - a) * tr.radius + a * float(zk[2])

    def _alive(self, tr: Track, t: float) -> bool:
        if tr.hits < self.config.min_hits:
            return t - tr.last_seen <= self.config.tentative_time
        return t - tr.last_seen <= self.config.lost_time

    def _birth(self, zk, t: float):
        c = self.config
        P = np.diag([c.meas_std ** 2, c.meas_std ** 2, c.init_vel_std ** 2, c.init_vel_std ** 2])
        self.tracks.append(Track(self.next_id, np.array([zk[0], zk[1], 0.0, 0.0]), P, float(zk[2]), t, t))
        self.next_id += 1

    def confirmed(self) -> List[Track]:
        return [tr for tr in self.tracks if tr.hits >= self.config.min_hits]

    def radius(self, tr: Track) -> float:
        """Published radius: r_track + robot_buffer + min(k_sigma sigma, max_margin) (module docstring)."""
        c = self.config
        return min(tr.radius, c.max_object_radius) + c.robot_buffer + min(c.k_sigma * tr.sigma, c.max_margin)

    def obstacles(self, t: float) -> List[Obstacle]:
        """Confirmed tracks as core obstacles predicted to time t [s] (no state change); still ones with v = 0."""
        out = []
        for tr in self.confirmed():
            dt = max(t - tr.t, 0.0)
            v = tr.s[2:].copy() if tr.moving else np.zeros(2)
            speed = float(np.hypot(*v))
            if speed > self.config.max_speed:
                v *= self.config.max_speed / speed
            p = tr.s[:2] + v * dt
            out.append(Obstacle(float(p[0]), float(p[1]), float(v[0]), float(v[1]), self.radius(tr)))
        return out

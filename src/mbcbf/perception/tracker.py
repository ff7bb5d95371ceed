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
   view, or is hidden for a moment, stays in the filter.

The published obstacle (:meth:`Tracker.obstacles`): centre and velocity of the track, and

    radius = r_track + robot_buffer + min(k_sigma sqrt(lambda_max(P_xy)), max_margin)

where r_track is an exponential average (``radius_smoothing``) of the detections' radii, the robot
buffer stands for half the robot's length (as in the YAML obstacles) and the last term covers the
position uncertainty (k_sigma standard deviations along the worst axis, capped so that a long-lost
track cannot grow to contain the robot).  Velocities above ``max_speed`` are clipped to it.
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
    lost_time: float = 2.0  # a confirmed track with no detection for this long is dropped [s]
    radius_smoothing: float = 0.2  # weight of a new detection's radius in the track's average
    robot_buffer: float = 0.45  # added to every radius: half the robot's length [m]
    k_sigma: float = 2.0  # position-uncertainty margin, in standard deviations
    max_margin: float = 0.3  # cap of that margin [m]
    max_speed: float = 2.0  # published velocities are clipped to this [m/s]

    def __post_init__(self):
        for name in ("meas_std", "accel_std", "init_vel_std", "gate", "lost_time", "max_speed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number > 0; got {value!r}")
        for name in ("robot_buffer", "k_sigma", "max_margin"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number >= 0; got {value!r}")
        if not 0 < self.radius_smoothing <= 1:
            raise ValueError(f"TrackerConfig.radius_smoothing must be in (0, 1]; got {self.radius_smoothing!r}")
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

    @property
    def sigma(self) -> float:
        """sqrt of the largest eigenvalue of the position covariance [m]."""
        return math.sqrt(max(float(np.linalg.eigvalsh(self.P[:2, :2])[-1]), 0.0))


@dataclass
class Tracker:
    """Multi-target tracker: :meth:`update` with each frame's detections, :meth:`obstacles` to publish."""

    config: TrackerConfig = field(default_factory=TrackerConfig)
    tracks: List[Track] = field(default_factory=list)
    next_id: int = 0
    t: float = -math.inf  # time of the last frame [s]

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

    def update(self, t: float, detections) -> None:
        """One frame at time t [s]: detections (K, 3) = (x, y, r) in the filter's frame.

        A frame older than the last one is ignored (out-of-order message); NaN rows are dropped.
        """
        t = float(t)
        if not math.isfinite(t) or t < self.t:
            return
        z = np.asarray(detections, dtype=float).reshape(-1, 3)
        z = z[np.isfinite(z).all(axis=1) & (z[:, 2] > 0)]
        self.t = t
        c = self.config
        for tr in self.tracks:
            self._predict(tr, t)
        R = np.eye(2) * c.meas_std ** 2
        assigned = {}
        if self.tracks and len(z):
            cost = np.full((len(self.tracks), len(z)), NO_MATCH)
            for i, tr in enumerate(self.tracks):
                Sinv = np.linalg.inv(tr.P[:2, :2] + R)
                nu = z[:, :2] - tr.s[:2]
                d2 = np.einsum("ki,ij,kj->k", nu, Sinv, nu)
                cost[i] = np.where(d2 <= c.gate, d2, NO_MATCH)
            rows, cols = linear_sum_assignment(cost)
            assigned = {int(i): int(k) for i, k in zip(rows, cols) if cost[i, k] < NO_MATCH}
        for i, tr in enumerate(self.tracks):
            if i in assigned:
                self._correct(tr, z[assigned[i]], R)
                tr.last_seen, tr.hits, tr.misses = t, tr.hits + 1, 0
            else:
                tr.misses += 1
        self.tracks = [tr for tr in self.tracks if self._alive(tr, t)]
        used = set(assigned.values())
        for k in range(len(z)):
            if k not in used:
                self._birth(z[k], t)

    def _correct(self, tr: Track, zk, R):
        S = tr.P[:2, :2] + R
        K = tr.P[:, :2] @ np.linalg.inv(S)
        tr.s = tr.s + K @ (zk[:2] - tr.s[:2])
        IKH = np.eye(4) - K @ H
        tr.P = IKH @ tr.P @ IKH.T + K @ R @ K.T
        a = self.config.radius_smoothing
        tr.radius = (1.0 - a) * tr.radius + a * float(zk[2])

    def _alive(self, tr: Track, t: float) -> bool:
        if tr.hits < self.config.min_hits:
            return tr.misses == 0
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
        return tr.radius + c.robot_buffer + min(c.k_sigma * tr.sigma, c.max_margin)

    def obstacles(self, t: float) -> List[Obstacle]:
        """Confirmed tracks as core obstacles predicted to time t [s] (no state change)."""
        out = []
        for tr in self.confirmed():
            dt = max(t - tr.t, 0.0)
            v = tr.s[2:].copy()
            speed = float(np.hypot(*v))
            if speed > self.config.max_speed:
                v *= self.config.max_speed / speed
            p = tr.s[:2] + v * dt
            out.append(Obstacle(float(p[0]), float(p[1]), float(v[0]), float(v[1]), self.radius(tr)))
        return out

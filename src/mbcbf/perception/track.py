"""One track's constant-velocity Kalman filter: state, prediction, correction (mbcbf.perception.tracker).

State s = [x, y, vx, vy] in the filter's frame, covariance P (4, 4).  Between frames (dt) the
white-acceleration model predicts

    s <- F s,  P <- F P F^T + Q,   F = [[I, dt I], [0, I]],
    Q = a^2 [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]     (a = ``accel_std``),

and a detection z = (x, y) with R = ``meas_std``^2 I updates it (Joseph form).
"""
import math
from dataclasses import dataclass, field
from typing import List

import numpy as np

H = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]])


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
    moving: bool = False  # published with its velocity (mbcbf.perception.motion)
    extents: list = field(default_factory=list)  # box: recent (long, short) visible extents [m]
    dims: tuple = (0.0, 0.0)  # box: remembered (long, short) extents [m] (mbcbf.perception.boxes)
    face: tuple = (0.0, 0.0, 0.0, 0.0)  # last detection: (shape, yaw, l1, l2)
    box: np.ndarray = None  # last detection's box row (shape, yaw, l1, l2, side) (None: none yet)
    moved: int = 0  # frames in a row it moved in a way the sensor's motion does not explain (<= prove_frames)
    anchor: np.ndarray = None  # where it stood (mbcbf.perception.motion.released)
    released: bool = False  # the last detection's own static cells did not count against it
    occluded: bool = False  # the last detection had an end hidden by something nearer
    mu: np.ndarray = None  # IMM: (still, constant-velocity) mode probabilities (None: a plain CV filter)
    ms: np.ndarray = None  # IMM: the models' states (2, 4) (mbcbf.perception.imm)
    mP: np.ndarray = None  # IMM: the models' covariances (2, 4, 4)
    seen_xy: np.ndarray = None  # centre after its last detection (TrackerConfig.hold_still publishes it when still)
    seen_sigma: float = 0.0  # sigma after its last detection (the published margin while kept beside the robot)
    trail: list = field(default_factory=list)  # (t, x, y): its detected centres within moving_window (motion)
    walked: np.ndarray = None  # the velocity it was published moving with when it was kept beside the robot
    # (TrackerConfig.blind_walk), else None
    blind: bool = False  # kept past lost_time beside the robot, out of the sensors' view (TrackerConfig.blind_radius)

    @property
    def velocity(self) -> np.ndarray:
        """Velocity given that it moves (published when moving): the constant-velocity model's under an IMM
        (the mixture s[2:] shrinks it by that model's probability), else the filter's [m/s]."""
        return self.s[2:] if self.ms is None else self.ms[1, 2:]

    @property
    def sigma(self) -> float:
        """sqrt of the largest eigenvalue of the position covariance [m]."""
        a, b, d = self.P[0, 0], self.P[0, 1], self.P[1, 1]  # largest eigenvalue of a symmetric 2 x 2
        return math.sqrt(max(0.5 * (a + d) + math.sqrt(0.25 * (a - d) ** 2 + b * b), 0.0))


def process_noise(accel_std: float, dt: float) -> np.ndarray:
    """Q (4, 4) of the white-acceleration model over dt [s]."""
    a2, q = accel_std ** 2, np.zeros((4, 4))
    q[0, 0] = q[1, 1] = a2 * (dt ** 3 / 3)
    q[0, 2] = q[1, 3] = q[2, 0] = q[3, 1] = a2 * (dt ** 2 / 2)
    q[2, 2] = q[3, 3] = a2 * dt
    return q


def transition(dt: float) -> np.ndarray:
    F = np.eye(4)
    F[0, 2] = F[1, 3] = dt
    return F


EYE4 = np.eye(4)


def predict(tr: Track, t: float, accel_std: float) -> None:
    """One track predicted to t (nothing when t is not later than the track's time)."""
    dt = t - tr.t
    if dt <= 0:
        return
    F = transition(dt)
    tr.s = F @ tr.s
    tr.P = F @ tr.P @ F.T + process_noise(accel_std, dt)
    tr.t = t


def predict_all(tracks: List[Track], t: float, accel_std: float) -> None:
    """Every track predicted to t; at once when they share their time (as after every frame)."""
    late = [tr for tr in tracks if t > tr.t]
    if not late:
        return
    if len({tr.t for tr in late}) > 1:
        for tr in late:
            predict(tr, t, accel_std)
        return
    dt = t - late[0].t
    F = transition(dt)
    s = np.array([tr.s for tr in late]) @ F.T
    P = np.einsum("ij,njk,lk->nil", F, np.array([tr.P for tr in late]), F) + process_noise(accel_std, dt)
    for k, tr in enumerate(late):
        tr.s, tr.P, tr.t = s[k], P[k], t


def correct(tr: Track, zk, R: np.ndarray, radius_smoothing: float) -> None:
    """Kalman update with the detection zk = (x, y, r) (Joseph form); the radius averaged."""
    S = tr.P[:2, :2] + R
    det = S[0, 0] * S[1, 1] - S[0, 1] * S[1, 0]
    K = tr.P[:, :2] @ (np.array([[S[1, 1], -S[0, 1]], [-S[1, 0], S[0, 0]]]) / det)  # S^-1 of a 2 x 2
    tr.s = tr.s + K @ (zk[:2] - tr.s[:2])
    IKH = np.eye(4) - K @ H
    tr.P = IKH @ tr.P @ IKH.T + K @ R @ K.T
    a = radius_smoothing
    tr.radius = (1.0 - a) * tr.radius + a * float(zk[2])


def correct_all(tracks: List[Track], z: np.ndarray, meas_std: float, radius_smoothing: float) -> None:
    """:func:`correct` of each track with its detection z (T, 3), at once."""
    if not tracks:
        return
    P = np.array([tr.P for tr in tracks])
    s = np.array([tr.s for tr in tracks])
    r2 = meas_std ** 2
    a, b, c, d = P[:, 0, 0] + r2, P[:, 0, 1], P[:, 1, 0], P[:, 1, 1] + r2  # S = P_xy + R
    Sinv = np.empty((len(P), 2, 2))  # S^-1 of a 2 x 2
    Sinv[:, 0, 0], Sinv[:, 0, 1], Sinv[:, 1, 0], Sinv[:, 1, 1] = d, -b, -c, a
    Sinv /= (a * d - b * c)[:, None, None]
    K = P[:, :, :2] @ Sinv  # (T, 4, 2)
    s = s + (K @ (z[:, :2] - s[:, :2])[:, :, None])[:, :, 0]
    IKH = EYE4 - K @ H
    P = IKH @ P @ IKH.transpose(0, 2, 1) + r2 * (K @ K.transpose(0, 2, 1))
    w = radius_smoothing
    for k, (tr, r) in enumerate(zip(tracks, z[:, 2].tolist())):
        tr.s, tr.P = s[k], P[k]
        tr.radius = (1.0 - w) * tr.radius + w * r


def significant(tr: Track, speed: float, gate: float) -> bool:
    """Faster than speed [m/s] with a significant velocity: v^T P_v^-1 v > gate (chi-square, 2 dof)."""
    v, Pv = tr.s[2:], tr.P[2:, 2:]
    if math.hypot(v[0], v[1]) <= speed:
        return False
    det = Pv[0, 0] * Pv[1, 1] - Pv[0, 1] * Pv[1, 0]
    d2 = (Pv[1, 1] * v[0] ** 2 - 2 * Pv[0, 1] * v[0] * v[1] + Pv[0, 0] * v[1] ** 2) / det if det > 0 else 0.0
    return d2 > gate

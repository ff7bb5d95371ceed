"""Interacting multiple models (IMM) of a track: *still* and *constant velocity* (mbcbf.perception.tracker).

Two models share the state s = [x, y, vx, vy]:

- still (model 0): the object stands; its velocity is 0 and its position a slow random walk,
      F0 = diag(1, 1, 0, 0),  Q0 = diag(q, q, 0, 0),  q = ``still_std``^2 dt;
- constant velocity (model 1): the white-acceleration model of mbcbf.perception.track (``accel_std``).

Each frame (Bar-Shalom, Li and Kirubarajan, Estimation with Applications to Tracking and Navigation, 11.6.6),
with the Markov switching matrix Pi = [[1 - p, p], [p, 1 - p]], p = 1 - exp(-``switch_rate`` dt):
1. mixing: c_j = sum_i Pi_ij mu_i (the predicted mode probabilities), mu_i|j = Pi_ij mu_i / c_j,
   s0_j = sum_i mu_i|j s_i,  P0_j = sum_i mu_i|j (P_i + (s_i - s0_j)(s_i - s0_j)^T);
2. each model predicts s0_j, P0_j with its F_j, Q_j;
3. a detection z updates each model's Kalman filter (Joseph form), with likelihood
   L_j = N(z - H s_j; 0, H P_j H^T + R), and mu_j = c_j L_j / sum_k c_k L_k (a missed frame keeps c);
4. the published estimate is the mixture: s = sum_j mu_j s_j, P = sum_j mu_j (P_j + (s_j - s)(s_j - s)^T).

Gating (mbcbf.perception.tracker) uses the constant-velocity model's prediction and covariance, the wider
of the two, so a standing target that starts to move stays in its gate.

mu_1 (the constant-velocity mode probability, ``Track.mu[1]``) is the evidence that the object moves,
accumulated over the frames (a sequential likelihood-ratio test): a car starting from rest makes the
still model's predictions fall behind frame after frame, and mu_1 rises before its velocity alone is
significant; a wall or a standing person keeps being explained by the still model, with a smaller
predicted covariance, so mu_1 stays low.  mbcbf.perception.motion uses it for still versus moving.
"""
import math
from typing import List

import numpy as np

from .track import H, Track, process_noise, transition

STILL, CV = 0, 1


def models(dt: float, accel_std: float, still_std: float):
    """F (2, 4, 4) and Q (2, 4, 4) of the still and constant-velocity models over dt [s]."""
    F = np.stack([np.diag([1.0, 1.0, 0.0, 0.0]), transition(dt)])
    Q = np.stack([np.diag([still_std ** 2 * dt] * 2 + [0.0, 0.0]), process_noise(accel_std, dt)])
    return F, Q


def switching(dt: float, switch_rate: float) -> np.ndarray:
    """Pi (2, 2): Pi[i, j] = probability of going from model i to model j within dt [s]."""
    p = 1.0 - math.exp(-switch_rate * dt)
    return np.array([[1.0 - p, p], [p, 1.0 - p]])


def combine(mu: np.ndarray, ms: np.ndarray, mP: np.ndarray):
    """Mixture of the models: mu (N, 2), ms (N, 2, 4), mP (N, 2, 4, 4) -> s (N, 4), P (N, 4, 4)."""
    s = (mu[:, None, :] @ ms)[:, 0]
    d = ms - s[:, None, :]
    P = np.sum(mu[:, :, None, None] * (mP + d[:, :, :, None] * d[:, :, None, :]), axis=1)
    return s, P


def start(tr: Track, prior: float = 0.5) -> None:
    """A new track's models: still at its position (v = 0 exactly), constant velocity with its s and P;
    mode probabilities (1 - prior, prior): a new track is as likely to move as to stand."""
    P0 = np.zeros((4, 4))
    P0[:2, :2] = tr.P[:2, :2]
    tr.ms = np.stack([np.r_[tr.s[:2], 0.0, 0.0], tr.s])
    tr.mP = np.stack([P0, tr.P])
    tr.mu = np.array([1.0 - prior, prior])
    tr.s, tr.P = (a[0] for a in combine(tr.mu[None], tr.ms[None], tr.mP[None]))


def predict_all(tracks: List[Track], t: float, accel_std: float, still_std: float, switch_rate: float) -> None:
    """Steps 1-2 of the module docstring for every track later than t (grouped by their time)."""
    late = [tr for tr in tracks if t > tr.t]
    for t0 in sorted({tr.t for tr in late}):
        group = [tr for tr in late if tr.t == t0]
        dt = t - t0
        F, Q = models(dt, accel_std, still_std)
        Pi = switching(dt, switch_rate)
        mu = np.array([tr.mu for tr in group])
        ms = np.array([tr.ms for tr in group])
        mP = np.array([tr.mP for tr in group])
        c = mu @ Pi  # (N, 2)
        w = mu[:, :, None] * Pi[None] / c[:, None, :]  # w[n, i, j] = mu_i|j
        s0 = np.swapaxes(w, 1, 2) @ ms  # (N, j, 4)
        P0 = np.empty_like(mP)
        for j in (STILL, CV):
            d = ms - s0[:, j, None, :]  # (N, i, 4)
            P0[:, j] = np.sum(w[:, :, j, None, None] * (mP + d[:, :, :, None] * d[:, :, None, :]), axis=1)
        ms = np.stack([s0[:, j] @ F[j].T for j in (STILL, CV)], axis=1)
        mP = F[None] @ P0 @ np.swapaxes(F, 1, 2)[None] + Q[None]
        s, P = combine(c, ms, mP)
        for k, tr in enumerate(group):
            tr.mu, tr.ms, tr.mP, tr.s, tr.P, tr.t = c[k], ms[k], mP[k], s[k], P[k], t


def correct_all(tracks: List[Track], z: np.ndarray, meas_std: float, radius_smoothing: float) -> None:
    """Step 3-4 of the module docstring: each track corrected with its detection z (T, 3) = (x, y, r)."""
    if not tracks:
        return
    mu = np.array([tr.mu for tr in tracks])
    ms = np.array([tr.ms for tr in tracks])  # (T, 2, 4)
    mP = np.array([tr.mP for tr in tracks])  # (T, 2, 4, 4)
    r2 = meas_std ** 2
    S = mP[:, :, :2, :2] + np.eye(2) * r2
    det = S[..., 0, 0] * S[..., 1, 1] - S[..., 0, 1] * S[..., 1, 0]
    Sinv = np.stack([np.stack([S[..., 1, 1], -S[..., 0, 1]], -1),
                     np.stack([-S[..., 1, 0], S[..., 0, 0]], -1)], -2) / det[..., None, None]
    nu = z[:, None, :2] - ms[:, :, :2]  # (T, 2, 2)
    d2 = (nu[..., None, :] @ Sinv @ nu[..., :, None])[..., 0, 0]
    # log-likelihoods, shifted per track by the best model (the normalisation cancels the shift)
    logL = -0.5 * d2 - 0.5 * np.log(det)
    logL -= logL.max(axis=1, keepdims=True)
    mu = mu * np.exp(logL)
    mu /= mu.sum(axis=1, keepdims=True)
    K = mP[:, :, :, :2] @ Sinv  # (T, 2, 4, 2)
    ms = ms + (K @ nu[..., None])[..., 0]
    IKH = np.eye(4) - K @ H
    mP = IKH @ mP @ np.swapaxes(IKH, -1, -2) + r2 * (K @ np.swapaxes(K, -1, -2))
    s, P = combine(mu, ms, mP)
    a = radius_smoothing
    for k, tr in enumerate(tracks):
        tr.mu, tr.ms, tr.mP, tr.s, tr.P = mu[k], ms[k], mP[k], s[k], P[k]
        tr.radius = (1.0 - a) * tr.radius + a * float(z[k, 2])

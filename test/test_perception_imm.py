"""The tracks' IMM of a still and a constant-velocity model (mbcbf.perception.imm) against a textbook loop
reference and a hand-computed case, and still versus moving decided by its mode probability."""
import math

import numpy as np
import pytest

from mbcbf.perception import Tracker, TrackerConfig, imm
from mbcbf.perception.track import Track


def random_track(rng, k):
    """A track with random models (a PSD covariance each; the still model with v = 0 and no velocity variance)."""
    A = rng.normal(size=(4, 4))
    P1 = A @ A.T * 0.01 + np.eye(4) * 1e-3
    P0 = np.zeros((4, 4))
    B = rng.normal(size=(2, 2))
    P0[:2, :2] = B @ B.T * 0.01 + np.eye(2) * 1e-3
    tr = Track(k, np.zeros(4), np.eye(4), 0.2, 0.0, 0.0)
    tr.ms = np.stack([np.r_[rng.normal(size=2), 0.0, 0.0], rng.normal(size=4)])
    tr.mP = np.stack([P0, P1])
    p = rng.uniform(0.05, 0.95)
    tr.mu = np.array([1 - p, p])
    return tr


def gauss(nu, S):
    return math.exp(-0.5 * float(nu @ np.linalg.solve(S, nu))) / (2 * math.pi * math.sqrt(np.linalg.det(S)))


def reference_cycle(tr, dt, z, accel_std, still_std, rate, meas_std):
    """One IMM cycle written as the textbook's sums, model by model (Bar-Shalom et al. 11.6.6)."""
    F, Q = imm.models(dt, accel_std, still_std)
    p = 1 - math.exp(-rate * dt)
    Pi = [[1 - p, p], [p, 1 - p]]
    c = [sum(Pi[i][j] * tr.mu[i] for i in range(2)) for j in range(2)]
    ms, mP = [], []
    for j in range(2):
        w = [Pi[i][j] * tr.mu[i] / c[j] for i in range(2)]
        s0 = sum(w[i] * tr.ms[i] for i in range(2))
        P0 = sum(w[i] * (tr.mP[i] + np.outer(tr.ms[i] - s0, tr.ms[i] - s0)) for i in range(2))
        ms.append(F[j] @ s0)
        mP.append(F[j] @ P0 @ F[j].T + Q[j])
    H = np.eye(2, 4)
    R = np.eye(2) * meas_std ** 2
    L = []
    for j in range(2):
        S = H @ mP[j] @ H.T + R
        nu = z[:2] - H @ ms[j]
        L.append(gauss(nu, S))
        K = mP[j] @ H.T @ np.linalg.inv(S)
        ms[j] = ms[j] + K @ nu
        mP[j] = (np.eye(4) - K @ H) @ mP[j] @ (np.eye(4) - K @ H).T + K @ R @ K.T
    mu = np.array([c[j] * L[j] for j in range(2)])
    mu /= mu.sum()
    s = sum(mu[j] * ms[j] for j in range(2))
    P = sum(mu[j] * (mP[j] + np.outer(ms[j] - s, ms[j] - s)) for j in range(2))
    return np.array(c), mu, np.array(ms), np.array(mP), s, P


def test_imm_cycle_matches_the_textbook_loop(rng):
    tracks = [random_track(rng, k) for k in range(6)]
    z = rng.normal(size=(6, 3)) * 0.3 + np.array([0, 0, 0.5])
    for tr, zk in zip(tracks, z):
        zk[:2] += tr.ms[1, :2]
    refs = [reference_cycle(tr, 0.08, zk, 0.5, 0.05, 1.0, 0.03) for tr, zk in zip(tracks, z)]
    imm.predict_all(tracks, 0.08, 0.5, 0.05, 1.0)
    for tr, ref in zip(tracks, refs):
        assert np.allclose(tr.mu, ref[0], rtol=1e-12, atol=0)  # predicted mode probabilities c_j
    imm.correct_all(tracks, z, 0.03, 0.2)
    for tr, (_, mu, ms, mP, s, P) in zip(tracks, refs):
        assert np.allclose(tr.mu, mu, rtol=1e-9, atol=1e-12)
        assert np.allclose(tr.ms, ms, rtol=1e-9, atol=1e-12)
        assert np.allclose(tr.mP, mP, rtol=1e-9, atol=1e-14)
        assert np.allclose(tr.s, s, rtol=1e-9, atol=1e-12) and np.allclose(tr.P, P, rtol=1e-9, atol=1e-14)
        assert np.allclose(tr.velocity, ms[1, 2:])


def test_two_model_case_by_hand():
    """Both models at the origin, the still one with P_xy = 0.01 I, the CV one 0.04 I and v = (1, 0), dt -> 0
    (no motion, no switching): a detection at (0, 0) gives L_j = 1 / (2 pi det S_j) (S_j = P_j + R), so with
    R = 0 the still model's likelihood is 1 / (2 pi 0.01) against 1 / (2 pi 0.04), a ratio of 4: mu = (0.8, 0.2)
    from (0.5, 0.5); the mixture's velocity is 0.2 (1, 0), the velocity given motion (1, 0)."""
    tr = Track(0, np.zeros(4), np.eye(4), 0.2, 0.0, 0.0)
    P0, P1 = np.zeros((4, 4)), np.eye(4) * 0.04
    P0[:2, :2] = np.eye(2) * 0.01
    tr.ms, tr.mP, tr.mu = np.array([[0, 0, 0, 0], [0, 0, 1.0, 0]]), np.stack([P0, P1]), np.array([0.5, 0.5])
    imm.correct_all([tr], np.array([[0.0, 0.0, 0.2]]), 1e-12, 0.2)
    assert np.allclose(tr.mu, [0.8, 0.2])
    assert np.allclose(tr.s, [0, 0, 0.2, 0]) and np.allclose(tr.velocity, [1, 0])
    # the mixture's covariance: sum mu_j (P_j + d_j d_j^T), d = velocity spread 0.8 and 0.2 off the mean
    assert math.isclose(tr.P[2, 2], 0.8 * (0 + 0.2 ** 2) + 0.2 * (0.04 + 0.8 ** 2))


def run(model, seed, accel, t_start=2.0, duration=5.0, rate=12.5, noise=0.03):
    """A target standing at (1, 0.5) until t_start, then accelerating along +x; detections with noise
    (the configured meas_std): (seconds after t_start until it is first published moving, frames published
    moving while it stood: all of them when accel = 0)."""
    rng = np.random.default_rng(seed)
    tracker = Tracker(TrackerConfig(motion_model=model))
    first, still_moving = math.inf, 0
    for k in range(int(duration * rate)):
        t = k / rate
        x = 1.0 + 0.5 * accel * max(t - t_start, 0.0) ** 2
        tracker.update(t, np.array([[x, 0.5, 0.2]]) + np.r_[rng.normal(0.0, noise, 2), 0.0])
        moving = any(o.vx != 0.0 or o.vy != 0.0 for o in tracker.obstacles(t))
        if moving and (t < t_start or accel == 0.0):
            still_moving += 1
        elif moving and first == math.inf:
            first = t - t_start
    return first, still_moving


def test_target_starting_from_rest_is_published_moving_sooner_than_with_the_velocity_gate():
    imm_runs = [run("imm", seed, 1.0) for seed in range(20)]
    cv_runs = [run("cv", seed, 1.0) for seed in range(20)]
    delay_imm = float(np.median([r[0] for r in imm_runs]))
    delay_cv = float(np.median([r[0] for r in cv_runs]))
    print(f"accelerating at 1 m/s^2 from rest: published moving after {delay_imm:.2f} s (imm) "
          f"against {delay_cv:.2f} s (cv velocity gate), medians over 20 seeds")
    assert delay_imm < delay_cv and all(math.isfinite(r[0]) for r in imm_runs)
    # ... and with fewer frames published moving while it stood
    assert sum(r[1] for r in imm_runs) <= sum(r[1] for r in cv_runs)


def test_still_target_stays_still():
    imm_moving = sum(run("imm", seed, 0.0)[1] for seed in range(20))
    cv_moving = sum(run("cv", seed, 0.0)[1] for seed in range(20))
    print(f"still target, 20 seeds x 62 frames: published moving in {imm_moving} frames (imm), {cv_moving} (cv)")
    assert imm_moving <= 0.02 * 20 * 62 and imm_moving < cv_moving


def test_motion_model_typo_fails():
    with pytest.raises(ValueError, match="motion_model"):
        TrackerConfig(motion_model="IMM")
    with pytest.raises(ValueError, match="moving_probability"):
        TrackerConfig(moving_probability=1.0)

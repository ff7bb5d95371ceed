"""A slow walker is published moving: evidence of motion over a window of detections (TrackerConfig.moving_window,
mbcbf.perception.motion.windowed).

The constant-velocity filter's velocity covariance settles at what its white-acceleration model allows (about
0.18 m/s std at accel_std 0.5 m/s^2, meas_std 0.03 m and 30 frames a second), so its own significance test
(v^T P_v^-1 v > moving_gate) never passes for a walker slower than about 0.37 m/s, however long it walks: a person
walking at 0.33 m/s up a corridor was published standing for 10 s and walked into the standing robot (sensed corridor
2 of seed 2, building profile).  The least-squares line through the last second of detected centres is far better
determined (0.03 / sqrt(sum (t - mean t)^2) ~ 0.02 m/s)."""
import math

import numpy as np
import pytest

from mbcbf.perception import Tracker, TrackerConfig, motion
from mbcbf.perception.track import significant

RATE = 30.0  # frames a second, as config/perception.yaml's rate and the cameras'


def run(config, speed, seconds=10.0, seed=0, start=(3.0, 0.5), heading=math.pi, drift=0.0, noise=0.005):
    """Detections (white noise of std ``noise``: the simulated cameras' detected centres, well inside meas_std) of a
    body of radius 0.25 m walking at ``speed`` from ``start`` along ``heading`` (a body that stands, with ``drift``
    [m/s] of bias motion, for speed 0); per frame (t, whether its track is moving, whether any confirmed track is):
    a detection 3 sigma off is outside the 99 % gate and starts a short-lived track of its own beside the body's
    (the tracker's, not this module's), so "its track" is the one seen most often."""
    rng = np.random.default_rng(seed)
    tracker, out = Tracker(config), []
    d = np.array([math.cos(heading), math.sin(heading)])
    for k in range(int(seconds * RATE)):
        t = k / RATE
        p = np.asarray(start) + (speed + drift) * t * d + rng.normal(0.0, noise, 2)
        tracker.update(t, [[p[0], p[1], 0.25]])
        tracks = tracker.confirmed()
        if k == 0:
            continue  # published from its second detection (min_hits)
        out.append((t, body(tracker).moving, any(tr.moving for tr in tracks)))
    return tracker, out


def body(tracker):
    """The body's track: the confirmed one seen most often."""
    return max(tracker.confirmed(), key=lambda tr: tr.hits)


def first_moving(frames, any_track=False):
    """The first time the body's track (any confirmed track) is moving."""
    return next((t for t, mine, every in frames if (every if any_track else mine)), math.inf)


@pytest.mark.parametrize("speed", [0.2, 0.25])
def test_the_filters_own_test_never_makes_a_slow_walker_moving(speed):
    """The defect the window mends: without it a walker at 0.2-0.25 m/s is never published moving in 10 s (one at
    0.33 m/s only when the noise lifts its estimate over the gate: after 0.6-5.3 s on six seeds), although the
    filter's velocity estimate is right (its P_v is what holds it back)."""
    config = TrackerConfig(robot_buffer=0.05)
    tracker, frames = run(config, speed)
    assert first_moving(frames) == math.inf
    tr = body(tracker)
    assert abs(math.hypot(*tr.s[2:]) - speed) < 0.1
    assert not significant(tr, config.moving_speed, config.moving_gate)
    assert math.sqrt(tr.P[2, 2]) > 0.15  # the settled velocity std


@pytest.mark.parametrize("speed", [0.2, 0.25, 0.33, 0.5])
@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("noise", [0.005, 0.01])
def test_a_slow_walker_is_published_moving_within_about_a_second(speed, seed, noise):
    config = TrackerConfig(robot_buffer=0.05, moving_window=1.0)
    tracker, frames = run(config, speed, seed=seed, noise=noise)
    t_on = first_moving(frames)
    assert t_on <= 0.8  # half a window of trail (0.53 s: the 17th detection), or sooner by the filter's own test
    on = [mine for t, mine, _ in frames if t >= t_on]
    assert all(on), "once moving it stays so while it walks"
    tr = body(tracker)
    obstacle = min(tracker.obstacles(frames[-1][0]), key=lambda o: math.hypot(o.x - tr.s[0], o.y - tr.s[1]))
    assert obstacle.vx == pytest.approx(-speed, abs=0.1) and abs(obstacle.vy) < 0.1


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("drift", [0.0, 0.05])
@pytest.mark.parametrize("noise", [0.005, 0.01])
def test_a_standing_body_is_never_published_moving(seed, drift, noise):
    """White detection noise, or a slow bias drift of its detected centre (a body seen from a changing angle) below
    moving_speed: 20 s with no moving frame on any track.  (With noise near meas_std, 0.02-0.03 m, the filter's own
    test already makes a standing body moving now and then in its first frames, with or without the window.)"""
    config = TrackerConfig(robot_buffer=0.05, moving_window=1.0)
    _, frames = run(config, 0.0, seconds=20.0, seed=seed, drift=drift, noise=noise)
    assert first_moving(frames, any_track=True) == math.inf


def test_windowed_against_a_direct_least_squares_fit():
    """windowed's line fit and test against numpy's polyfit on the same trail, on either side of the gate."""
    config = TrackerConfig(moving_window=1.0)
    tracker, _ = run(config, 0.3, seconds=2.0, seed=3)
    tr = body(tracker)
    a = np.asarray(tr.trail)
    assert a[-1, 0] - a[0, 0] <= 1.0 and len(a) == 31  # pruned to the window
    vx = np.polyfit(a[:, 0], a[:, 1], 1)[0]
    vy = np.polyfit(a[:, 0], a[:, 2], 1)[0]
    stt = float(((a[:, 0] - a[:, 0].mean()) ** 2).sum())
    d2 = (vx * vx + vy * vy) * stt / config.meas_std ** 2
    assert d2 > 100.0
    assert motion.windowed(config, tr)
    strict = TrackerConfig(moving_window=1.0, moving_gate=d2 * 1.01)
    loose = TrackerConfig(moving_window=1.0, moving_gate=d2 * 0.99)
    assert not motion.windowed(strict, tr) and motion.windowed(loose, tr)
    assert not motion.windowed(TrackerConfig(moving_window=1.0, moving_speed=math.hypot(vx, vy) * 1.01), tr)


def test_short_trails_and_off_give_no_evidence():
    config = TrackerConfig(moving_window=1.0)
    tracker, _ = run(config, 0.5, seconds=0.4)
    assert not motion.windowed(config, body(tracker))  # 0.4 s of trail: less than half the window
    tracker, _ = run(TrackerConfig(), 0.5, seconds=2.0)
    assert body(tracker).trail == []  # nothing is kept when off


def test_a_track_stood_beside_the_robot_forgets_its_trail():
    """A track kept where it was last seen (blind, out of the cameras' view) restarts still: its trail is not
    evidence of what it does after it is seen again."""
    config = TrackerConfig(robot_buffer=0.05, moving_window=1.0)
    tracker, frames = run(config, 0.3, seconds=2.0, start=(0.8, 0.0), heading=0.0)
    tr = body(tracker)
    assert tr.trail
    t = frames[-1][0]
    for k in range(1, 30):  # nothing seen for 1 s, with the robot 0.5 m from where it was last seen
        tracker.update(t + k / RATE, np.zeros((0, 3)), robot=np.array([tr.s[0] - 0.5, tr.s[1]]))
    held = body(tracker)
    assert held.blind and held.trail == [] and not held.moving


@pytest.mark.parametrize("bad", [-1.0, math.inf, math.nan, "1", True])
def test_bad_moving_window_is_refused(bad):
    with pytest.raises(ValueError, match="moving_window"):
        TrackerConfig(moving_window=bad)

"""Static versus moving: which tracks are published with a velocity (mbcbf.perception.tracker).

A track is *moving* when its speed exceeds ``moving_speed``, there is evidence of motion (the IMM's
constant-velocity mode probability above ``moving_probability``, mbcbf.perception.imm; with
``motion_model: cv``, a significant velocity, v^T P_v^-1 v > ``moving_gate``: two jittery detections of
a new track are no motion; or, with ``moving_window``, a significant least-squares velocity of its last
second of detections, :func:`windowed`: P_v never lets a slow walker pass the first test), it has
``moving_hits`` detections, and its detections are mostly not on static structure (``dynamic``: an
average of the fraction of each detection's returns off cells the local map has seen occupied for long,
mbcbf.perception.staticmap); it stays moving until its speed falls below half ``moving_speed``.  Only
moving tracks are published with a velocity; the others are published still (v = 0): structure stays
still in the fixed frame.  Four rules refine this:

- *Released from its own cells*: a car that stood still made its own cells static, and its returns stay
  on them for a car's length after it drives off.  A track keeps an *anchor*, where it stood (its
  position while slower than half ``moving_speed``, the speed below which a moving track is stilled);
  once it moves significantly and is more than ``release_distance`` from its anchor, along its velocity,
  the static cells it owns no longer count against it: only other structure does (and the average
  restarts at the release: it was measured against its own cells).
- *Motion induced by the sensor's own* (:func:`ego_induced`): the foot of the laser's view on a far
  flat wall slides with the sensor; such a track is still unless it proved itself a mover
  (``prove_frames`` frames of motion the sensor's does not explain).
- *Occluded ends*: a detection with an end hidden by something nearer (mbcbf.perception.scan.occluded_ends:
  the visible part of a wall seen past an object grows and slides as the sensor moves) gives no evidence
  of motion: a track whose last detection is occluded is not made moving (one already moving stays so).
- *Coasting on structure*: a moving track not detected this frame whose predicted centre lies on the
  map's static structure is held still (the structure explains what is there; a hidden mover's
  centre is in space that was free), see mbcbf.perception.tracker.
"""
import math

import numpy as np

from .track import Track, significant
from .tracker_config import TrackerConfig


def evidenced(config: TrackerConfig, tr: Track) -> bool:
    """Faster than ``moving_speed``, with evidence of motion: the IMM's constant-velocity mode probability
    above ``moving_probability`` (mbcbf.perception.imm), or for a plain CV filter a significant velocity, the
    filter's own or (``moving_window``) that of its last detections (:func:`windowed`)."""
    if tr.mu is None:
        return significant(tr, config.moving_speed, config.moving_gate) or windowed(config, tr)
    return math.hypot(tr.s[2], tr.s[3]) > config.moving_speed and tr.mu[1] > config.moving_probability


def windowed(config: TrackerConfig, tr: Track) -> bool:
    """A significant velocity of the track's detected centres over the last ``moving_window`` seconds (its trail):
    the least-squares line through them against time is faster than ``moving_speed``, as is the filter's own
    velocity, and significant against ``meas_std`` white noise, v^T C^-1 v > ``moving_gate`` with
    C = meas_std^2 / sum (t_i - mean t)^2 I.  Evidence of motion accumulates over the window: the filter's
    velocity covariance P_v settles at the white-acceleration model's (sigma_v 0.18 m/s at ``accel_std`` 0.5 m/s^2
    and the cameras' rate), so its own test never makes a walker slower than about 0.37 m/s moving, however long
    it walks (sensed corridor 2 of seed 2: a person at 0.33 m/s walked into the standing robot, published still for
    10 s).  The trail must hold ``moving_hits`` detections spanning half the window; off when ``moving_window``
    is 0."""
    w, trail = config.moving_window, tr.trail
    if w <= 0.0 or len(trail) < max(config.moving_hits, 2) or trail[-1][0] - trail[0][0] < 0.5 * w:
        return False
    if math.hypot(tr.s[2], tr.s[3]) <= config.moving_speed:
        return False
    a = np.asarray(trail, dtype=float)
    dt = a[:, 0] - a[:, 0].mean()
    stt = float(dt @ dt)
    v = dt @ (a[:, 1:] - a[:, 1:].mean(axis=0)) / stt
    speed2 = float(v @ v)
    return speed2 > config.moving_speed ** 2 and speed2 * stt / config.meas_std ** 2 > config.moving_gate


def remember(config: TrackerConfig, tr: Track, t: float, z) -> None:
    """Add a detected centre z (x, y, ...) at t to the track's trail, dropping those older than ``moving_window``
    (nothing is kept when it is 0)."""
    w = config.moving_window
    if w <= 0.0:
        return
    tr.trail.append((float(t), float(z[0]), float(z[1])))
    while tr.trail[0][0] < t - w:
        tr.trail.pop(0)


def released(config: TrackerConfig, tr: Track) -> bool:
    """The track drove off from where it stood (module docstring); its anchor follows it while it stands."""
    if tr.anchor is None or math.hypot(tr.s[2], tr.s[3]) <= 0.5 * config.moving_speed:
        tr.anchor = tr.s[:2].copy()
    if not evidenced(config, tr):
        return False
    d = tr.s[:2] - tr.anchor
    return math.hypot(d[0], d[1]) > config.release_distance and float(d @ tr.s[2:]) > 0


def update_dynamic(config: TrackerConfig, tr: Track, dynamic: float, owner: int, own: float) -> None:
    """Average in a detection's dynamic fraction (its own static cells counted off once released)."""
    free = owner == tr.id and released(config, tr)
    frac = dynamic + (own if free else 0.0)
    a = config.dynamic_smoothing
    # the average so far counted its own cells against it: it restarts at release
    tr.dynamic = frac if free and not tr.released else (1.0 - a) * tr.dynamic + a * frac
    tr.released = free


def ego_induced(config: TrackerConfig, tr: Track, ego_velocity, sensor) -> bool:
    """A flat face whose motion is the sensor's own along it: the foot of the laser's view on a long
    wall (the only part a dark or shiny wall returns: near normal incidence) slides with the sensor
    at (v_e . u) u, u the face's direction.  True when the face is seen at normal incidence (within
    ``normal_incidence`` of cos), farther than ``induced_min_range`` (a near wall returns at every
    incidence, so it is a long segment, not a patch), and the track moves so, within ``ego_match``."""
    c = config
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


def classify(config: TrackerConfig, tr: Track, ego_velocity=None, sensor=None) -> None:
    """Set tr.moving (module docstring) and count its frames of unexplained motion (tr.moved)."""
    c = config
    speed = math.hypot(*tr.velocity)  # given that it moves (the IMM mixture shrinks toward the still model)
    induced = tr.moved < c.prove_frames and ego_induced(c, tr, ego_velocity, sensor)
    if tr.dynamic < c.dynamic_threshold or induced:
        tr.moving = False
    elif tr.moving:
        tr.moving = speed > 0.5 * c.moving_speed
    else:
        tr.moving = evidenced(c, tr) and tr.hits >= c.moving_hits and not tr.occluded
    if not tr.moving:
        tr.moved = 0
    elif not induced:
        tr.moved = min(tr.moved + 1, c.prove_frames)

"""mbcbf.perception.tracker with ``hold_still``: a still track that misses frames is published where it was last
seen, not predicted with its (unproven) velocity; a moving track is predicted as before.

Reference: the detections themselves (the last one's centre) and the constant-velocity prediction written out.
"""
import math

import numpy as np
import pytest

from mbcbf.perception.tracker import Tracker, TrackerConfig


def drifting_still_track(hold_still):
    """A chair-like object whose detected centre creeps 1 cm per frame toward the robot (its visible faces change
    as the robot turns): 0.3 m/s inside the filter, too little evidence to publish it moving (moving_hits large);
    then it leaves the view (no detections) for 0.3 s."""
    tr = Tracker(TrackerConfig(hold_still=hold_still, moving_hits=1000, lost_time=1.0))
    t = 0.0
    for k in range(30):
        t = k / 30.0
        tr.update(t, np.array([[2.0 - 0.01 * k, 0.0, 0.2]]))
    last = 2.0 - 0.01 * 29
    for k in range(1, 10):
        tr.update(t + k / 30.0, np.zeros((0, 3)))
    return tr, last, t + 9 / 30.0


def test_a_still_track_out_of_view_stays_where_it_was_last_seen():
    tr, last, t = drifting_still_track(True)
    (ob,) = tr.obstacles(t)
    assert (ob.vx, ob.vy) == (0.0, 0.0)
    assert ob.x == pytest.approx(last, abs=0.03)  # the last detection (the filter smooths it a little)


def test_without_the_rule_it_coasts_toward_the_robot():
    tr, last, t = drifting_still_track(False)
    (ob,) = tr.obstacles(t)
    track = tr.tracks[0]
    assert ob.x == pytest.approx(track.s[0])  # the prediction ...
    assert ob.x < last - 0.05  # ... 0.3 s at the filter's -0.3 m/s: toward the robot


def test_a_moving_track_is_still_predicted_at_its_velocity():
    tr = Tracker(TrackerConfig(hold_still=True, moving_hits=2, moving_gate=0.0, lost_time=1.0))
    for k in range(30):
        tr.update(k / 30.0, np.array([[5.0 - 1.0 * k / 30.0, 1.0, 0.25]]))
    t_last = 29 / 30.0
    (ob,) = tr.obstacles(t_last + 0.2)
    assert math.hypot(ob.vx, ob.vy) > 0.5  # published moving
    assert ob.x == pytest.approx(tr.tracks[0].s[0] + ob.vx * 0.2, abs=1e-9)


def test_a_bad_switch_is_refused_by_name():
    with pytest.raises(ValueError, match="hold_still"):
        TrackerConfig(hold_still=1)

"""Closed loop on sensed obstacles (cameras with noise and dropouts -> tracker -> filter), issue 12.

The driver aims at a goal behind the obstacles at full speed; the filter knows only the tracks.
Truth: the simulated scene, true h = |p - c(t)| - (radius + robot buffer) >= 0 at every step.
"""
import pytest

from mbcbf.perception.closed_loop import SCENES, run


@pytest.mark.parametrize("name", sorted(SCENES))
def test_true_h_stays_nonnegative_on_sensed_obstacles(name):
    scene, goal = SCENES[name]
    res = run(scene, goal, duration=12.0, seed=3)
    assert res.min_true_h >= 0.0, res
    assert res.min_h_seen < 1.0  # the filter did see the obstacles close up (it had to act on tracks)
    assert res.progress > 1.5  # and the robot did move toward its goal

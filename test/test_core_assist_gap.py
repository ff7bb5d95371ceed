"""The steering assist and a driver aiming through a gap (unblock.assist.through_gap, mbcbf.unblock.through_gap).

The assist steers a driver who heads into the nearest obstacle round it.  In front of a door the nearest obstacle is
a post, and every driver heading for the door heads toward it: the assist steered round the nearer post into the
wall by the other (sensed doorway-narrow 6 of seed 0: the robot turned to face the wall beside the door and stood
there for 18 s).  With ``through_gap`` > 0 it leaves alone a driver whose line passes the nearest obstacle and,
on the line's other side, another within that much of contact.  References: the geometry by hand (where the
line passes each post), and the assist's own target with the rule off.
"""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.config import DEFAULT_FILTER_CONFIG, AssistConfig, repo_path
from mbcbf.footprint import GVR_BOT
from mbcbf.obstacles import Segment, nearest_point
from mbcbf.plant import intermediate_goal
from mbcbf.sim.settings import filter_config_of
from mbcbf.unblock import NeverBlock, through_gap

M = 0.05  # the building profile's margin


def door(width=0.9, x=1.2, y_c=0.0):
    """The wall x = ``x`` with a door of ``width`` centred on y = y_c: two segments (the posts are their ends)."""
    h = 0.5 * width
    return [Segment(x, y_c + h, x, 3.0, margin=M), Segment(x, -3.0, x, y_c - h, margin=M)]


def law(gap):
    cfg = FilterConfig.from_dict({"footprint": [list(c) for c in GVR_BOT.circles],
                                  "unblock": {"assist": {"through_gap": gap}}})
    return NeverBlock(BackupFilter(cfg))


def near_and_travel(x, u_des, obstacles, nb):
    near = nearest_point(x, obstacles, footprint=nb.filter.config.footprint)
    g = intermediate_goal(x, np.asarray(u_des, float), nb.config.horizon)
    return near, g[:2] - np.asarray(x, float)[:2]


@pytest.mark.parametrize("offset", [0.0, 0.08, -0.08])
def test_a_driver_aiming_through_a_door_is_not_steered_round_a_post(offset):
    """0.4-0.5 m before a 0.9 m door, heading straight through it, off its middle by up to 8 cm (the footprint's
    0.3 m circles + 5 cm margin leave 0.1 m each side): the line passes both posts; the assist left alone."""
    x, u_des, obs = np.array([0.55, offset, 0.0]), [0.7, 0.0], door()
    on, off = law(0.5), law(0.0)
    near, travel = near_and_travel(x, u_des, obs, on)
    assert near.point[0] == pytest.approx(1.2) and abs(abs(near.point[1]) - 0.45) < 1e-9  # a post is the nearest
    assert through_gap(near, travel, obs, 0.5)
    assert on.assist_command(x, u_des, obs) is None
    target = off.assist_command(x, u_des, obs)  # the defect: without the rule the assist turns (0.14-0.6 rad/s)
    assert target is not None and abs(target[1]) > 0.1


def test_a_driver_heading_into_a_post_is_still_steered():
    """Aimed 0.3 m off the door's middle, the front circle's line hits the upper post: the assist's case."""
    x, u_des, obs = np.array([0.55, 0.3, 0.0]), [0.7, 0.0], door()
    nb = law(0.5)
    near, travel = near_and_travel(x, u_des, obs, nb)
    assert not through_gap(near, travel, obs, 0.5)
    assert nb.assist_command(x, u_des, obs) is not None


def test_one_obstacle_beside_the_line_is_no_gap():
    """A stool passed 0.4 m off the line with nothing on the other side: no gap; and a second one on the other side
    makes one (within reach), unless it lies beyond reach of contact."""
    x, u_des = np.array([0.0, 0.0, 0.0]), [0.7, 0.0]
    stool = Obstacle(1.0, 0.7, 0.0, 0.0, 0.2 + M)  # its edge 0.45 m off the line: the circles (0.3 m) pass it
    nb = law(0.5)
    near, travel = near_and_travel(x, u_des, [stool], nb)
    assert not through_gap(near, travel, [stool], 0.5)
    for y, expected in ((-0.8, True), (-1.5, False)):  # gap from the line: 0.8 - 0.25 - 0.3 = 0.25; 1.5: 0.95
        pair = [stool, Obstacle(1.1, y, 0.0, 0.0, 0.2 + M)]
        near, travel = near_and_travel(x, u_des, pair, nb)
        assert near.index == 0
        assert through_gap(near, travel, pair, 0.5) is expected


def test_a_walking_person_is_no_side_of_a_gap():
    """Between a walking person and a wall the assist goes round the person as before: only standing obstacles
    (walls, posts, furniture) make a gap."""
    x, u_des = np.array([0.0, 0.0, 0.0]), [0.7, 0.0]
    wall = Segment(-1.0, -0.75, 3.0, -0.75, margin=M)
    nb = law(0.5)
    for person, expected in ((Obstacle(1.0, 0.7, 0.0, 0.0, 0.25 + M), True),
                             (Obstacle(1.0, 0.7, -0.5, 0.0, 0.25 + M), False)):  # standing, then walking at the robot
        near, travel = near_and_travel(x, u_des, [person, wall], nb)
        assert near.index == 0  # the person is the nearest
        assert through_gap(near, travel, [person, wall], 0.5) is expected
    stool = Obstacle(1.0, 0.7, 0.0, 0.0, 0.25 + M)
    walker = Obstacle(1.1, -0.8, 0.0, -0.4, 0.25 + M)  # on the other side, walking
    near, travel = near_and_travel(x, u_des, [stool, walker], nb)
    assert near.index == 0 and not through_gap(near, travel, [stool, walker], 0.5)


def test_an_obstacle_behind_the_robot_makes_no_gap():
    """The other side's obstacle must lie alongside the travel, not behind the robot."""
    x, u_des = np.array([0.0, 0.0, 0.0]), [0.7, 0.0]
    pair = [Obstacle(1.0, 0.7, 0.0, 0.0, 0.25), Obstacle(-1.0, -0.8, 0.0, 0.0, 0.25)]
    nb = law(0.5)
    near, travel = near_and_travel(x, u_des, pair, nb)
    assert not through_gap(near, travel, pair, 0.5)


def test_the_profile_sets_it_and_the_default_is_off():
    assert FilterConfig().unblock.assist.through_gap == 0.0
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).unblock.assist.through_gap == 0.0  # config/default.yaml
    assert filter_config_of(None, repo_path("config", "scene_building.yaml")).unblock.assist.through_gap == 0.5


@pytest.mark.parametrize("bad", [-0.1, math.inf, math.nan, True, "0.5"])
def test_a_bad_through_gap_is_refused(bad):
    with pytest.raises((ValueError, TypeError), match="through_gap"):
        AssistConfig(through_gap=bad)

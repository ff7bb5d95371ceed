"""``filter.static_weight``: the QP objective's weight while no moving obstacle is within ``static_weight_radius`` of
the robot (mbcbf.filter.BackupFilter._step_weight; docs/buildings.md, "Session 22")."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.footprint import GVR_BOT
from mbcbf.obstacles import Segment

WALL = Segment(1.0, -1.0, 1.0, 1.0, margin=0.05)  # a wall 1 m ahead, across the heading
X = np.array([0.0, 0.0, 0.0])
U_DES = np.array([1.0, 0.0])  # straight at it


def _filter(**kw):
    return BackupFilter(FilterConfig(footprint=GVR_BOT, **kw))


def _weight_after(filt, obstacles):
    filt.filter(X, U_DES, obstacles, 0)
    return tuple(filt._weight)


def test_off_by_default_and_in_default_yaml():
    from mbcbf.config import DEFAULT_FILTER_CONFIG
    assert FilterConfig().static_weight is None
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).static_weight is None
    assert FilterConfig(static_weight=[]).static_weight is None  # YAML's "off": the parameter server has no null


def test_the_weight_follows_the_nearest_moving_obstacle():
    filt = _filter(static_weight=(1.0, 0.1), static_weight_radius=2.3)
    assert _weight_after(filt, [WALL]) == (1.0, 0.1)  # only static structure
    person = Obstacle(0.0, 2.5, vx=0.0, vy=-0.5, radius=0.3)  # walking at the robot, its edge 2.2 m away
    assert _weight_after(filt, [WALL, person]) == (1.0, 0.02)
    filt = _filter(static_weight=(1.0, 0.1), static_weight_radius=2.1)
    assert _weight_after(filt, [WALL, person]) == (1.0, 0.1)
    standing = Obstacle(0.0, 0.8, radius=0.3)  # a person standing beside it is static structure
    assert _weight_after(filt, [WALL, standing]) == (1.0, 0.1)
    assert _weight_after(_filter(), [WALL]) == (1.0, 0.02)  # off: input_weight always


def test_the_step_s_qp_uses_that_weight():
    """The same step with static_weight equal to input_weight and to another weight: the QP's answer is the one of a
    filter whose input_weight is that weight, and the constraints (hence the C_E of every backup) are the same."""
    wall = [Segment(0.9, -1.0, 0.9, 1.0, margin=0.05)]
    x, u_des = np.array([0.0, 0.0, 0.3]), np.array([1.0, 0.3])
    got = _filter(static_weight=(1.0, 1.0)).least_intervention(x, u_des, wall)
    want = _filter(input_weight=(1.0, 1.0)).least_intervention(x, u_des, wall)
    base = _filter().least_intervention(x, u_des, wall)
    np.testing.assert_allclose(got.u, want.u, atol=1e-9)
    assert [d.in_ce for d in got.backups] == [d.in_ce for d in base.backups]
    assert not np.allclose(got.u, base.u, atol=1e-3)  # the weight does change the answer here


@pytest.mark.parametrize("kw, match", [({"static_weight": (1.0, -0.1)}, "static_weight"),
                                       ({"static_weight": (1.0,)}, "static_weight"),
                                       ({"static_weight_radius": math.nan}, "static_weight_radius")])
def test_bad_config_is_refused(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        FilterConfig(**kw)

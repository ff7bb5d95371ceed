"""gamma_t against values computed by hand (mbcbf.intention.features)."""
import math

import numpy as np
import pytest

from mbcbf import Obstacle
from mbcbf.geometry import wrap_angle
from mbcbf.intention.config import FeatureConfig
from mbcbf.intention.features import FEATURE_NAMES, features, velocity_from_command
from mbcbf.plant import unicycle_step


def test_names_and_order():
    assert FEATURE_NAMES == ("x", "y", "z", "theta", "xdot", "ydot", "zdot", "thetadot", "v_des", "w_des", "h",
                             "h_goal")


def test_straight_goal_relative_to_nearest_obstacle():
    # robot at (1, 2, 0.5), heading 0, driving at 0.5 m/s; obstacles at (4, 2) r=1 and (1, 8) r=0.5.
    near, far = Obstacle(4.0, 2.0, radius=1.0), Obstacle(1.0, 8.0, radius=0.5)
    g = features([1.0, 2.0, 0.5, 0.0], [0.5, 0.0, 0.1, 0.0], [0.5, 0.0], [far, near],
                 FeatureConfig(frame="obstacle", goal_horizon=1.0))
    # relative position (1-4, 2-2); h = 3 - 1 = 2; x_g = (1.5, 2) -> h(x_g) = 2.5 - 1 = 1.5
    np.testing.assert_allclose(g, [-3.0, 0.0, 0.5, 0.0, 0.5, 0.0, 0.1, 0.0, 0.5, 0.0, 2.0, 1.5], atol=1e-12)


def test_arc_goal_and_inertial_frame():
    # v = 1, w = pi/2 for 1 s from the origin heading +x: a quarter circle of radius 2/pi to (2/pi, 2/pi).
    r = 2.0 / math.pi
    np.testing.assert_allclose(unicycle_step([0, 0, 0], [1.0, math.pi / 2], 1.0), [r, r, math.pi / 2], atol=1e-12)
    o = Obstacle(0.0, 3.0, radius=0.5)
    cfg = FeatureConfig(frame="inertial", goal_horizon=1.0)
    g = features([0, 0, 0, 0], [0, 0, 0, 0], [1.0, math.pi / 2], [o], cfg)
    assert g[0] == 0.0 and g[1] == 0.0  # inertial: positions as measured
    assert g[10] == pytest.approx(3.0 - 0.5)
    assert g[11] == pytest.approx(math.hypot(r, 3.0 - r) - 0.5)


def test_moving_obstacle_velocity_and_goal_time():
    # obstacle at (5, 0) moving at -1 m/s: after the 1 s goal horizon it is at (4, 0).
    o = Obstacle(5.0, 0.0, vx=-1.0, radius=0.5)
    g = features([0, 0, 0, 0], [1.0, 0, 0, 0], [1.0, 0.0], [o], FeatureConfig(frame="obstacle"))
    assert g[4] == pytest.approx(1.0 - (-1.0))  # xdot relative to the obstacle's velocity
    assert g[10] == pytest.approx(4.5)
    assert g[11] == pytest.approx(abs(1.0 - 4.0) - 0.5)


def test_no_obstacles_clip_and_wrap():
    g = features([1, 2, 0, 3 * math.pi], [0, 0, 0, 0], [0, 0], [], FeatureConfig(frame="obstacle", h_clip=7.0))
    assert g[0] == 1.0 and g[1] == 2.0
    assert abs(g[3]) == pytest.approx(math.pi)  # 3 pi wraps onto the branch cut (mbcbf.geometry: [-pi, pi))
    assert g[10] == 7.0 and g[11] == 7.0
    far = features([0, 0, 0, 0], [0, 0, 0, 0], [0, 0], [Obstacle(100.0, 0.0)], FeatureConfig(h_clip=7.0))
    assert far[10] == 7.0
    assert wrap_angle(math.pi) == pytest.approx(-math.pi) and wrap_angle(-math.pi) == pytest.approx(-math.pi)
    assert wrap_angle(0.25) == pytest.approx(0.25)


def test_velocity_from_command():
    np.testing.assert_allclose(velocity_from_command([0, 0, math.pi / 2], [2.0, 0.3]), [0.0, 2.0, 0.0, 0.3], atol=1e-12)


@pytest.mark.parametrize("pose, vel, u", [([0, 0, 0], [0] * 4, [0, 0]), ([0, 0, 0, float("nan")], [0] * 4, [0, 0]),
                                          ([0] * 4, [0] * 4, [0, 0, 0])])
def test_bad_input(pose, vel, u):
    with pytest.raises(ValueError):
        features(pose, vel, u, [])


def test_bad_config():
    with pytest.raises(ValueError, match="frame"):
        FeatureConfig(frame="body")
    with pytest.raises(ValueError, match="goal_horizon"):
        FeatureConfig(goal_horizon=0.0)


def test_robot_frame_by_hand():
    # robot at (1, 1) heading +y (theta = pi/2) at 0.5 m/s; obstacle at (0, 3) r = 0.5 moving at vx = 0.2.
    # Seen from the robot the obstacle is 2 m ahead and 1 m to the left (-x): (2, 1), bearing atan2(1, 2).
    # The robot's own velocity (0, 0.5) in the world -> (0.5, 0) in its axes (the obstacle's does not enter).
    o = Obstacle(0.0, 3.0, vx=0.2, radius=0.5)
    g = features([1.0, 1.0, 0.0, math.pi / 2], [0.0, 0.5, 0.0, 0.3], [0.5, 0.3], [o], FeatureConfig(frame="robot"))
    np.testing.assert_allclose(g[[0, 1, 3, 4, 5, 7]], [2.0, 1.0, math.atan2(1.0, 2.0), 0.5, 0.0, 0.3], atol=1e-12)
    up = features([1.0, 1.0, 0.7, math.pi / 2], [0.0, 0.5, 0.05, 0.3], [0.5, 0.3], [o], FeatureConfig(frame="robot"))
    assert up[2] == 0.0 and up[6] == 0.05  # the odometry's height is a world offset; zdot the vertical speed
    assert g[10] == pytest.approx(math.sqrt(5.0) - 0.5)
    # far away (|d| > h_clip) the obstacle's direction is kept and its distance clipped; none = h_clip ahead
    far = features([0, 0, 0, 0], [0, 0, 0, 0], [0, 0], [Obstacle(0.0, 50.0)], FeatureConfig(frame="robot", h_clip=7.0))
    np.testing.assert_allclose(far[[0, 1, 3]], [0.0, 7.0, math.pi / 2], atol=1e-12)
    none = features([0, 0, 0, 1.0], [0, 0, 0, 0], [0, 0], [], FeatureConfig(frame="robot", h_clip=7.0))
    np.testing.assert_allclose(none[[0, 1, 3]], [7.0, 0.0, 0.0], atol=1e-12)


def _scene(rng):
    pose = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-0.2, 0.2), rng.uniform(-3, 3)])
    vel = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.1, 0.1), rng.uniform(-1.5, 1.5)])
    u = np.array([rng.uniform(-1, 1), rng.uniform(-1.5, 1.5)])
    obs = [Obstacle(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5),
                    rng.uniform(0.3, 1.0)) for _ in range(int(rng.integers(1, 4)))]
    return pose, vel, u, obs


def test_robot_frame_is_invariant_to_the_world_frame():
    """Rotating and translating the whole scene (robot, its velocity, obstacles; in z too) leaves gamma unchanged."""
    rng = np.random.default_rng(0)
    cfg = FeatureConfig(frame="robot")
    for _ in range(50):
        pose, vel, u, obs = _scene(rng)
        a, shift = rng.uniform(-math.pi, math.pi), rng.uniform(-20, 20, 2)
        def rot(x, y, c=math.cos(a), s=math.sin(a)):
            return c * x - s * y, s * x + c * y

        px, py = rot(pose[0], pose[1])
        pose2 = [px + shift[0], py + shift[1], pose[2] + rng.uniform(-2, 2), pose[3] + a]  # and up/down
        vel2 = [*rot(vel[0], vel[1]), vel[2], vel[3]]
        obs2 = [Obstacle(*(np.array(rot(o.x, o.y)) + shift), *rot(o.vx, o.vy), o.radius) for o in obs]
        np.testing.assert_allclose(features(pose2, vel2, u, obs2, cfg), features(pose, vel, u, obs, cfg), atol=1e-9)


@pytest.mark.parametrize("frame", ["robot", "obstacle", "inertial"])
def test_mirror_is_the_gamma_of_the_mirrored_scene(frame):
    """mirror(gamma) equals gamma computed from the scene mirrored in y (y, theta, ydot, thetadot, w negated)."""
    from mbcbf.intention.features import mirror

    rng = np.random.default_rng(1)
    cfg = FeatureConfig(frame=frame)
    for _ in range(50):
        pose, vel, u, obs = _scene(rng)
        m_pose = [pose[0], -pose[1], pose[2], -pose[3]]
        m_vel = [vel[0], -vel[1], vel[2], -vel[3]]
        m_obs = [Obstacle(o.x, -o.y, o.vx, -o.vy, o.radius) for o in obs]
        np.testing.assert_allclose(features(m_pose, m_vel, [u[0], -u[1]], m_obs, cfg),
                                   mirror(features(pose, vel, u, obs, cfg)), atol=1e-9)


def test_edge_point_is_the_same_for_a_small_and_a_big_obstacle_at_the_same_gap():
    cfg = FeatureConfig(frame="robot", obstacle_point="edge")
    pose, vel, u = [1.0, 2.0, 0.0, 0.3], [0.5, 0.0, 0.0, 0.0], [0.5, 0.1]
    c, s = math.cos(0.7), math.sin(0.7)  # the obstacle's direction in the world
    small = features(pose, vel, u, [Obstacle(1.0 + 2.0 * c, 2.0 + 2.0 * s, radius=0.5)], cfg)
    big = features(pose, vel, u, [Obstacle(1.0 + 2.5 * c, 2.0 + 2.5 * s, radius=1.0)], cfg)
    np.testing.assert_allclose(small[[0, 1, 3, 10]], big[[0, 1, 3, 10]], atol=1e-12)
    # by hand: 1.5 m to the edge at bearing 0.7 - 0.3 in the robot's axes
    np.testing.assert_allclose(small[[0, 1, 3]], [1.5 * math.cos(0.4), 1.5 * math.sin(0.4), 0.4], atol=1e-12)
    centre = features(pose, vel, u, [Obstacle(1.0 + 2.0 * c, 2.0 + 2.0 * s, radius=0.5)], FeatureConfig(frame="robot"))
    np.testing.assert_allclose(centre[[0, 1]], [2.0 * math.cos(0.4), 2.0 * math.sin(0.4)], atol=1e-12)
    inside = features([0, 0, 0, 0], [0, 0, 0, 0], [0, 0], [Obstacle(0.2, 0.2, radius=0.5)], cfg)
    assert inside[0] == inside[1] == 0.0 and inside[3] == pytest.approx(math.pi / 4)  # the centre's bearing

    with pytest.raises(ValueError, match="obstacle_point"):
        FeatureConfig(obstacle_point="middle")

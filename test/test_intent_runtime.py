"""One run-time intention path: a simulated run, recorded as a rosbag with the ROS edge's own message
conversions, gives the same features and the same requests through

- the simulator's "learned" selector (what ``mbcbf sim``/``mbcbf eval`` run),
- the intention node's code path (Odometry/Twist/ObstacleArray messages -> IntentionEstimator),
- the rosbag data set (mbcbf.intention.training.bags, what training on one's own bags reads).
"""
import os

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")
rospy = pytest.importorskip("rospy")
from mbcbf.msg import BackupLabel  # noqa: E402

from mbcbf.intention.config import PredictorConfig  # noqa: E402
from mbcbf.intention.runtime import FeatureStream, IntentionEstimator, odometry_msg_inputs, sim_odometry  # noqa: E402
from mbcbf.intention.training.bags import episodes_from_bag  # noqa: E402
from mbcbf.intention.training.selector import DEFAULT_MODEL, LearnedSelector, cached_model  # noqa: E402
from mbcbf.ros import conversions as conv  # noqa: E402
from mbcbf.sim import random_scenario, run_episode  # noqa: E402

T0 = 1000.0  # the bag's clock starts here (a ROS time); the simulation's at 0
PREDICTOR = PredictorConfig(hysteresis=0.05, hold_steps=2)  # a switching law with state
# Only the tests that run the shipped model skip without it; the feature-path tests need no model.
needs_model = pytest.mark.skipif(not os.path.isfile(DEFAULT_MODEL), reason=f"no shipped model at {DEFAULT_MODEL}")


class BagWriter:
    """Wraps the learned selector; writes at every control step what the robot's topics would carry."""

    def __init__(self, inner: LearnedSelector, bag, label: int):
        self.inner, self.bag, self.label = inner, bag, label
        self.initial = inner.initial
        self.steps = []  # (t, gamma, request) of the selector's feature steps

    def reset(self):
        self.inner.reset()

    def choose(self, t, state, u_des, obstacles, last):
        stamp = rospy.Time.from_sec(T0 + t)
        if t == 0.0:
            self.bag.write("/mbcbf/backup_label", BackupLabel(backup=self.label, source="test"), stamp)
        self.bag.write("/mbcbf/cmd_vel_desired", conv.twist_from_u(u_des), stamp)
        self.bag.write("/mbcbf/obstacles", conv.obstacles_msg(obstacles, stamp, "global"), stamp)
        u = np.zeros(2) if last is None else last.u  # what nodes/sim_robot's odometry twist reports
        self.bag.write("/mbcbf/odom", conv.odom_from_state(state, u, stamp, "global", "base_link"), stamp)
        before = self.inner.estimator.gamma
        request = self.inner.choose(t, state, u_des, obstacles, last)
        if self.inner.estimator.gamma is not before:
            self.steps.append((t, self.inner.estimator.gamma.copy(), request))
        return request


def replay_as_the_node(path, model):
    """The intention node's callbacks, fed the bag in record order (odometry last within a time)."""
    est = IntentionEstimator(model, PREDICTOR)
    steps = []
    with rosbag.Bag(str(path)) as bag:
        msgs = sorted(bag.read_messages(), key=lambda m: (m[2].to_sec(), m[0] == "/mbcbf/odom"))
    for topic, msg, stamp in msgs:
        t = stamp.to_sec()
        if topic == "/mbcbf/cmd_vel_desired":
            est.command(t, conv.u_from_twist(msg))
        elif topic == "/mbcbf/obstacles":
            obstacles, t_obs = conv.obstacles_from_msg(msg)
            est.obstacles(t_obs, obstacles)
        elif topic == "/mbcbf/odom":
            pose, vel = odometry_msg_inputs(msg)
            request = est.odometry(conv.stamp_or_now(msg.header.stamp), pose, vel)
            if request is not None:
                steps.append((t - T0, est.gamma.copy(), request))
    return steps


@pytest.fixture(scope="module")
def recorded(tmp_path_factory, filt_module):
    model = cached_model(DEFAULT_MODEL)
    sc = random_scenario(np.random.default_rng(4), duration=6.0, kind="moving-obstacle")
    path = tmp_path_factory.mktemp("bag") / "sim-run.bag"
    with rosbag.Bag(str(path), "w") as bag:
        writer = BagWriter(LearnedSelector(model, PREDICTOR), bag, label=0)
        ep = run_episode(sc, selector=writer, seed=4, filt=filt_module)
    return model, path, writer.steps, ep


@pytest.fixture(scope="module")
def filt_module():
    from mbcbf import BackupFilter

    return BackupFilter()


@needs_model
def test_sim_and_node_paths_give_the_same_features_and_requests(recorded):
    model, path, sim_steps, ep = recorded
    node_steps = replay_as_the_node(path, model)
    assert len(sim_steps) == 6.0 * model.dataset.rate  # one feature step per 1/rate s of the 6 s run
    np.testing.assert_allclose([t for t, _, _ in node_steps], [t for t, _, _ in sim_steps], atol=1e-6)
    np.testing.assert_allclose(np.array([g for _, g, _ in node_steps]), np.array([g for _, g, _ in sim_steps]),
                               rtol=0, atol=1e-12)
    assert [r for _, _, r in node_steps] == [r for _, _, r in sim_steps]
    requests = [r for _, _, r in sim_steps]
    assert set(requests) & {0, 1, 2}
    print("requests:", requests)


@needs_model
def test_bag_data_set_has_the_features_the_simulation_saw(recorded):
    model, path, sim_steps, _ = recorded
    (bag_ep,) = episodes_from_bag(str(path), dataset=model.dataset, feat=model.features)
    np.testing.assert_allclose(bag_ep.t - T0, [t for t, _, _ in sim_steps], atol=1e-9)
    np.testing.assert_allclose(bag_ep.gamma, np.array([g for _, g, _ in sim_steps]), rtol=0, atol=1e-12)
    assert np.all(bag_ep.label == 0)


def test_sim_odometry_is_the_odometry_message_of_the_simulated_robot():
    """The sim's inputs are those of nodes/sim_robot's Odometry, rotated by the full quaternion."""
    for state, u in (([1.0, -2.0, 2.5], [0.7, -0.4]), ([0.0, 0.0, -3.1], [-0.3, 1.2])):
        msg = conv.odom_from_state(state, u, rospy.Time.from_sec(1.0), "global", "base_link")
        pose, vel = odometry_msg_inputs(msg)
        np.testing.assert_array_equal(np.concatenate(sim_odometry(state, u)), np.concatenate([pose, vel]))
        np.testing.assert_allclose(vel, [u[0] * np.cos(state[2]), u[0] * np.sin(state[2]), 0.0, u[1]], atol=1e-12)
    tilted = conv.odom_from_state([0, 0, 0], [1.0, 0.0], rospy.Time.from_sec(1.0), "global", "base_link")
    q = tilted.pose.pose.orientation
    q.x, q.y, q.z, q.w = 0.0, np.sin(0.25), 0.0, np.cos(0.25)  # pitched up by 0.5 rad: the twist climbs
    _, vel = odometry_msg_inputs(tilted)
    np.testing.assert_allclose(vel[:3], [np.cos(0.5), 0.0, -np.sin(0.5)], atol=1e-12)


def test_feature_grid_and_stale_command():
    from mbcbf.intention.config import FeatureConfig

    s = FeatureStream(FeatureConfig(), rate=20.0, cmd_timeout=0.5)
    s.command(0.0, [0.5, 0.1])
    s.obstacles(0.0, [])
    due = [t for t in np.arange(0.0, 1.0, 0.02) if s.odometry(t, [0, 0, 0, 0], [0, 0, 0, 0]) is not None]
    assert len(due) == 20  # 20 Hz over 1 s from 50 Hz odometry
    assert s.odometry(2.0, [0, 0, 0, 0], [0, 0, 0, 0])[8:10].tolist() == [0.0, 0.0]  # 2 s old: stop


@needs_model
def test_odometry_height_slope_and_side_slip_do_not_change_the_request():
    """The shipped model was trained on a planar unicycle: its odometry z, vertical speed and side slip are 0.
    A real robot's odometry has all three (the odom origin's height, a ramp, track slip); they must not change
    what is requested (before the dead features were masked, z = 0.05 m changed 67 % of the predictions)."""
    from mbcbf.geometry import quaternion_from_yaw
    from mbcbf.intention.runtime import Quaternion, odometry_inputs
    from mbcbf.obstacles import Obstacle
    from mbcbf.plant import unicycle_step

    model = cached_model(DEFAULT_MODEL)
    assert set(model.dead) == {2, 5, 6}, f"the shipped model's constant training features changed: {model.dead}"
    runs = []
    for real in (False, True):
        est = IntentionEstimator(model, PREDICTOR)
        est.obstacles(0.0, [Obstacle(3.0, 0.3, radius=0.6)])
        state, out = np.array([0.0, 0.0, 0.1]), []
        for k in range(120):  # 12 s at 10 Hz: towards the cone, then a turn and back
            t = 0.1 * k
            u = np.array([0.8 if k < 60 else -0.5, 0.3 * np.sin(0.2 * k)])
            est.command(t, u)
            z, slip, climb = (0.35 + 0.01 * k, 0.03 * np.sin(k), 0.04) if real else (0.0, 0.0, 0.0)
            pose, vel = odometry_inputs((state[0], state[1], z), Quaternion(*quaternion_from_yaw(state[2])),
                                        (u[0], slip, climb), (0.0, 0.0, u[1]))
            est.odometry(t, pose, vel)
            out.append((est.request, None if est.rewards is None else est.rewards.copy()))
            state = unicycle_step(state, u, 0.1)
        runs.append(out)
    assert len({r for r, _ in runs[0]}) > 1  # the run asks for more than one backup
    for (r0, w0), (r1, w1) in zip(*runs):
        assert r0 == r1
        assert (w0 is None and w1 is None) or np.array_equal(w0, w1)

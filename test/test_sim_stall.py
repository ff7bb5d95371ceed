"""The stall (``mbcbf.sim.blocked.stalled_longest``): the longest stretch the driver pushes and the robot stays near
where it began -- against hand-made trajectories, a brute-force reference on random ones, and the rocking deadlock
the windowed blocked metric counts in bits only."""
import math

import numpy as np
import pytest

from mbcbf.geometry import wrap_angle
from mbcbf.sim.blocked import blocked_mask, longest_run, stalled_longest
from mbcbf.sim.config import BlockedConfig

DT = 0.02


def _run(poses, u_des, label=None, config=None):
    """stalled_longest of poses (N + 1, 3): the first N are the steps' poses, the last closes the run."""
    poses = np.asarray(poses, float)
    t = DT * np.arange(len(poses) - 1)
    return stalled_longest(t, poses[:-1], u_des, label, config or BlockedConfig(), final_state=poses[-1], dt=DT)


def _brute(poses, u_des, label, c):
    """The definition, literally: every start a and every end e, poses a..e in a's ball, steps a..e-1 asking."""
    poses = np.asarray(poses, float)
    n = len(poses) - 1
    asks = [(abs(u_des[k][0]) >= c.v_des_min or abs(u_des[k][1]) >= c.w_des_min)
            and (label is None or int(label[k]) not in c.exclude_labels) for k in range(n)]
    best = 0.0
    for a in range(n):
        if not asks[a]:
            continue
        e = a
        while e < n and asks[e]:
            p = poses[e + 1]
            if math.hypot(p[0] - poses[a, 0], p[1] - poses[a, 1]) > c.stall_radius or \
                    abs(wrap_angle(p[2] - poses[a, 2])) > c.stall_heading:
                break
            e += 1
        best = max(best, DT * (e - a))
    return best


def _drive(segments):
    """Poses from (steps, v, w) segments integrated with unicycle steps of DT, and the driver's u_des (the same
    commands unless a segment gives its own as a 4th and 5th entry)."""
    x = np.zeros(3)
    poses, u_des = [x.copy()], []
    for seg in segments:
        steps, v, w = seg[:3]
        des = seg[3:] if len(seg) > 3 else (v, w)
        for _ in range(steps):
            x = x + DT * np.array([v * math.cos(x[2]), v * math.sin(x[2]), w])
            poses.append(x.copy())
            u_des.append(des)
    return np.array(poses), np.array(u_des, float)


def test_driving_as_asked_stalls_only_until_it_leaves_the_ball():
    poses, u_des = _drive([(500, 0.5, 0.0)])  # 0.5 m/s: 0.25 m after 0.5 s
    assert _run(poses, u_des) == pytest.approx(0.5, abs=DT + 1e-9)
    poses, u_des = _drive([(500, 0.0, 1.0)])  # turning in place at 1 rad/s: 0.5 rad after 0.5 s
    assert _run(poses, u_des) == pytest.approx(0.5, abs=DT + 1e-9)


def test_standing_while_the_driver_pushes_then_driving():
    poses, u_des = _drive([(150, 0.0, 0.0, 0.8, 0.0), (500, 0.5, 0.0)])  # stands 3 s, then 0.25 m at 0.5 m/s
    assert _run(poses, u_des) == pytest.approx(3.5, abs=DT + 1e-9)
    # a driver who lets go of the stick for 0.2 s splits it: 2 s standing, then 0.8 s standing + 0.5 s driving
    poses, u_des = _drive([(100, 0.0, 0.0, 0.8, 0.0), (10, 0.0, 0.0, 0.0, 0.0), (40, 0.0, 0.0, 0.8, 0.0),
                           (500, 0.5, 0.0)])
    assert _run(poses, u_des) == pytest.approx(2.0, abs=DT + 1e-9)
    # nobody asks: no stall, however long it stands
    poses, u_des = _drive([(500, 0.0, 0.0, 0.1, 0.2)])
    assert _run(poses, u_des) == 0.0


def test_a_rocking_deadlock_is_one_stall_the_windowed_metric_cuts_into_bits():
    # lab 9 of seed 0 (building profile), as traced: the driver holds full right lock and creeps, the robot rocks
    # 10 cm forward and back with a 4 s period, heading swinging 0.3 rad, for 16 s
    n = 800
    t = DT * np.arange(n + 1)
    poses = np.stack([3.25 + 0.05 * np.sin(2 * math.pi * t / 4.0), -0.18 + 0.0 * t,
                      0.2 + 0.15 * np.sin(2 * math.pi * t / 4.0 + 1.0)], axis=1)
    u_des = np.stack([0.15 + 0.0 * t[:-1], -1.5 + 0.0 * t[:-1]], axis=1)
    stall = _run(poses, u_des)
    assert stall == pytest.approx(n * DT, abs=DT + 1e-9)
    mask = blocked_mask(t[:-1], poses[:-1], u_des, config=BlockedConfig(), final_state=poses[-1], dt=DT)
    assert longest_run(mask) * DT < 2.0  # the windowed metric: never 2 s in a row


def test_excluded_labels_and_off():
    poses, u_des = _drive([(200, 0.0, 0.0, 0.8, 0.0)])
    assert _run(poses, u_des) == pytest.approx(4.0, abs=1e-9)
    assert _run(poses, u_des, label=np.ones(200, int)) == 0.0  # stopping near is meant
    assert _run(poses, u_des, label=np.ones(200, int), config=BlockedConfig(exclude_labels=())) == \
        pytest.approx(4.0, abs=1e-9)
    assert _run(poses, u_des, config=BlockedConfig(stall_radius=0.0)) == 0.0
    assert stalled_longest([], np.zeros((0, 3)), np.zeros((0, 2))) == 0.0


@pytest.mark.parametrize("seed", range(12))
def test_against_brute_force_on_random_runs(seed):
    rng = np.random.default_rng(seed)
    segments = []
    for _ in range(rng.integers(3, 9)):
        steps = int(rng.integers(5, 120))
        kind = rng.integers(4)
        if kind == 0:  # drives as asked
            v, w = rng.uniform(-0.8, 0.8), rng.uniform(-1.5, 1.5)
            segments.append((steps, v, w))
        elif kind == 1:  # stands or creeps while pushed
            segments.append((steps, rng.uniform(-0.03, 0.03), rng.uniform(-0.1, 0.1), rng.uniform(-1, 1),
                             rng.uniform(-1.5, 1.5)))
        elif kind == 2:  # rocks: back and forth under a held command
            for _ in range(int(rng.integers(1, 4))):
                segments.append((steps // 2 + 1, 0.2, 0.3, 0.6, -1.5))
                segments.append((steps // 2 + 1, -0.2, -0.3, 0.6, -1.5))
        else:  # nobody asks
            segments.append((steps, 0.0, 0.0, rng.uniform(-0.2, 0.2), rng.uniform(-0.4, 0.4)))
    poses, u_des = _drive(segments)
    label = rng.integers(0, 3, len(u_des)) if seed % 3 == 0 else None
    c = BlockedConfig(stall_radius=float(rng.uniform(0.1, 0.4)), stall_heading=float(rng.uniform(0.2, 0.8)))
    assert _run(poses, u_des, label, c) == pytest.approx(_brute(poses, u_des, label, c), abs=1e-9)


@pytest.mark.parametrize("bad", [{"stall_radius": -0.1}, {"stall_radius": float("nan")}, {"stall_heading": 0.0},
                                 {"stall_heading": "wide"}])
def test_bad_settings(bad):
    with pytest.raises(ValueError, match="stall_"):
        BlockedConfig(**bad)


def test_a_driver_metric_and_an_episode_metric_alike():
    """The stall is in Episode.metrics() (the demo's metrics.json) and in the driver metrics (driver.md, the paired
    comparison), the same number from the same rule, a custom rule honoured by both."""
    from mbcbf.sim.driver_metrics import METRIC_KEYS, episode_driver_metrics
    from mbcbf.sim.episode import Episode

    poses, u_des = _drive([(150, 0.0, 0.0, 0.8, 0.0), (500, 0.5, 0.0)])
    n = len(u_des)
    u = np.diff(poses[:, :2], axis=0) / DT
    ep = Episode.from_arrays(DT * np.arange(n), poses[:-1], np.c_[np.hypot(u[:, 0], u[:, 1]), np.zeros(n)], u_des,
                             np.zeros(n, dtype=int), np.ones(n))
    assert "stalled_longest" in METRIC_KEYS
    expected = stalled_longest(ep.t, ep.states, ep.u_des, ep.label, BlockedConfig(), final_state=ep.final_state,
                               dt=ep.scenario.dt)
    assert expected > 2.5
    assert ep.metrics()["stalled_longest"] == episode_driver_metrics(ep)["stalled_longest"] == expected
    wide = BlockedConfig(stall_radius=1.0)
    assert ep.metrics(wide)["stalled_longest"] == episode_driver_metrics(ep, blocked=wide)["stalled_longest"] > expected

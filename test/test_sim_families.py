"""The blocked-driver metric and the named scenario families (learned vs each single backup)."""
import os

import numpy as np
import pytest

from mbcbf.sim.config import BlockedConfig
from mbcbf.sim.episode import blocked_mask, longest_run, run_episode
from mbcbf.sim.evaluation import markdown_table, run_eval, summarise, write_tables
from mbcbf.sim.families import FAMILIES, MOVING_FAMILIES, family_names, family_scenarios

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MODEL = os.path.join(ROOT, "models", "intent-lstm.pt")


def test_blocked_mask_by_hand():
    """0.5 s driving, 1 s standing while pushing, 0.5 s turning in place as asked, 0.5 s refused a turn."""
    dt = 0.02
    t = np.arange(125) * dt
    x = np.zeros((125, 3))
    u_des = np.zeros((125, 2))
    for k in range(125):
        if k < 25:  # drives at 0.8 m/s as asked
            x[k, 0], u_des[k] = 0.8 * k * dt, (0.8, 0.0)
        elif k < 75:  # stands while the driver pushes 0.8 m/s: blocked
            x[k, 0], u_des[k] = 0.8 * 25 * dt, (0.8, 0.0)
        elif k < 100:  # turns in place at 1 rad/s as asked: not blocked
            x[k, 0], x[k, 2], u_des[k] = 0.4, (k - 75) * dt, (0.0, 1.0)
        else:  # asked to turn, does not: blocked
            x[k, 0], x[k, 2], u_des[k] = 0.4, 25 * dt, (0.0, 1.0)
    final = x[-1]
    mask = blocked_mask(t, x, u_des, config=BlockedConfig(), final_state=final, dt=dt)
    expected = np.zeros(125, dtype=bool)
    expected[25:75] = True  # the speed of step k is over [t_k, t_k+1]
    expected[100:] = True
    np.testing.assert_array_equal(mask, expected)
    assert longest_run(mask) == 50
    # a driver whose label means "stop near" is never blocked by a stop
    label = np.ones(125, dtype=int)
    assert not blocked_mask(t, x, u_des, label, BlockedConfig(), final, dt).any()
    assert blocked_mask(t, x, u_des, label, BlockedConfig(exclude_labels=()), final, dt).sum() == expected.sum()


def test_blocked_mask_counts_a_robot_dithering_in_place():
    """A driver holding a turn in place (w_des = -1.5) while the robot turns back and forth, as in lab scenario 12
    (18 s): it turns on most 0.2 s windows, gets nowhere over 1 s, and is blocked; with
    ``net_window: 0`` (the old rule) it is not.  A robot turning as asked, or slowing to a stand, is not flagged
    by the net rule, nor a robot that follows a driver who alternates the command."""
    dt, n = 0.02, 300
    t = np.arange(n) * dt
    u_des = np.tile([0.0, -1.5], (n, 1))
    x = np.zeros((n, 3))
    x[:, 2] = 0.1 * np.sin(2 * np.pi * t / 0.5) - 0.02 * t  # swings +-0.1 rad twice a second, drifts 0.02 rad/s
    final = x[-1]
    old = blocked_mask(t, x, u_des, config=BlockedConfig(net_window=0.0), final_state=final, dt=dt)
    new = blocked_mask(t, x, u_des, config=BlockedConfig(), final_state=final, dt=dt)
    assert old.mean() < 0.2  # the 0.2 s window sees the robot turning most of the time
    assert new[: n - 50].all() and longest_run(new) >= n - 50  # blocked all along (the last second is clipped)
    # turning as asked: never blocked
    x_ok = np.zeros((n, 3))
    x_ok[:, 2] = -1.5 * t
    assert not blocked_mask(t, x_ok, u_des, config=BlockedConfig(), final_state=x_ok[-1] + [0, 0, -1.5 * dt],
                             dt=dt).any()
    # slowing to a stand while the driver pushes: the net rule adds nothing before the stand
    v = np.clip(1.0 - t, 0.0, None)
    x_stop = np.zeros((n, 3))
    x_stop[1:, 0] = np.cumsum(v[:-1] * dt)
    push = np.tile([0.8, 0.0], (n, 1))
    a = blocked_mask(t, x_stop, push, config=BlockedConfig(net_window=0.0), final_state=x_stop[-1], dt=dt)
    b = blocked_mask(t, x_stop, push, config=BlockedConfig(), final_state=x_stop[-1], dt=dt)
    np.testing.assert_array_equal(a, b)
    # a driver who alternates left and right every 0.3 s, followed faithfully: the mean command asks nothing
    alt = np.column_stack([np.zeros(n), np.where((np.arange(n) // 15) % 2 == 0, 1.5, -1.5)])
    x_alt = np.zeros((n, 3))
    x_alt[1:, 2] = np.cumsum(alt[:-1, 1] * dt)
    end = x_alt[-1] + [0, 0, alt[-1, 1] * dt]
    np.testing.assert_array_equal(blocked_mask(t, x_alt, alt, config=BlockedConfig(), final_state=end, dt=dt),
                                  blocked_mask(t, x_alt, alt, config=BlockedConfig(net_window=0.0), final_state=end,
                                               dt=dt))  # (the 0.2 s rule flags the instants of reversal, as before)
    with pytest.raises(ValueError, match="net_window"):
        BlockedConfig(net_window=-1.0)


def test_families_are_named_seeded_and_valid():
    assert set(FAMILIES) >= {"hold-their-line", "steer-late", "small-clearance", "reversed", "moving",
                             "two-obstacles", "stop-near", "back-away"}
    a = family_scenarios("hold-their-line", 30, seed=0)
    assert len(a) == 30 and a[:5] == family_scenarios("hold-their-line", 5, seed=0)  # n does not reseed
    assert a[0] != family_scenarios("hold-their-line", 1, seed=1)[0]
    assert all(0.05 <= sc.driver["margin"] <= 0.35 and sc.driver["speed"] == 1.0 for sc in a)
    assert all(abs(sc.start[2]) > 2.0 for sc in family_scenarios("reversed", 5))
    assert family_names("all") == list(FAMILIES) and family_names("moving, stop-near") == ["moving", "stop-near"]
    with pytest.raises(ValueError, match="unknown scenario famil"):
        family_names("nope")


@pytest.mark.skipif(not os.path.isfile(MODEL), reason="no shipped intention model")
def test_learned_reaches_as_many_goals_as_each_single_backup_per_family(tmp_path):
    """Per family: learned (the shipped model + the Supervisor's anti-blocking law) reaches at least as many
    goals as each single backup; h >= 0 and input bounds throughout; learned's driver is not blocked."""
    import mbcbf.intention.training.selector  # noqa: F401  (registers "learned")

    n = 2
    rows = run_eval(n, [0, 1, 2, "learned"], seed=0, duration=20.0, progress=False, families=list(FAMILIES))
    assert len(rows) == len(FAMILIES) * n * 4
    assert all(r["min_h"] is None or r["min_h"] >= 0.0 for r in rows)
    by = {(s["family"], s["selector"]): s for s in summarise(rows)}
    for fam in FAMILIES:
        learned = by[(fam, "learned")]
        for single in ("k_b0", "k_b1", "k_b2"):
            assert learned["reach_rate"] >= by[(fam, single)]["reach_rate"], (fam, single)
        if fam in MOVING_FAMILIES:
            assert learned["blocked_share"] <= 0.05 and learned["blocked_longest"] <= 2.0, fam
    # the single backups fail somewhere: the families discriminate
    assert min(by[(f, s)]["reach_rate"] for f in FAMILIES for s in ("k_b0", "k_b1", "k_b2")) < 1.0
    paths = write_tables(rows, tmp_path)
    assert os.path.isfile(paths["families"]) and "hold-their-line" in markdown_table(summarise(rows))


def test_episode_metrics_report_blocking(filt):
    sc = family_scenarios("hold-their-line", 1, seed=0)[0]
    ep = run_episode(sc, selector=0, seed=0, filt=filt, duration=10.0)
    m = ep.metrics()
    mask = ep.blocked()
    assert m["blocked_share"] == pytest.approx(mask.mean())
    assert m["blocked_longest"] == pytest.approx(longest_run(mask) * sc.dt)
    assert m["blocked_longest"] > 2.0  # k_b0 alone holds this driver still

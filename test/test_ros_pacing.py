"""StepPacer: every odometry message steps at the control rate despite jitter; faster odometry is thinned."""
import numpy as np
import pytest

from mbcbf.ros.pacing import StepPacer


def _steps(times, rate=50.0, burst=2.0):
    pacer = StepPacer(rate, burst)
    return [t for t in times if pacer.ready(t)]


def _jittered(rate, seconds, jitter, seed=0):
    """Message times of a sender that sleeps to a schedule: each interval 1/rate +- jitter, the schedule kept."""
    rng = np.random.default_rng(seed)
    k = np.arange(int(rate * seconds))
    return k / rate + rng.uniform(-jitter, jitter, size=k.size)


def test_every_message_of_a_jittered_50_hz_odometry_steps():
    times = np.sort(_jittered(50.0, 20.0, 0.004))  # intervals 12-28 ms
    assert min(np.diff(times)) < 0.9 / 50.0  # the short intervals the old 0.9-period rule refused
    assert len(_steps(times)) == len(times)


def test_the_old_rule_loses_the_short_intervals():  # the reference this module replaces (nodes/safety_filter)
    times = np.sort(_jittered(50.0, 20.0, 0.004))
    last, kept = -1.0, 0
    for t in times:
        if t - last >= 0.9 / 50.0:
            last, kept = t, kept + 1
    assert kept < 0.95 * len(times)


@pytest.mark.parametrize("odom_rate", [100.0, 200.0, 1000.0])
def test_faster_odometry_is_thinned_to_the_control_rate(odom_rate):
    times = np.arange(0.0, 10.0, 1.0 / odom_rate)
    steps = np.array(_steps(times))
    assert abs(len(steps) / 10.0 - 50.0) <= 0.2 + 2.0 / 10.0  # the rate, plus at most the saved burst
    windows = np.searchsorted(steps, steps + 1.0 / 50.0) - np.arange(len(steps))
    assert windows.max() <= 2 + 1  # never more than the burst back to back (+ the one the window starts on)


def test_burst_bounds_the_steps_after_a_pause():
    pacer = StepPacer(50.0, burst=2.0)
    assert pacer.ready(0.0)
    # after a long pause at most `burst` steps run at once
    assert [pacer.ready(10.0) for _ in range(4)] == [True, True, False, False]


def test_a_clock_that_goes_back_earns_nothing():
    pacer = StepPacer(50.0, burst=1.0)
    assert pacer.ready(5.0)
    assert not pacer.ready(4.0)
    assert not pacer.ready(5.0)
    assert pacer.ready(5.02)


@pytest.mark.parametrize("rate,burst", [(0.0, 2.0), (-1.0, 2.0), (float("inf"), 2.0), (float("nan"), 2.0),
                                        (True, 2.0), ("50", 2.0), (50.0, 0.5), (50.0, float("nan"))])
def test_bad_settings_are_refused(rate, burst):
    with pytest.raises((ValueError, TypeError), match="StepPacer"):
        StepPacer(rate, burst)


@pytest.mark.parametrize("burst", [0.5, float("nan"), "2", True])
def test_bad_step_burst_in_the_loop_config_is_refused(burst):
    from mbcbf.ros.safety import LoopConfig

    with pytest.raises((ValueError, TypeError), match="step_burst"):
        LoopConfig(step_burst=burst)
    assert LoopConfig(step_burst=3).step_burst == 3

"""The ROS edge's fault handling without a master (issue 11): mbcbf.ros.{faults, inputs, bridge, safety}."""

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor
from mbcbf.reasons import StopReason
from mbcbf.ros.bridge import ESTOP, OK, Bridge, BridgeConfig, Refused
from mbcbf.ros.faults import FaultLog, guarded
from mbcbf.ros.inputs import InputLimits, receipt_stamp
from mbcbf.ros.safety import LoopConfig, SafetyLoop

CONE = Obstacle(3.0, 0.0, radius=0.6)


@pytest.fixture(scope="module")
def filt():
    return BackupFilter(FilterConfig())


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


# ------------------------------------------------------------------ faults
def test_fault_log_logs_each_cause_once_then_rate_limited():
    lines, clock = [], Clock()
    log = FaultLog(lines.append, every=10.0, clock=clock)
    assert log.report("a", "first a") and log.report("b", "first b")
    for _ in range(5):
        clock.t += 1.0
        assert not log.report("a", "again a")
    assert lines == ["first a", "first b"] and log.count("a") == 5
    clock.t = 10.5
    assert log.report("a", "again a")
    assert lines[-1] == "again a (5 more since the last report)"


def test_guarded_never_raises_stops_and_logs_once_per_cause():
    lines, stops = [], []
    log = FaultLog(lines.append, clock=Clock())

    def tick(x):
        if x > 0:
            raise ArithmeticError(f"bad {x}")  # a changing message, one cause (the same line)
        return "ok"

    cb = guarded("node tick", tick, log, lambda: stops.append(1))
    assert cb(0) == "ok"
    for x in (1, 2, 3):
        assert cb(x) is None
    assert len(stops) == 3  # every failed tick commands a stop
    assert len(lines) == 1 and "ArithmeticError: bad 1" in lines[0] and "Traceback" in lines[0]
    assert "commanding a stop" in lines[0]


def test_guarded_is_silent_after_shutdown_and_survives_a_failing_stop():
    lines, down = [], [False]
    log = FaultLog(lines.append, clock=Clock())

    def boom(_):
        raise RuntimeError("publish() to a closed topic")

    def bad_stop():
        raise RuntimeError("no topic")

    cb = guarded("n", boom, log, bad_stop, lambda: down[0])
    assert cb(None) is None and len(lines) == 2 and "the stop failed too" in lines[1]
    down[0] = True
    assert cb(None) is None and len(lines) == 2  # shutting down: nothing runs, nothing logged


# ------------------------------------------------------------------ inputs
def test_receipt_stamp_clamps_future_stamps():
    assert receipt_stamp(10.0, 10.2) == (10.0, 0.0)
    assert receipt_stamp(13.0, 10.0) == (10.0, 3.0)


@pytest.mark.parametrize("obstacle", [(0, 0, 1e308, 0, 1), (1e308, 0, 0, 0, 1), (0, 0, 0, 0, 1e9),
                                      (0, 0, 0, 30.0, 1)])
def test_absurd_obstacles_are_rejected(obstacle):
    with pytest.raises(ValueError, match="obstacle 0"):
        InputLimits().check_obstacle("obstacle 0", *obstacle)


def test_input_limits_validation():
    with pytest.raises(ValueError, match="max_speed"):
        InputLimits(max_speed=0.0)
    with pytest.raises(ValueError, match="unknown"):
        InputLimits.from_dict({"max_sped": 3.0})


# ------------------------------------------------------------------ safety loop
def loop_with(filt, **kw):
    return SafetyLoop(Supervisor(filt), LoopConfig(**kw), [CONE])


def test_future_odometry_stamp_cannot_keep_a_frozen_state_fresh(filt):
    """Issue 11 item 2: one odometry stamped 3 s ahead, then none: stop after odom_timeout, not 3.2 s."""
    loop = loop_with(filt, odom_timeout=0.2)
    loop.on_desired([0.5, 0.0], 100.0)
    assert loop.on_odom([0.0, 0.0, 0.0], 103.0, received=100.0) == pytest.approx(3.0)
    assert loop.step(100.1).stop_reason is StopReason.NONE
    out = loop.step(100.25)
    assert out.stop_reason is StopReason.STALE_ODOMETRY and out.stop_text == StopReason.STALE_ODOMETRY.value
    assert np.all(out.u == 0)


def test_future_obstacle_stamp_is_the_receipt_time(filt):
    loop = loop_with(filt)
    loop.on_obstacles([Obstacle(5.0, 0.0, vx=-1.0, radius=0.4)], 60.0, received=10.0)
    loop.on_odom([0.0, 0.0, 0.0], 10.5, received=10.5)
    moved = [o for o in loop.step(10.5).obstacles if o.radius == 0.4][0]
    assert moved.x == pytest.approx(4.5)  # moved forward 0.5 s from the receipt, not back 49.5 s


@pytest.mark.parametrize("call", [
    lambda lp: lp.on_obstacles([Obstacle(0.0, 5.0, vx=1e308)], 0.0),
    lambda lp: lp.on_obstacles([Obstacle(0.0, 5.0), Obstacle(1e300, 0.0)], 0.0),
    lambda lp: lp.on_odom([1e308, 0.0, 0.0], 0.0),
    lambda lp: lp.on_desired([1e308, 0.0], 0.0),
])
def test_absurd_inputs_raise_value_error(filt, call):
    loop = loop_with(filt)
    with pytest.raises(ValueError, match="beyond|radius"):
        call(loop)


def test_an_error_while_moving_obstacles_is_a_stop_not_an_exception(filt):
    loop = loop_with(filt)
    loop.obstacles.update([Obstacle(0.0, 5.0, vx=1e308)], 0.0)  # past the input check (e.g. a future bug)
    loop.on_odom([0.0, 0.0, 0.0], 10.0)
    out = loop.step(10.0)
    assert out.stop_reason is StopReason.FILTER_ERROR and out.stop_detail and np.all(out.u == 0)


# ------------------------------------------------------------------ bridge sources
def test_bridge_takes_commands_only_from_its_sources():
    br = Bridge(BridgeConfig(command_sources=["/safety_filter"], estop_release_sources=["/estop_panel"]))
    with pytest.raises(Refused, match="/rogue"):
        br.on_command([0.5, 0.0], 0.0, "/rogue")
    with pytest.raises(Refused):
        br.on_command([0.5, 0.0], 0.0)  # no callerid
    assert br.command(0.01)[1] != OK
    br.on_command([0.5, 0.0], 0.0, "/safety_filter")
    assert br.command(0.01)[1] == OK
    br.on_estop(True, "/rogue")  # anyone may stop the robot
    with pytest.raises(Refused, match="e-stop release"):
        br.on_estop(False, "/rogue")
    assert br.command(0.02)[1] == ESTOP
    br.on_estop(False, "/estop_panel")
    assert br.command(0.02)[1] == OK


@pytest.mark.parametrize("bad", [[], "", "/safety_filter", [""], [3]])
def test_bridge_sources_validation(bad):
    with pytest.raises(ValueError, match="command_sources"):
        BridgeConfig(command_sources=bad)


def test_least_intervention_is_the_cores_string_and_minus_one_only_on_the_wire():
    conv = pytest.importorskip("mbcbf.ros.conversions")
    from mbcbf import LEAST_INTERVENTION
    from mbcbf.ground.labels import LEAST_INTERVENTION as label_li

    assert label_li is LEAST_INTERVENTION == "least-intervention"
    assert conv.request_from_wire(-1) == LEAST_INTERVENTION and conv.request_from_wire(2) == 2
    assert conv.request_to_wire(LEAST_INTERVENTION) == -1 and conv.request_to_wire(1) == 1
    with pytest.raises(ValueError):
        conv.request_to_wire(-1)  # -1 is no core request

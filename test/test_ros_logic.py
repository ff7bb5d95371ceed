"""The ROS nodes' logic without a master: mbcbf.ros.{safety, bridge, params} and the plant's step."""
import math

import numpy as np
import pytest

from mbcbf import LEAST_INTERVENTION, BackupFilter, FilterConfig, Obstacle, Supervisor
from mbcbf.plant import unicycle_step
from mbcbf.reasons import StopReason
from mbcbf.ros import params
from mbcbf.ros.bridge import ESTOP, NO_COMMAND, OK, WATCHDOG, Bridge, BridgeConfig, track_speeds
from mbcbf.ros.safety import LoopConfig, SafetyLoop

CONE = Obstacle(3.0, 0.0, radius=0.6)


@pytest.fixture(scope="module")
def filt():
    return BackupFilter(FilterConfig())


def loop_with(filt, **kw):
    return SafetyLoop(Supervisor(filt), LoopConfig(**kw), [CONE])


# ------------------------------------------------------------------ safety loop
def test_no_and_stale_odometry_stop(filt):
    loop = loop_with(filt, odom_timeout=0.2)
    loop.on_desired([0.5, 0.0], 0.0)
    out = loop.step(0.0)
    assert out.stop_reason is StopReason.NO_ODOMETRY and np.all(out.u == 0) and math.isnan(out.h)
    loop.on_odom([0.0, 0.0, 0.0], 1.0)
    assert loop.step(1.1).stop_reason is StopReason.NONE
    out = loop.step(1.25)
    assert out.stop_reason is StopReason.STALE_ODOMETRY and np.all(out.u == 0)
    assert out.h == pytest.approx(3.0 - 0.6)


def test_h_is_the_footprints():
    """SafetyStatus.h is the filter's h(x): with a footprint (the building profile), the distance of its nearest
    circle, written out here (it was the point's h: 0.3 m too safe for the GVR-Bot beside a wall)."""
    fp = [[-0.2967, 0.2993], [0.0, 0.2993], [0.2967, 0.2993]]
    gvr = BackupFilter(FilterConfig(footprint=fp))
    loop = SafetyLoop(Supervisor(gvr), LoopConfig(), [CONE])
    state = [1.0, 0.5, 0.3]
    loop.on_odom(state, 1.0)
    loop.on_desired([0.0, 0.0], 1.0)
    out = loop.step(1.0)
    ref = min(math.hypot(3.0 - (state[0] + d * math.cos(state[2])), 0.0 - (state[1] + d * math.sin(state[2])))
              - 0.6 - r for d, r in fp)
    assert out.stop_reason is StopReason.NONE
    assert out.h == pytest.approx(ref, abs=1e-9)
    assert out.h == pytest.approx(out.result.h, abs=1e-9)  # the core's h(x) at the same state


def test_step_matches_the_supervisor(filt):
    loop = loop_with(filt)
    ref = Supervisor(filt)
    state, u_des = [1.0, 0.2, 0.1], [0.9, 0.3]
    loop.on_odom(state, 5.0)
    loop.on_desired(u_des, 5.0)
    out = loop.step(5.01)
    expected = ref.step(state, u_des, [CONE], None)
    np.testing.assert_allclose(out.u, expected.u)
    assert out.active == expected.backup and out.result is not None


def test_desired_times_out_to_zero(filt):
    loop = loop_with(filt, cmd_timeout=0.5)
    loop.on_desired([0.7, 0.1], 0.0)
    np.testing.assert_array_equal(loop.desired(0.4), [0.7, 0.1])
    np.testing.assert_array_equal(loop.desired(0.6), [0.0, 0.0])


def test_moving_obstacles_are_propagated_to_the_odometry_time(filt):
    loop = loop_with(filt)
    loop.on_obstacles([Obstacle(5.0, 1.0, vx=-1.0, vy=0.5, radius=0.4)], 10.0)
    loop.on_odom([0.0, 0.0, 0.0], 10.5)
    out = loop.step(10.5)
    moved = [o for o in out.obstacles if o.radius == 0.4][0]
    assert (moved.x, moved.y) == pytest.approx((4.5, 1.25))
    assert CONE in out.obstacles


def test_requests_labels_and_timeouts(filt):
    loop = loop_with(filt, request_timeout=1.0, label_override=True, label_hold=3.0)
    assert loop.request(0.0) is None
    loop.on_request(2, 0.0)
    assert loop.request(0.5) == 2
    assert loop.request(1.5) is None  # a dead intention node: keep the active backup
    loop.on_label(1, 2.0)
    loop.on_request(2, 2.0)
    assert loop.request(2.5) == 1  # the label overrides
    assert loop.request(5.5) is None
    loop.on_request(LEAST_INTERVENTION, 6.0)
    assert loop.request(6.1) == LEAST_INTERVENTION
    assert loop_with(filt, least_intervention=True).request(0.0) == LEAST_INTERVENTION


@pytest.mark.parametrize("call", [
    lambda lp: lp.on_request(4, 0.0), lambda lp: lp.on_label(-2, 0.0), lambda lp: lp.on_odom([0, math.nan, 0], 0.0),
    lambda lp: lp.on_desired([math.inf, 0.0], 0.0), lambda lp: lp.on_odom([0.0, 0.0], 0.0),
])
def test_bad_inputs_raise_value_error(filt, call):
    with pytest.raises(ValueError):
        call(loop_with(filt))


def test_loop_config_validation():
    with pytest.raises(ValueError, match="odom_timeout"):
        LoopConfig(odom_timeout=0.0)
    with pytest.raises(ValueError, match="flow_every"):
        LoopConfig(flow_every=0)


# ------------------------------------------------------------------ bridge
def test_bridge_clamp_sign_watchdog_estop():
    br = Bridge(BridgeConfig(v_max=1.0, w_max=1.5, timeout=0.25, angular_sign=-1.0, command_sources=["*"],
                             estop_release_sources=["*"]))
    assert br.command(0.0)[1] == NO_COMMAND
    br.on_command([3.0, -2.0], 1.0)
    u, why = br.command(1.1)
    assert why == OK and list(u) == [1.0, -1.5]
    assert list(br.drive(u)) == [1.0, 1.5]
    u, why = br.command(1.3)
    assert why == WATCHDOG and list(u) == [0.0, 0.0]
    br.on_estop(True)
    br.on_command([0.5, 0.0], 2.0)
    assert br.command(2.01)[1] == ESTOP
    assert br.command(9.0)[1] == ESTOP  # latched
    br.on_estop(False)
    assert br.command(2.02)[1] == OK
    with pytest.raises(ValueError):
        br.on_command([math.nan, 0.0], 3.0)


def test_track_speeds_formula():
    v, w, s, slip = 0.8, 1.2, 0.42, 1.3
    assert track_speeds([v, w], s, slip) == pytest.approx((v - w * slip * s / 2, v + w * slip * s / 2))
    left, right = track_speeds([v, w], s)
    assert (right - left) / s == pytest.approx(w) and (left + right) / 2 == pytest.approx(v)


def test_bridge_config_rejects_bad_sign():
    with pytest.raises(ValueError, match="angular_sign"):
        BridgeConfig(angular_sign=0.5)


# ------------------------------------------------------------------ unicycle
@pytest.mark.parametrize("u", [(0.8, 0.0), (0.5, 1.2), (-0.7, -0.9)])
def test_unicycle_step_matches_fine_euler(u):
    x0, dt = np.array([0.3, -0.2, 0.7]), 0.4
    ref = x0.copy()
    n = 40000
    for _ in range(n):
        ref = ref + dt / n * np.array([u[0] * math.cos(ref[2]), u[0] * math.sin(ref[2]), u[1]])
    np.testing.assert_allclose(unicycle_step(x0, u, dt), ref, atol=1e-4)


# ------------------------------------------------------------------ params
def test_params_obstacles_and_unknown_keys():
    obs = params.obstacles([{"x": 3.0, "y": 0.0, "radius": 0.6}, {"x": 1, "y": 2, "vx": 0.5, "vy": 0, "radius": 1}])
    assert obs == [Obstacle(3.0, 0.0, radius=0.6), Obstacle(1.0, 2.0, 0.5, 0.0, 1.0)]
    with pytest.raises(ValueError, match="static_obstacles\\[0\\]"):
        params.obstacles([{"x": 3.0}])
    with pytest.raises(ValueError, match="radius"):
        params.obstacles([{"x": 3.0, "y": 0.0, "radius": -1.0}])
    with pytest.raises(ValueError, match="rat"):
        params.dataclass_from(LoopConfig, {"rat": 50.0})
    assert params.dataclass_from(LoopConfig, {"rate": 20.0, "filter": {}}, ignore=("filter",)).rate == 20.0
    assert params.filter_config({"filter": {"v_max": 0.7}}).v_max == 0.7

"""The never-block law's step 4, the nudge (mbcbf.unblock): a long robot refused a turn in place beside an obstacle
is offered the turn with a small move forward or back -- only through a C_E-holding backup's own QP."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Supervisor, barrier
from mbcbf.config import BackoffConfig, UnblockConfig
from mbcbf.footprint import GVR_BOT
from mbcbf.obstacles import Obstacle
from mbcbf.plant import unicycle_step
from mbcbf.reasons import Unblock
from mbcbf.unblock import nudge_targets, turn_share

CORNER = [Obstacle(0.45, 0.42, radius=0.05)]  # a table leg by the GVR-Bot's front-left corner
WEDGE = [Obstacle(0.40, 0.40, radius=0.05), Obstacle(-0.40, -0.40, radius=0.05)]  # front-left and rear-right


def supervisor(nudge):
    """The nudge alone: the back-off (step 5, test_core_backoff.py) is off, so the two are not measured together."""
    return Supervisor(BackupFilter(FilterConfig(footprint=GVR_BOT, unblock=UnblockConfig(
        nudge=nudge, backoff=BackoffConfig(speed=0.0)))))


def test_nudge_targets_only_for_a_driver_turning_in_place():
    on = UnblockConfig(nudge=0.3)
    assert [list(t) for t in nudge_targets([0.0, 1.5], on)] == [[0.3, 1.5], [-0.3, 1.5]]
    assert [list(t) for t in nudge_targets([0.1, -0.8], on)] == [[0.3, -0.8], [-0.3, -0.8]]
    assert nudge_targets([0.0, 1.5], UnblockConfig()) == []  # off by default
    assert nudge_targets([0.5, 1.5], on) == []  # the driver moves: steps 2-3 are the law's
    assert nudge_targets([0.0, 0.2], on) == []  # no turn asked for
    assert nudge_targets([0.0, 0.0], UnblockConfig(nudge=0.3, w_min=0.0)) == []  # nothing to keep a share of


def test_turn_share():
    assert turn_share([0.0, 1.5], 1.5) == pytest.approx(1.0)
    assert turn_share([0.3, 0.75], 1.5) == pytest.approx(0.5)
    assert turn_share([0.0, 0.0], -1.0) == pytest.approx(0.0)
    assert turn_share([0.0, 1.0], -1.0) == pytest.approx(-1.0)  # the other way round


def test_a_refused_turn_in_place_is_nudged_through_a_backup_whose_ce_holds():
    x = np.array([0.0, 0.0, 0.0])
    off = supervisor(0.0).step(x, [0.0, 1.5], CORNER, 0, t=0.0)
    assert off.u[1] < 0.4 and off.unblocked is Unblock.NONE  # the corner refuses the turn (h = 0.1 m)
    on = supervisor(0.3).step(x, [0.0, 1.5], CORNER, 0, t=0.0)
    assert on.unblocked is Unblock.NUDGE
    assert on.u[0] < 0.0  # backward: away from the corner it would swing into
    assert on.u[1] >= off.u[1] + 0.2 * 1.5  # margin more of the driver's turn
    assert abs(on.u[0]) <= 0.3 + 0.05 and abs(on.u[1]) <= 1.5 + 1e-9
    used = next(d for d in on.backups if d.index == on.backup)
    assert used.in_ce  # the step is a QP solution of a backup whose C_E holds x: as safe as any switch
    assert np.all(used.G @ on.u >= used.b - 1e-6)  # and it meets that backup's BCBF rows G u >= b


def _quarter_turn(nudge):
    """(time [s] to turn 90 deg, min h, distance moved) of 6 s of a driver holding a full turn in place."""
    sup, x, t90, min_h = supervisor(nudge), np.array([0.0, 0.0, 0.0]), math.inf, math.inf
    for k in range(300):
        res = sup.step(x, [0.0, 1.5], CORNER, None, t=0.02 * k)
        x = unicycle_step(x, res.u, 0.02)
        min_h = min(min_h, barrier(x, CORNER, footprint=GVR_BOT))
        if t90 == math.inf and x[2] > math.pi / 2:
            t90 = 0.02 * (k + 1)
    return t90, min_h, math.hypot(x[0], x[1])


def test_closed_loop_the_nudge_turns_the_robot_sooner_and_h_stays_nonnegative():
    slow, fast = _quarter_turn(0.0), _quarter_turn(0.3)
    print(f"quarter turn beside the corner: {slow[0]:.2f} s without the nudge, {fast[0]:.2f} s with 0.3 m/s "
          f"(moved {fast[2]:.2f} m); min h {slow[1]:.3f} / {fast[1]:.3f} m")
    assert slow[1] >= -1e-3 and fast[1] >= -1e-3
    assert fast[0] <= 0.6 * slow[0]  # measured 1.18 s vs 2.70 s
    assert fast[2] < 0.5  # a nudge, not a drive


def test_no_nudge_where_neither_way_helps():
    x = np.array([0.0, 0.0, 0.0])
    off = supervisor(0.0).step(x, [0.0, 1.5], WEDGE, 0, t=0.0)
    on = supervisor(0.3).step(x, [0.0, 1.5], WEDGE, 0, t=0.0)
    assert on.unblocked is Unblock.NONE
    np.testing.assert_allclose(on.u, off.u, atol=1e-9)


def test_assist_min_speed_leaves_a_driver_turning_in_place_to_the_filter():
    from mbcbf.config import AssistConfig
    from mbcbf.unblock import NeverBlock

    filt = BackupFilter(FilterConfig(footprint=GVR_BOT))
    obs = [Obstacle(1.0, 0.0, radius=0.05)]  # straight ahead: a creeping driver heads into it
    x = np.array([0.0, 0.0, 0.0])
    res = filt.filter(x, [0.05, 1.5], obs, 0)
    assert NeverBlock(filt).assist(x, res, obs) is not None  # default 0: the assist acts at any speed
    slow = NeverBlock(filt, UnblockConfig(assist=AssistConfig(min_speed=0.1)))
    assert slow.assist(x, res, obs) is None  # 0.05 m/s < 0.1: turning in place, left to the filter (and the nudge)
    res = filt.filter(x, [0.4, 1.5], obs, 0)
    assert slow.assist(x, res, obs) is not None  # a driver who moves is still steered round

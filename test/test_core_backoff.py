"""The never-block law's turn-aware switch and its back-off (mbcbf.unblock, steps 2 and 5): a long robot beside
furniture whose driver asks to turn.  Every input is still a C_E-holding backup's own QP solution."""
import math

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Supervisor, barrier
from mbcbf.config import AssistConfig, BackoffConfig, UnblockConfig
from mbcbf.footprint import GVR_BOT
from mbcbf.obstacles import Obstacle
from mbcbf.plant import unicycle_step
from mbcbf.reasons import Unblock

BUILDING = dict(footprint=GVR_BOT, backups=("turn_away", "straight_away", "turn_toward_reverse", "stop", "sidestep"),
                terminal="stop")  # the building profile (docs/buildings.md)
CORNER = [Obstacle(0.45, 0.42, radius=0.05)]  # a table leg by the GVR-Bot's front-left corner
WEDGE = [Obstacle(0.40, 0.40, radius=0.05), Obstacle(-0.40, -0.40, radius=0.05)]  # front-left and rear-right


def _met(res):
    used = next(d for d in res.backups if d.index == res.backup)
    return used.in_ce and bool(np.all(used.G @ res.u >= used.b - 1e-6 * (1.0 + np.abs(used.b))))


def test_the_switch_counts_the_turn():
    """Lab scenario 26 at t = 10 s: the robot's left side against a stool (h 0.3 mm), the driver asking forward and
    right.  k_b1 in use holds the robot still and no backup moves it: by position alone nothing makes progress. The
    stop's QP allows the full right turn, so with the heading counted the law switches to it."""
    stool = [Obstacle(1.8, 0.7273, radius=0.2792)]
    x = np.array([2.032, 0.197, 0.616])
    assert 0.0 < barrier(x, stool, footprint=GVR_BOT) < 1e-3
    out = {}
    for turns in (False, True):
        sup = Supervisor(BackupFilter(FilterConfig(**BUILDING, unblock=UnblockConfig(switch_turns=turns))), initial=1)
        out[turns] = sup.step(x, [0.59, -1.5], stool, 1, t=0.0)
    assert np.allclose(out[False].u, 0.0, atol=0.01) and out[False].unblocked is Unblock.NONE
    assert out[True].unblocked is Unblock.SWITCH and out[True].u[1] < -1.4 and _met(out[True])


def _turn_in_place(obstacles, backoff, v_des=0.0, steps=300):
    """(time to turn 90 deg [s], min h, distance moved, back-off steps, the inputs) of 6 s of a driver holding
    (v_des, 1.5) beside ``obstacles``."""
    config = FilterConfig(footprint=GVR_BOT, unblock=UnblockConfig(backoff=BackoffConfig(speed=backoff)))
    sup, x = Supervisor(BackupFilter(config)), np.zeros(3)
    t90, min_h, n_back, results = math.inf, math.inf, 0, []
    for k in range(steps):
        res = sup.step(x, [v_des, 1.5], obstacles, None, t=0.02 * k)
        results.append(res)
        n_back += res.unblocked is Unblock.BACKOFF
        x = unicycle_step(x, res.u, 0.02)
        min_h = min(min_h, barrier(x, obstacles, footprint=GVR_BOT))
        if t90 == math.inf and x[2] > math.pi / 2:
            t90 = 0.02 * (k + 1)
    return t90, min_h, math.hypot(x[0], x[1]), n_back, results


def test_closed_loop_backing_off_frees_a_refused_turn_and_h_stays_nonnegative():
    slow, fast = _turn_in_place(CORNER, 0.0), _turn_in_place(CORNER, 0.3)
    print(f"quarter turn beside the corner: {slow[0]:.2f} s without the back-off, {fast[0]:.2f} s with it "
          f"({fast[3]} back-off steps, moved {fast[2]:.2f} m); min h {slow[1]:.4f} / {fast[1]:.4f} m")
    assert slow[3] == 0 and fast[3] > 0
    assert slow[1] >= -1e-4 and fast[1] >= -1e-4
    assert fast[0] <= 0.8 * slow[0]  # measured 1.94 s vs 2.70 s
    backoffs = [r for r in fast[4] if r.unblocked is Unblock.BACKOFF]
    assert all(r.u[0] < 0.0 for r in backoffs)  # backward: away from the leg by the front corner
    # (the QP may reverse faster than the 0.3 m/s asked where a row demands it: it drives a constraint's target)
    assert all(_met(r) for r in backoffs)  # a C_E-holding backup's QP solution, its BCBF rows met


def test_no_back_off_where_neither_way_moves_nor_for_a_creeping_driver_nor_in_the_open():
    wedged = _turn_in_place(WEDGE, 0.3)
    assert wedged[3] == 0 and wedged[1] >= -1e-4  # front-left and rear-right: a straight move hits one of them
    creeping = _turn_in_place(CORNER, 0.3, v_des=0.2)  # |v_des| >= backoff.v_des_max: not backed off against it
    assert creeping[3] == 0
    free = _turn_in_place([Obstacle(3.0, 0.0, radius=0.1)], 0.3)  # the turn is allowed: nothing to back off from
    assert free[3] == 0 and free[0] < 1.1


BLOB = [Obstacle(3.6071, -0.8321, radius=0.3048), Obstacle(4.0482, -0.5472, radius=0.3)]  # lab 9's two stools


def _creep(creep_max, steps=400):
    """8 s of a driver creeping at 0.15 m/s at full right lock (lab 9 of seed 0 from t = 9.8 s: YAML, the building
    profile) with the front-right corner at the stools; the assist off, so only the back-off can free it.  (final
    pose, min h, back-off steps, the back-off results, the first time the heading is below -1 rad)."""
    ub = UnblockConfig(switch_turns=True, backoff=BackoffConfig(speed=0.3, creep_max=creep_max),
                       assist=AssistConfig(gain=0.0))
    sup, x = Supervisor(BackupFilter(FilterConfig(**BUILDING, unblock=ub))), np.array([3.27, -0.18, 0.07])
    min_h, backs, turned = math.inf, [], math.inf
    for k in range(steps):
        res = sup.step(x, [0.15, -1.5], BLOB, None, t=0.02 * k)
        if res.unblocked is Unblock.BACKOFF:
            backs.append(res)
        x = unicycle_step(x, res.u, 0.02)
        min_h = min(min_h, barrier(x, BLOB, footprint=GVR_BOT))
        if turned == math.inf and x[2] < -1.0:
            turned = 0.02 * (k + 1)
    return x, min_h, backs, turned


def test_a_refused_creep_at_full_lock_is_backed_off_with_creep_max():
    """Both the creep and the turn refused (the robot's nose at a stool's edge, h ~ 0): with ``creep_max`` the
    driver is backed off like one turning in place, and the turn then goes through; without, the robot stands."""
    stuck, freed = _creep(0.0), _creep(0.3)
    print(f"creep at full lock: off -> pose {stuck[0].round(2)}; creep_max 0.3 -> {len(freed[2])} back-off steps, "
          f"heading below -1 rad after {freed[3]:.2f} s; min h {stuck[1]:.4f} / {freed[1]:.4f}")
    assert stuck[2] == [] and stuck[3] == math.inf and abs(stuck[0][2] - 0.07) < 0.3  # stands: never turns
    assert stuck[1] >= -1e-4 and freed[1] >= -1e-4
    assert freed[2] and freed[3] < 5.0  # measured: 2 back-offs, the turn through after ~3.6 s
    assert all(r.u[0] < 0.0 for r in freed[2])  # backward: away from the stools ahead
    assert all(_met(r) for r in freed[2])


def test_a_creep_that_moves_is_not_backed_off_even_with_creep_max():
    """creep_max backs off only a refused creep: beside the table leg the 0.2 m/s creep goes on (the robot drives
    round the leg), so nothing changes (lab 23's driver, backed off against their push, stood 10 s)."""
    config = FilterConfig(footprint=GVR_BOT, unblock=UnblockConfig(backoff=BackoffConfig(speed=0.3, creep_max=0.3)))
    sup, x = Supervisor(BackupFilter(config)), np.zeros(3)
    for k in range(300):
        res = sup.step(x, [0.2, 1.5], CORNER, None, t=0.02 * k)
        assert res.unblocked is not Unblock.BACKOFF
        x = unicycle_step(x, res.u, 0.02)
    assert x[2] > 1.5


@pytest.mark.parametrize("field, value", [("speed", -0.1), ("after", 0.0), ("time", 0.0), ("v_des_max", -1.0),
                                          ("creep_max", -0.1)])
def test_bad_backoff_values_are_refused_by_name(field, value):
    with pytest.raises(ValueError, match=field):
        BackoffConfig(**{field: value})
    with pytest.raises(TypeError, match="switch_turns"):
        UnblockConfig(switch_turns="yes")

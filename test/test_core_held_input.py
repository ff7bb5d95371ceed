"""Fallback rule 3, ``backup_input``: x in some C_E, no QP solved -> a backup's own input k_b(x), checked held for
``hold_check`` seconds (the safe command's period; mbcbf.filter.BackupFilter._held_input, docs/filter.md)."""

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.obstacles import as_packed, h_each
from mbcbf.plant import unicycle_step
from mbcbf.reasons import Fallback
from mbcbf.sim.config import SIM_YAML, load_buildings, load_sim_yaml
from mbcbf.sim.episode import run_episode
from mbcbf.sim.families import family_episode
from mbcbf.sim.settings import filter_config_of

STRAIGHT_AWAY, STOP = 1, 3  # config/default.yaml's backups: k_b1 drives away from the nearest obstacle at v_max
X = np.array([0.0, 0.0, 0.0])
BEHIND = Obstacle(-0.61, 0.0, radius=0.6)  # h = 0.010: the nearest, so k_b1 drives forward at 1 m/s


def _held_min_h(filt, obs, u, dt):
    """The reference: min h_j over a fine grid of the held arc (the check looks at its middle and end only)."""
    ts = np.linspace(0.0, dt, 41)
    states = np.array([unicycle_step(X, u, t) for t in ts])
    return float(h_each(states, ts, as_packed(obs), filt._params).min())


def _choice(filt, obstacles, holders):
    obs = as_packed(obstacles)
    i, u = filt._held_input(X, obs, holders)
    return i, u, obs


def test_a_held_full_speed_step_into_a_margin_gives_way_to_stop():
    filt = BackupFilter()
    ahead = Obstacle(0.615, 0.0, radius=0.6)  # h = 0.015 ahead: 20 ms at 1 m/s ends 5 mm inside its margin
    i, u, obs = _choice(filt, [BEHIND, ahead], [STRAIGHT_AWAY, STOP])
    assert i == STOP and np.all(u == 0.0)
    raw = filt._backup_input(X, obs, STRAIGHT_AWAY)
    assert raw[0] == pytest.approx(1.0, abs=1e-6)  # the evasive input it passed over: full speed ahead
    assert _held_min_h(filt, [BEHIND, ahead], raw, 0.02) < -0.004  # ... which does enter the margin
    assert _held_min_h(filt, [BEHIND, ahead], u, 0.02) > 0.009  # stop keeps h
    # without the check the rule takes its first candidate, as before hold_check
    off = BackupFilter(FilterConfig(hold_check=0.0))
    assert off._held_input(X, obs, [STRAIGHT_AWAY, STOP])[0] == STRAIGHT_AWAY


def test_an_evasive_input_that_stays_clear_when_held_is_kept():
    filt = BackupFilter()
    ahead = Obstacle(0.66, 0.0, radius=0.6)  # h = 0.06: 2 cm forward stays 4 cm clear
    i, u, obs = _choice(filt, [BEHIND, ahead], [STRAIGHT_AWAY, STOP])
    assert i == STRAIGHT_AWAY and u[0] > 0.99
    assert _held_min_h(filt, [BEHIND, ahead], u, 0.02) > 0.009  # no lower than BEHIND's h at the start


def test_with_none_clear_the_highest_held_end_is_taken():
    filt = BackupFilter()
    # a person 1 cm away walks at the robot at 2 m/s: every held input ends inside their margin
    person = Obstacle(0.61, 0.0, vx=-2.0, vy=0.0, radius=0.6)
    i, u, obs = _choice(filt, [BEHIND, person], [STRAIGHT_AWAY, STOP])
    ends = {}
    for k in (STRAIGHT_AWAY, STOP):
        uk = filt._backup_input(X, obs, k)
        ts = np.array([0.01, 0.02])
        ends[k] = float(h_each(np.array([unicycle_step(X, uk, t) for t in ts]), ts, obs, filt._params).min())
    assert max(ends.values()) < 0.0  # the case has no clear candidate
    assert i == max(ends, key=ends.get)
    # worked out by hand: in 20 ms the person closes 4 cm; standing leaves h = 0.01 - 0.04, driving at them 1 m/s
    # (k_b1 away from BEHIND) 2 cm more
    assert i == STOP and ends[STOP] == pytest.approx(-0.03, abs=1e-6)
    assert ends[STRAIGHT_AWAY] == pytest.approx(-0.05, abs=1e-3)


def test_a_held_input_that_reverses_gives_way_to_stop_with_hold_reversal():
    """Wedged between two obstacles: k_b1 (straight away from the nearest) drives forward, away from BEHIND, at full
    speed; 2 cm on the one ahead is the nearer and k_b1 drives backward.  Held, it shakes the robot +-1 m/s every step
    (lab 20 of seed 0, the building profile); with ``hold_reversal`` the stop is taken instead."""
    ahead = Obstacle(0.625, 0.0, radius=0.6)  # h = 0.025: 20 ms forward leaves 5 mm, nearer than BEHIND's 3 cm
    plain = BackupFilter()
    i, u, obs = _choice(plain, [BEHIND, ahead], [STRAIGHT_AWAY, STOP])
    assert i == STRAIGHT_AWAY and u[0] == pytest.approx(1.0, abs=1e-6)  # clear when held: the check alone keeps it
    end = unicycle_step(X, u, 0.02)
    assert plain._backup_input(end, obs, STRAIGHT_AWAY, 0.02)[0] == pytest.approx(-1.0, abs=1e-6)  # ... and it reverses
    rev = BackupFilter(FilterConfig(hold_reversal=True))
    i, u, _ = _choice(rev, [BEHIND, ahead], [STRAIGHT_AWAY, STOP])
    assert i == STOP and np.all(u == 0.0)
    # not wedged (the one ahead 6 cm off): k_b1 still drives forward after the hold, and is kept
    i, u, _ = _choice(rev, [BEHIND, Obstacle(0.66, 0.0, radius=0.6)], [STRAIGHT_AWAY, STOP])
    assert i == STRAIGHT_AWAY and u[0] > 0.99
    # k_b1 the only holder (stop's C_E does not hold x): u = 0 under k_b1 -- its flow slides along the switching
    # surface, standing -- when u = 0 held stays clear, else k_b1's input as without the check
    i, u, _ = _choice(rev, [BEHIND, ahead], [STRAIGHT_AWAY])
    assert i == STRAIGHT_AWAY and np.all(u == 0.0)
    person = Obstacle(0.625, 0.0, vx=-2.0, vy=0.0, radius=0.6)  # ahead, walking at the robot: standing is not clear
    i, u, _ = _choice(rev, [BEHIND, person], [STRAIGHT_AWAY])
    assert i == STRAIGHT_AWAY and u[0] == pytest.approx(1.0, abs=1e-6)
    assert _held_min_h(rev, [BEHIND, person], np.zeros(2), 0.02) < 0.0
    # (there k_b1's own held step is not clear either: the highest held end.)  The branch proper: a walker 2 cm
    # behind closing at 1.5 m/s, the disc ahead 2.5 cm off -- k_b1's forward step stays clear (5 mm) and reverses,
    # standing does not stay clear (-1 cm): the reversing input is kept
    walker = Obstacle(-0.62, 0.0, vx=1.5, vy=0.0, radius=0.6)
    i, u, _ = _choice(rev, [walker, ahead], [STRAIGHT_AWAY])
    assert i == STRAIGHT_AWAY and u[0] == pytest.approx(1.0, abs=1e-6)
    assert _held_min_h(rev, [walker, ahead], u, 0.02) == pytest.approx(0.005, abs=1e-6)
    assert _held_min_h(rev, [walker, ahead], np.zeros(2), 0.02) == pytest.approx(-0.01, abs=1e-6)
    with pytest.raises(TypeError, match="hold_reversal"):
        FilterConfig(hold_reversal=1)


def test_hold_check_is_validated():
    with pytest.raises(ValueError, match="hold_check"):
        FilterConfig(hold_check=-0.01)
    with pytest.raises(ValueError, match="hold_check"):
        FilterConfig(hold_check=float("nan"))


def test_lab_11_no_longer_ends_inside_a_margin():
    """The building family's episode that held k_b1's full-speed input for one step into a crate's margin (issue
    18, session 14: min h -0.0006 m), run closed loop as `mbcbf eval --families lab --seed 0` ran it.  Since the QP
    polish takes distinct rows (session 21) every step's QP solves here, so fallback 3 -- and hold_check, which the
    crafted states above hold -- is no longer reached: the episode is kept as a closed-loop check of h >= 0."""
    overlay = "config/scene_building.yaml"
    sim, drv, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("lab/11", 0, 13.0, load_buildings(SIM_YAML, overlay))
    cfg = filter_config_of(None, overlay)
    ep = run_episode(scenario, selector="least-intervention", seed=seed, filter_config=cfg, sim=sim,
                     driver_params=drv)
    assert ep.h.min() >= 0.0
    assert np.all(ep.fallback == Fallback.NONE.value)  # every step filtered by a solved QP


def _reversals(u) -> int:
    """Steps whose speed command reverses the last one's by at least the full speed (a shake)."""
    v = u[:, 0]
    return int(np.sum((v[1:] * v[:-1] < 0.0) & (np.abs(v[1:] - v[:-1]) >= 1.0)))


def test_lab_20_no_longer_shakes_in_its_wedge():
    """Lab 20 of seed 0 (the building profile, run as `mbcbf eval --families lab --seed 0` runs it, cut at 14 s):
    from t = 12.5 s the robot was wedged, no QP solved, and k_b1's own input flipped between +1 and -1 m/s; with
    ``hold_reversal`` (on in the building profile) rule 3 took the stop there.  Since the QP polish takes distinct
    rows (session 21) the QPs there solve -- they were reported unsolved with u = 0 meeting every row -- so the
    episode reaches no fallback at all; the rule is held at crafted states above, and this stays a closed-loop check:
    no shake, h >= 0."""
    overlay = "config/scene_building.yaml"
    sim, drv, _, _ = load_sim_yaml(SIM_YAML)
    scenario, seed = family_episode("lab/20", 0, 14.0, load_buildings(SIM_YAML, overlay))
    cfg = filter_config_of(None, overlay)
    assert cfg.hold_reversal
    ep = run_episode(scenario, selector="least-intervention", seed=seed, filter_config=cfg, sim=sim,
                     driver_params=drv)
    assert ep.h.min() >= 0.0 and _reversals(ep.u) == 0
    assert np.all(ep.fallback == Fallback.NONE.value)

"""Closed loop in the corridor family (issue 18): k_b4 stepping aside *ahead* lets the driver past a person walking
at the robot; stepping aside *away* (backward) kept the robot in the person's lane, reversing ahead of them.

Corridor scenario 27 (seed 0, the building families' 5 cm margins, config/sim.yaml's plant and drivers): a
go-to-goal driver heads down the middle of the corridor while a person walks toward the robot at 0.69 m/s. The
filter is the building profile (the GVR-Bot footprint, the five backups, ``terminal: stop``), least intervention."""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig
from mbcbf.footprint import GVR_BOT
from mbcbf.sim.config import BuildingConfig, load_sim_yaml
from mbcbf.sim.episode import run_episode
from mbcbf.sim.families import family_scenarios

BACKUPS = ["turn_away", "straight_away", "turn_toward_reverse", "stop", "sidestep"]


def _episode(direction):
    sim, drivers, _, _ = load_sim_yaml()
    scenario = family_scenarios("corridor", 28, 0, 25.0, BuildingConfig(margin=0.05))[27]
    config = FilterConfig(backups=BACKUPS, footprint=GVR_BOT, terminal="stop", sidestep={"direction": direction})
    return run_episode(scenario, selector="least-intervention", seed=27, filt=BackupFilter(config), sim=sim,
                       driver_params=drivers)


def _reversing_against_the_driver(ep):
    """Seconds the robot reverses (v < -0.2 m/s) while the driver asks to go forward (v_des > 0.3 m/s)."""
    return float(np.sum((ep.u[:, 0] < -0.2) & (ep.u_des[:, 0] > 0.3))) * float(ep.t[1] - ep.t[0])


@pytest.fixture(scope="module")
def episodes():
    return {d: _episode(d) for d in ("ahead", "away")}


def test_stepping_aside_ahead_gets_the_driver_past_the_person_safely(episodes):
    ep = episodes["ahead"]
    assert ep.reached_goal
    assert ep.min_h >= 0.0  # true h: the robot's body, the walls and the walking person
    assert _reversing_against_the_driver(ep) < 1.0


def test_stepping_aside_away_reverses_ahead_of_the_person_for_seconds(episodes):
    """The reference the default is measured against: safe too, but the driver loses the run."""
    ep = episodes["away"]
    assert ep.min_h >= 0.0
    assert not ep.reached_goal
    assert _reversing_against_the_driver(ep) > 5.0

"""unblock.assist.min_progress (mbcbf.unblock.NeverBlock.assist; 0.1 in the building profile, off by default): the
assist is taken only if its input makes more than that share of the progress toward its own target.

test/data/assist_standstill.json is YAML lab 13 of seed 0 (the building profile with min_progress 0) at t = 12 s: the
robot, pressed against a bench, heads between two obstacles; the driver creeps on at full right lock; the assist's
target turns left round the nearest one, a turn the rows refuse, so its best input stands still (1 mm/s) -- and
because the assist, once on, goes first on every step, the robot stood there for 18 s (blocked 73 %), while k_b1's own
QP input drove on at 0.23 m/s turning right."""
import dataclasses
import json
import os

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.reasons import Unblock
from mbcbf.unblock import NeverBlock

with open(os.path.join(os.path.dirname(__file__), "data", "assist_standstill.json")) as f:
    SCENE = json.load(f)
X, U_DES, OBS = (np.array(SCENE[k], dtype=float) for k in ("state", "u_des", "obstacles"))


@pytest.fixture(scope="module")
def profile():
    return FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))


def _with(config, floor):
    assist = dataclasses.replace(config.unblock.assist, min_progress=floor)
    return dataclasses.replace(config, unblock=dataclasses.replace(config.unblock, assist=assist))


def test_without_the_floor_the_assist_stands_the_robot_still(profile):
    filt = BackupFilter(_with(profile, 0.0))
    res = filt.least_intervention(X, U_DES, OBS)
    assert res.feasible and res.u[0] > 0.2  # the filter's own step drives on
    law = NeverBlock(filt)
    alt = law.assist(X, res, OBS, side=-1)
    assert alt is not None and alt.unblocked is Unblock.ASSIST
    assert np.hypot(*alt.u) < 0.005  # stands still
    assert law.progress_share(X, alt.u, law.assist_command(X, U_DES, OBS, side=-1), heading=True) < 0.01


def test_the_floor_refuses_it_and_the_law_keeps_the_filters_step(profile):
    assert profile.unblock.assist.min_progress == 0.1
    filt = BackupFilter(profile)
    res = filt.least_intervention(X, U_DES, OBS)
    law = NeverBlock(filt)
    assert law.assist(X, res, OBS, side=-1) is None
    out = law.step(X, res, OBS, res.backup, 0.0)
    assert np.hypot(*out.u) > 0.2  # the robot moves on


def test_the_floor_is_off_by_default_and_checked():
    assert FilterConfig().unblock.assist.min_progress == 0.0
    with pytest.raises(ValueError, match="min_progress"):
        FilterConfig.from_dict({"unblock": {"assist": {"min_progress": -0.1}}})

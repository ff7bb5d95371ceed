"""Fallback 5 (``best_flow``) when x lies inside an obstacle, with ``best_flow_terminal``: the flows against the
obstacles x is outside of alone are ranked by their terminal set against every obstacle, the one containing x
included (mbcbf.filter.BackupFilter._best_flow; docs/filter.md, "Fallbacks").

The scene is the sensed lab 16 of the building families at t = 10.5 s: a crate (its four edges, seen by the laser,
5 cm margins) and the camera's disc round it (radius 0.47 m: a square crate's circumscribed circle plus the margin),
whose bulge holds the robot 7 mm inside although it is 6 cm from the crate's edges.  Ranked by the terminal set
against the obstacles outside alone, standing still "ended outside everything": the robot stood inside the disc for
the 15 s left of the run, the driver pushing (blocked 61 %)."""
import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.obstacles import Segment, as_packed
from mbcbf.plant import unicycle_step

STOP = 3
X = np.array([5.24, 0.214, -0.023])
CRATE = [(5.37, -0.174, 5.163, -0.594), (5.79, -0.38, 5.37, -0.174), (5.584, -0.801, 5.79, -0.38),
         (5.163, -0.594, 5.584, -0.801)]
DISC = Obstacle(5.554, -0.557, radius=0.472)
OBS = as_packed([DISC] + [Segment(*s, margin=0.05) for s in CRATE])


@pytest.fixture(scope="module")
def shipped():
    return FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))


def _best(config):
    filt = BackupFilter(config)
    inside = filt._inside(X, OBS)
    return filt, inside, filt._best_flow(X, OBS, filt._diagnose_all(X, OBS), inside)


def test_the_scene_holds_the_robot_inside_the_disc_alone(shipped):
    filt = BackupFilter(shipped)
    assert filt._inside(X, OBS).tolist() == [True, False, False, False, False]
    d = filt.diagnose(X, OBS[:1].copy(), STOP)
    assert -0.01 < d.h_x < 0.0  # 7 mm inside the disc
    assert 0.05 < filt.diagnose(X, OBS[1:].copy(), STOP).h_x < 0.07  # 6 cm from the crate's edges
    assert not any(d.in_ce for d in filt._diagnose_all(X, OBS))


def test_fallback_5_leaves_the_disc_rather_than_standing_in_it(shipped):
    filt, _, (i, u) = _best(shipped)
    assert i != STOP and np.hypot(*u) > 0.1
    # u takes the robot out of the disc, and not into the crate: held for 0.5 s, h against the disc rises to >= 0
    # and the crate's edges stay clear
    x = X.copy()
    for _ in range(25):
        x = unicycle_step(x, u, 0.02)
    assert filt.diagnose(x, OBS[:1].copy(), STOP).h_x > 0.0
    assert filt.diagnose(x, OBS[1:].copy(), STOP).h_x > 0.0


def test_standing_wins_where_the_terminal_set_ignores_what_contains_x(shipped):
    """The earlier ranking (h_b of the extra flows against the obstacles outside alone), rebuilt here: stop's flow
    against them ends "outside everything", the robot standing where it is, so stop won."""
    filt = BackupFilter(shipped)
    inside = filt._inside(X, OBS)
    outside = OBS[~inside]
    phi = filt._flow(X, outside, STOP)[1]
    assert filt._terminal_h(STOP, phi[-1], outside) > 0.05  # the crate alone: 6 cm
    assert filt._terminal_h(STOP, phi[-1], OBS) < 0.0  # the disc counted: 7 mm inside


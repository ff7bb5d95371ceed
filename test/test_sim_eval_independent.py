"""Each ``mbcbf eval`` episode gets its own filter: an episode's outcome does not depend on which episodes ran before
it in the same process.  (A filter shared across the eval warm-starts its OSQP workspaces from the previous
episode's last solve: the lab family gave 83 % of goals alone and 80 % after the doorway families, same code.)"""
import math

from mbcbf import FilterConfig
from mbcbf.footprint import GVR_BOT
from mbcbf.sim.config import BuildingConfig
from mbcbf.sim.evaluation import run_eval

KEYS = ("reached_goal", "time_to_goal", "min_h", "mean_intervention", "switches", "blocked_share", "steps")
PROFILE = FilterConfig(footprint=GVR_BOT, backups=["turn_away", "straight_away", "turn_toward_reverse", "stop",
                                                   "sidestep"], terminal="stop")


def _rows(families):
    rows = run_eval(2, ["least-intervention"], duration=6.0, filter_config=PROFILE, progress=False,
                    families=families, buildings=BuildingConfig(margin=0.05))
    return {(r["family"], r["index"]): r for r in rows}


def _same(a, b):
    return all(a[k] == b[k] or (isinstance(a[k], float) and isinstance(b[k], float) and math.isnan(a[k])
                                and math.isnan(b[k])) for k in KEYS)


def test_a_familys_episodes_do_not_depend_on_what_ran_before():
    alone = _rows(["room"])
    after = _rows(["lab", "doorway", "room"])
    for key, row in alone.items():
        assert _same(row, after[key]), (key, {k: (row[k], after[key][k]) for k in KEYS})

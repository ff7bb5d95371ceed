"""``filter.best_flow_dwell``: for that long after a step of fallback 5 (best_flow) began a run of them, the supervisor
takes fallback 5 where the step would take rule 4 (recover): mbcbf.supervisor, mbcbf.filter.BackupFilter.flow_fallback;
docs/filter.md, "Fallbacks".  The scene is test_core_best_flow_aside's: a robot cornered in a person's lane, in no
C_E, where the real step takes rule 4."""
import dataclasses

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle
from mbcbf.config import DEFAULT_FILTER_CONFIG, repo_path
from mbcbf.obstacles import Segment, as_packed
from mbcbf.reasons import Fallback
from mbcbf.supervisor import Supervisor

W = 0.6834501359689432
SCENE = [Segment(11.0, W, -4.0, W, margin=0.05), Segment(-4.0, W, -4.0, -W, margin=0.05),
         Segment(-4.0, -W, 11.0, -W, margin=0.05), Obstacle(4.79, 0.32, vx=-0.45, radius=0.35)]
X = np.array([1.74, 0.10, 0.05])
GO = np.array([0.8, 0.0])


@pytest.fixture(scope="module")
def shipped():
    return FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG, overlay=repo_path("config", "scene_building.yaml"))


class _Scripted(BackupFilter):
    """The real filter's step at X, reported with the next fallback of ``script`` (to drive the supervisor's timing)."""

    script = ()

    def filter(self, state, u_des, obstacles, backup, prefer=None):
        res = super().filter(state, u_des, obstacles, backup, prefer=prefer)
        reason = self.script[self.calls]
        self.calls += 1
        return self.rebuild(res, fallback=reason, qp_status=reason.value or "solved")


def _run(config, script):
    filt = _Scripted(config)
    filt.script, filt.calls = script, 0
    sup = Supervisor(filt, unblock=False)
    return [sup.step(X, GO, SCENE, request=1, t=0.02 * k).fallback for k in range(len(script))]


def test_the_real_step_there_is_rule_4(shipped):
    res = BackupFilter(shipped).filter(X, GO, SCENE, 1)
    assert res.fallback is Fallback.RECOVER and not any(d.in_ce for d in res.backups)


def test_flow_fallback_is_fallback_5_of_that_step(shipped):
    filt = BackupFilter(shipped)
    res = filt.filter(X, GO, SCENE, 1)
    flow = filt.flow_fallback(X, GO, SCENE, res)
    obs = as_packed(SCENE)
    i, u = filt._best_flow(X, obs, res.backups, filt._inside(X, obs))
    assert flow.fallback is Fallback.BEST_FLOW and flow.backup == i and not flow.feasible
    np.testing.assert_array_equal(flow.u, u)
    assert flow.h == res.h and flow.backups is res.backups and flow.requested == res.requested
    assert not np.allclose(flow.u, res.u)  # rule 4's recovered QP input is another one


def test_rule_4_is_replaced_only_within_the_dwell_after_a_run_of_fallback_5_began(shipped):
    B, R, Q = Fallback.BEST_FLOW, Fallback.RECOVER, Fallback.NONE
    script = (B, R, R, R, R, R, R, Q, R, B, R)
    got = _run(dataclasses.replace(shipped, best_flow_dwell=0.1), script)
    # t = 0 starts the dwell until 0.1 s: the rule-4 steps at 0.02-0.08 s take fallback 5; at 0.10 s it has ended
    assert got == [B, B, B, B, B, R, R, Q, R, B, B]
    assert _run(dataclasses.replace(shipped, best_flow_dwell=0.0), script) == list(script)


def test_the_dwell_is_configured(shipped):
    assert FilterConfig().best_flow_dwell == 0.0
    assert FilterConfig.from_yaml(DEFAULT_FILTER_CONFIG).best_flow_dwell == 0.0
    assert shipped.best_flow_dwell == 0.3
    for bad, err in ((-0.1, ValueError), (float("nan"), ValueError), ("0.3", TypeError)):
        with pytest.raises(err, match="best_flow_dwell"):
            FilterConfig(best_flow_dwell=bad)

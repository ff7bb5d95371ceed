"""The filter's outputs on stored states, held to those of the filter before issue 18's speed work (u, h, the backup
used, the fallback and never-block reasons, the QP status, the active rows, C_E membership of every backup), so that
a faster step computes the same thing.

test/data/filter_steps.json holds, for each scene, states along a closed loop (the bench's scripted drivers: the
open field's two discs, the building's 40 wall segments and 5 people, mbcbf.bench) and the outputs of
``BackupFilter.filter`` (with and without ``prefer``), ``least_intervention`` and ``Supervisor.step`` on them, each
mode on a fresh filter, in order (OSQP warm-starts from the previous solve).  It was written by the code at ea9c168
(main before the speed work; docs/walls-and-footprint.md, "Speed"), the building-profile scene again for
``filter.pass_by`` (2026-12-24; the other three scenes were identical), back (3af9ac4's values) when the profile
turned it off again, again for best_flow's reversal rule (``hold_reversal``, on in the profile), and again for
best_flow's terminal ranking, k_b4 "away" candidate and dwell (``best_flow_terminal``, ``best_flow_away``,
``best_flow_dwell``), and again for the QP polish taking distinct rows (a standing flow repeats its rows) with
``unblock.assist.min_progress`` in the profile (2026-12-25), and again for ``unblock.assist.through_gap`` in the
profile (session 23); regenerate it
only for a change that is meant to change the filter's results, with ``bash scripts/with_env.sh python
test/test_core_filter_outputs.py --write`` (which writes a plain note: keep this one).
The reasons, backups and statuses must be equal; u and h equal to 1e-9 (they were bit for bit on the machine that
wrote them; fastmath kernels may round differently on another CPU).  The open-field scenes run with
config/default.yaml's filter (whose outputs `make reproduce` fingerprints) and the point robot's FilterConfig(); the
building with the GVR-Bot footprint and with the building profile (config/scene_building.yaml's filter section).
"""
import json
import math
import os

import numpy as np
import pytest

from mbcbf import BackupFilter, FilterConfig, Obstacle, Supervisor
from mbcbf.bench import building
from mbcbf.config import repo_path
from mbcbf.footprint import GVR_BOT

DATA = os.path.join(os.path.dirname(__file__), "data", "filter_steps.json")
MODES = ("filter", "prefer", "least_intervention", "supervisor")
STEPS, EVERY = 1500, 10  # the closed loop's steps (50 Hz), every EVERY-th stored


def _profile_config() -> FilterConfig:
    """config/default.yaml's filter with config/scene_building.yaml's filter section over it (the building profile)."""
    return FilterConfig.from_yaml(repo_path("config", "default.yaml"),
                                  overlay=repo_path("config", "scene_building.yaml"))


# scene -> (filter config, building margin or None for the open field)
SCENES = {
    "open-point": (FilterConfig, None),
    "open-default": (lambda: FilterConfig.from_yaml(repo_path("config", "default.yaml")), None),
    "building-gvr": (lambda: FilterConfig(footprint=GVR_BOT), 0.05),
    "building-profile": (_profile_config, 0.05),
}


def _obstacles(name, t):
    margin = SCENES[name][1]
    if margin is None:
        return [Obstacle(3.0, 0.2, radius=0.6).at(t), Obstacle(0.5, 3.0, vx=0.1, vy=-0.05, radius=0.5).at(t)]
    walls, people = building(margin)
    return walls + [o.at(t) for o in people]


def _u_des(name, x, t):
    if SCENES[name][1] is None:
        return np.array([1.0, 0.8 * math.sin(0.4 * t)])
    return np.array([0.8, 1.2 * math.sin(0.7 * t) - 1.0 * x[1]])


def closed_loop(name):
    """(x, u_des, t, request) of every EVERY-th step of the scene's scripted driver under its own supervisor."""
    sup, x, out = Supervisor(BackupFilter(SCENES[name][0]())), np.array([0.0, 0.0, 0.0]), []
    for k in range(STEPS):
        t = k / 50.0
        u_des, request = _u_des(name, x, t), k // 250 % 3
        if k % EVERY == 0:
            out.append((x.copy(), u_des, t, request))
        u = sup.step(x, u_des, _obstacles(name, t), request=request, t=t).u
        x = x + 0.02 * np.array([u[0] * math.cos(x[2]), u[0] * math.sin(x[2]), u[1]])
    return out


FIELDS = ("u", "h", "backup", "requested", "fallback", "unblocked", "qp_status", "active", "feasible", "in_ce")


def _record(res):
    """One step's outputs, as a list in FIELDS' order (floats by repr, which reads back exactly)."""
    return [[float(v) for v in res.u], float(res.h), res.backup, res.requested, res.fallback.value,
            res.unblocked.value, res.qp_status, [int(i) for i in res.active], bool(res.feasible),
            "".join("1" if d.in_ce else "0" for d in res.backups)]


def outputs(name, mode, steps):
    """The records of ``mode`` on the stored steps, on a fresh filter (or supervisor), in order."""
    filt = BackupFilter(SCENES[name][0]())
    sup = Supervisor(filt)
    out = []
    for x, u_des, t, request in steps:
        obs = _obstacles(name, t)
        if mode == "filter":
            res = filt.filter(x, u_des, obs, request)
        elif mode == "prefer":
            res = filt.filter(x, u_des, obs, request, prefer=(request + 1) % filt.n_backups)
        elif mode == "least_intervention":
            res = filt.least_intervention(x, u_des, obs)
        else:
            res = sup.step(x, u_des, obs, request=request, t=t)
        out.append(_record(res))
    return out


def _stored():
    with open(DATA) as f:
        return json.load(f)["scenes"]


def _close(a, b):
    return a == b or abs(a - b) <= 1e-9


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("name", sorted(SCENES))
def test_filter_outputs_on_stored_states_are_those_of_the_filter_before_the_speed_work(name, mode):
    scene = _stored()[name]
    steps = [(np.array(x), np.array(u), t, r) for x, u, t, r in scene["steps"]]
    got, want = outputs(name, mode, steps), scene["expected"][mode]
    assert len(got) == len(want) == STEPS // EVERY
    for k, (g, w) in enumerate(zip(got, want)):
        where = f"{name}/{mode} step {k} (t = {steps[k][2]:.2f} s)"
        for key, a, b in zip(FIELDS, g, w):
            if key in ("u", "h"):
                ok = all(map(_close, a, b)) if key == "u" else _close(a, b)
            else:
                ok = a == b
            assert ok, f"{where}: {key} {a!r} != {b!r}"


def test_the_stored_states_are_the_closed_loop_of_each_scene():
    """The stored states are those the scenes' closed loops still give (so a change of the scene, not of the
    filter, is not mistaken for a changed filter)."""
    stored = _stored()
    for name in sorted(SCENES):
        again = closed_loop(name)
        for (x, _, t, r), (sx, _, st, sr) in zip(again, stored[name]["steps"]):
            assert (t, r) == (st, sr)
            assert np.allclose(x, sx, rtol=0.0, atol=1e-9), (name, t)


def write(path=DATA, note="generated by the filter of main at ea9c168 (before the issue-18 speed work)") -> None:
    """Write the stored states and the current filter's outputs on them to ``path`` (the reference above)."""
    data = {"note": f"{note}; see test/test_core_filter_outputs.py", "scenes": {}}
    for name in SCENES:
        steps = closed_loop(name)
        data["scenes"][name] = {"steps": [[[float(v) for v in x], [float(v) for v in u], t, r]
                                          for x, u, t, r in steps],
                                "expected": {mode: outputs(name, mode, steps) for mode in MODES}}
    with open(path, "w") as f:
        json.dump(data, f, separators=(",", ":"))
        f.write("\n")


if __name__ == "__main__":
    import sys

    if sys.argv[1:2] != ["--write"]:
        sys.exit("usage: python test/test_core_filter_outputs.py --write [PATH]  (default test/data/filter_steps.json)")
    write(*sys.argv[2:3])

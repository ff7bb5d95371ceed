"""Fingerprints of a training set's episodes, and their regeneration from a model's metadata.

A model trained by ``mbcbf intent train`` keeps, in its metadata, one fingerprint per training episode
(``episode_fingerprints``): the number of windows, a hash of the labels, and the sum and sum of squares of the
windows.  The simulated episodes are seeded one by one (episode i of a family uses ``family_case(family, i, seed)``
and the seed ``seed + i``), so any of them can be regenerated alone from the metadata's ``data_info`` and checked
against its fingerprint: a change of the simulator, the filter, the drivers or the features that would change the
shipped model's data shows up in seconds, without regenerating and retraining everything (that is
``make reproduce``).  The sums are compared to a relative 1e-6, not bit for bit, so that a CPU that rounds the last
bit of a float differently still passes; the counts and the labels must be equal.  The price: a change smaller
than about 1e-6 of an episode's sums (one feature of one window moved by ~1e-3) can pass; the changes this guards
against (a driver, a filter or a feature rule) move whole episodes.
"""
import hashlib
from typing import Dict, List, Sequence, Tuple

import numpy as np

from ..config import FamiliesConfig, SimDataConfig
from ..population import population_of
from .dataset import WindowSet, make_windows

REL_TOL = 1e-6


def fingerprints(ws: WindowSet) -> Dict[str, list]:
    """{episode name: [windows, labels' sha256 (12 hex digits), sum of X, sum of X**2]} of every episode in ws."""
    out = {}
    for k in np.unique(ws.episode):
        mask = ws.episode == k
        X = ws.X[mask].astype(np.float64)
        y = np.ascontiguousarray(ws.y[mask], dtype=np.int64)
        out[ws.episodes[k]] = [int(mask.sum()), hashlib.sha256(y.tobytes()).hexdigest()[:12],
                               float(X.sum()), float((X * X).sum())]
    return out


def differences(stored: Dict[str, list], made: Dict[str, list]) -> List[str]:
    """What differs between two fingerprint tables, one line per episode (empty when they agree)."""
    bad = [f"{name}: not regenerated" for name in stored if name not in made]
    bad += [f"{name}: not in the stored fingerprints" for name in made if name not in stored]
    for name in sorted(set(stored) & set(made)):
        (n0, l0, s0, q0), (n1, l1, s1, q1) = stored[name], made[name]
        if n0 != n1 or l0 != l1:
            bad.append(f"{name}: {n1} windows / labels {l1}, stored {n0} / {l0}")
        elif not (np.isclose(s0, s1, rtol=REL_TOL, atol=0) and np.isclose(q0, q1, rtol=REL_TOL, atol=0)):
            bad.append(f"{name}: sum {s1!r}, sum of squares {q1!r}; stored {s0!r}, {q0!r}")
    return bad


def _part_of(info: dict, family: str) -> dict:
    for part in info.get("parts", [info]):
        if part.get("source") == "sim" and family in part.get("families", []):
            return part
        if part.get("source") == "families" and family in _names(part):
            return part
    raise ValueError(f"no simulated part of the data (data_info) made the family {family!r}")


def _names(part: dict) -> List[str]:
    from .data_families import family_names

    return family_names(FamiliesConfig.from_dict(part["config"]).names)


def _case(info: dict, name: str) -> Tuple[object, int, str]:
    """(the Case, its episode seed, its labels) of episode ``name`` ('<family>/<kind>-<i>-s<seed>')."""
    from .data_families import family_case
    from .simdata import episode_index

    family = name.split("/", 1)[0]
    part, i = _part_of(info, family), episode_index(name)
    if part["source"] == "sim":
        sim = SimDataConfig.from_dict(part["simdata"])
        return family_case(family, i, sim.seed, sim.duration, sim.kinds), sim.seed + i, sim.labels
    fam = FamiliesConfig.from_dict(part["config"])
    labels = info.get("simdata", {}).get("labels", SimDataConfig().labels)
    return family_case(family, i, fam.seed, fam.duration, population=population_of(part)), fam.seed + i, labels


def regenerate(model, names: Sequence[str]) -> Dict[str, list]:
    """The fingerprints of the named training episodes of ``model`` (an IntentModel), simulated again from its
    metadata's ``data_info`` with the model's own window and feature settings."""
    from ... import BackupFilter
    from .simdata import case_episode

    info = model.meta["data_info"]
    filt, eps = BackupFilter(), []
    for name in names:
        case, seed, labels = _case(info, name)
        ep = case_episode(case, seed, filt, model.dataset, model.features, labels)
        if ep.name != name:
            raise ValueError(f"episode {name!r} regenerated as {ep.name!r}: the family's cases changed")
        eps.append(ep)
    return fingerprints(make_windows(eps, model.dataset))

"""run.yaml: what an ``mbcbf eval`` or ``mbcbf sim`` run ran with, written into its output folder.

The record holds, besides the process's command line (``argv``), the git commit (and whether the tree was
dirty: the changed paths and a sha256 of ``git diff HEAD``), the date (UTC), the package versions that decide
the numbers (``PACKAGES``) -- the date and the git state as they were when the run started (``started``) -- and
every setting *as used*:

- ``run``: eval: ``selectors``, ``families`` (null: random scenarios), ``n``, ``seed``, ``duration``; sim: the
  scenario (its file and sha256), ``selector``, ``seed``, ``duration``, ``hindsight``;
- ``filter``: the whole FilterConfig (every field, the nested sections too) -- ``--config run.yaml`` reads it,
  as it reads config/default.yaml's ``filter`` section;
- ``sim_config``: every section of config/sim.yaml the run used, merged (``--walls-as-discs`` applied): sim,
  driver, labels, eval, driver_metrics, buildings, and blocked (the blocked-driver rule of the metrics, from the
  ``--sim-config`` file as the other sections);
- ``learned`` (when the "learned" selector runs): the model file, its sha256 and size, and the predictor settings
  the selector runs with (after ``--intention-config`` / ``--defer-below``), as the registered factory describes
  them (``mbcbf.sim.selectors.describe_options``; this package does not import the intention estimator);
- ``paths``: the config files named on the command line (for the record; the values above are what counts).

``mbcbf eval --rerun OUT/run.yaml`` runs the same evaluation from the record alone
(mbcbf.sim.settings.rerun_settings); it refuses a model file whose sha256 differs (the recorded blocked rule is
used), and warns when the commit differs or either tree is dirty.
"""
import dataclasses
import datetime
import hashlib
import os
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence

import yaml

from ..config import REPO_ROOT, load_yaml
from ..footprint import Footprint

RUN_YAML = "run.yaml"
FORMAT = 1  # bump when the layout of run.yaml changes
PACKAGES = ("numpy", "scipy", "osqp", "numba", "torch", "PyYAML")  # versions recorded (None: not installed)
MAX_DIRTY_PATHS = 50


def plain(value) -> Any:
    """``value`` as YAML-safe plain data: a config dataclass as a mapping of every field (nested ones too), a
    Footprint as its list of [offset, radius] pairs (config/default.yaml's form), tuples as lists."""
    if isinstance(value, Footprint):
        return [list(c) for c in value.circles]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "item") and callable(value.item):  # numpy scalars
        return value.item()
    return value


def file_sha256(path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _git(*args: str, root: str = REPO_ROOT) -> Optional[str]:
    try:
        out = subprocess.run(["git", "-C", root, *args], capture_output=True, check=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.decode("utf-8", "replace")


def git_state(root: str = REPO_ROOT) -> Dict[str, Any]:
    """The checkout's commit, branch and whether it is dirty (tracked changes or untracked files that git does not
    ignore): the changed paths (at most MAX_DIRTY_PATHS) and the sha256 of ``git diff HEAD``.  commit is None when
    git or the repository is not there."""
    commit = _git("rev-parse", "HEAD", root=root)
    if commit is None:
        return {"commit": None, "dirty": None}
    status = [line[3:] for line in (_git("status", "--porcelain", root=root) or "").splitlines() if line.strip()]
    state = {"commit": commit.strip(), "branch": (_git("rev-parse", "--abbrev-ref", "HEAD", root=root) or "").strip(),
             "dirty": bool(status)}
    if status:
        state["dirty_paths"] = status[:MAX_DIRTY_PATHS] + ([f"... {len(status) - MAX_DIRTY_PATHS} more"]
                                                            if len(status) > MAX_DIRTY_PATHS else [])
        state["diff_sha256"] = hashlib.sha256((_git("diff", "HEAD", root=root) or "").encode()).hexdigest()
    return state


def package_versions(names: Sequence[str] = PACKAGES) -> Dict[str, Optional[str]]:
    """The installed version of each distribution (None when it is not installed), and python's."""
    from importlib import metadata

    out: Dict[str, Optional[str]] = {"python": sys.version.split()[0]}
    for name in names:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def command_line(argv: Optional[Sequence[str]] = None) -> str:
    """The process's command line as a shell would take it (``mbcbf eval ...`` for the entry point or
    ``python -m mbcbf``)."""
    argv = list(sys.argv if argv is None else argv)
    head = argv[:1]
    if head and (os.path.basename(head[0]) == "mbcbf" or head[0].endswith(os.path.join("mbcbf", "__main__.py"))):
        head = ["mbcbf"]
    return " ".join(shlex.quote(a) for a in head + argv[1:])


def sim_sections(sim, driver, labels, ev, driver_metrics, buildings, blocked) -> Dict[str, Any]:
    """config/sim.yaml's sections as used, in that file's layout."""
    return {"sim": plain(sim), "driver": plain(driver), "labels": plain(labels), "eval": plain(ev),
            "blocked": plain(blocked), "driver_metrics": plain(driver_metrics), "buildings": plain(buildings)}


def started() -> Dict[str, Any]:
    """The date (UTC) and the checkout's git state now: taken when a run starts, so that an edit made while it runs
    does not show in its record."""
    return {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"), "git": git_state()}


def record(command: str, run: Mapping[str, Any], filter_config, sim_config: Mapping[str, Any],
           learned: Optional[Mapping[str, Any]] = None, paths: Optional[Mapping[str, Any]] = None,
           argv: Optional[Sequence[str]] = None, start: Optional[Mapping[str, Any]] = None) -> Dict[str, Any]:
    """The run.yaml mapping (see the module docstring); ``start``: ``started()`` at the run's start (default now)."""
    argv = list(sys.argv if argv is None else argv)
    start = started() if start is None else start
    doc: Dict[str, Any] = {
        "format": FORMAT, "command": command, "command_line": command_line(argv), "argv": argv,
        "cwd": os.getcwd(), "date": start["date"], "git": start["git"], "versions": package_versions(),
        "run": plain(dict(run)),
        "filter": plain(filter_config), "sim_config": plain(dict(sim_config)),
        "learned": plain(dict(learned)) if learned is not None else None,
        "paths": plain(dict(paths or {})),
    }
    return doc


def write(out_dir, doc: Mapping[str, Any]) -> str:
    """Write ``doc`` to OUT/run.yaml; returns its path."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / RUN_YAML
    with open(path, "w") as fh:
        fh.write(f"# mbcbf {doc.get('command', '')}: what this run ran with (mbcbf.sim.run_record); "
                 "rerun an eval with `mbcbf eval --rerun THIS_FILE --out DIR`\n")
        yaml.safe_dump(dict(doc), fh, sort_keys=False, default_flow_style=None, width=120)
    return str(path)


def read(path) -> Dict[str, Any]:
    """A run.yaml as written; ValueError naming the file when it is not one."""
    doc = load_yaml(path)
    missing = [k for k in ("format", "command", "run", "filter", "sim_config") if k not in doc]
    if missing:
        raise ValueError(f"{path}: not an mbcbf run.yaml (no {', '.join(missing)})")
    if doc["format"] != FORMAT:
        raise ValueError(f"{path}: run.yaml format {doc['format']!r}; this mbcbf reads format {FORMAT}")
    return doc


def configs(doc: Mapping[str, Any]) -> Dict[str, Any]:
    """The configs a run.yaml records, rebuilt: ``filter`` (FilterConfig), ``sim``, ``driver``, ``labels``,
    ``eval``, ``blocked``, ``driver_metrics``, ``buildings`` (the mbcbf.sim.config dataclasses)."""
    from .. import FilterConfig
    from . import config as sc

    s = doc["sim_config"]
    return {"filter": FilterConfig.from_dict(doc["filter"]), "sim": sc.SimConfig.from_dict(s["sim"]),
            "driver": sc.DriverParams.from_dict(s["driver"]), "labels": sc.LabelConfig.from_dict(s["labels"]),
            "eval": sc.EvalConfig.from_dict(s["eval"]), "blocked": sc.BlockedConfig.from_dict(s["blocked"]),
            "driver_metrics": sc.DriverMetricsConfig.from_dict(s["driver_metrics"]),
            "buildings": sc.BuildingConfig.from_dict(s["buildings"])}


def selector_options(doc: Mapping[str, Any]) -> Optional[Dict[str, Any]]:
    """The "learned" selector's options of a recorded run (model path and predictor), or None when it did not run.
    ValueError when the model file is gone or its sha256 is not the recorded one."""
    learned = doc.get("learned")
    if not learned:
        return None
    model = learned["model"]
    if not os.path.isfile(model):
        raise ValueError(f"the run's model {model} is not there")
    digest = file_sha256(model)
    if digest != learned["model_sha256"]:
        raise ValueError(f"the run's model {model} changed: sha256 {digest}, the run had {learned['model_sha256']}")
    return {"model": model, "predictor": dict(learned["predictor"])}


def differences(doc: Mapping[str, Any]) -> List[str]:
    """What makes a rerun of ``doc`` here possibly differ, for a warning: another commit, a dirty tree."""
    now, then = git_state(), doc.get("git") or {}
    notes = []
    if then.get("commit") != now.get("commit"):
        notes.append(f"the run was at commit {then.get('commit')}, this checkout is at {now.get('commit')}")
    if then.get("dirty"):
        notes.append("the run's tree was dirty (run.yaml lists the paths)")
    if now.get("dirty"):
        notes.append("this tree is dirty")
    return notes

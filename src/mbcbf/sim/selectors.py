"""Selectors: what picks the backup request handed to the Supervisor each step.

A selector is any object with

- ``reset() -> None``: called once before an episode;
- ``choose(t, state, u_des, obstacles, last) -> request``: ``t`` [s], ``state`` (3,) the odometry,
  ``u_des`` (2,) the driver's command, ``obstacles`` the ``mbcbf.Obstacle`` list at t, and ``last``
  the previous step's ``mbcbf.FilterResult`` (None at the first step).  ``request`` is a backup
  index, ``"least-intervention"`` or None (keep the active backup).  The Supervisor accepts a
  switch only when it is safe, so a selector never has to check safety;
- optionally ``initial``: the backup the Supervisor starts with (default 0);
- optionally ``unblock``: False turns the Supervisor's anti-blocking switching law off for the
  episode (the fixed single-backup baselines do; default: ``FilterConfig.unblock.enabled``).

``make_selector(spec, context)`` resolves a spec: an int (a fixed backup), ``"least-intervention"``,
``"oracle"`` (the scripted driver's own label: what a perfect intention estimator would request),
``"hindsight"`` (the hindsight label of ``mbcbf.sim.labels``, recomputed online; slow), a name
registered with ``register_selector``, or a selector object.

The hook for the intention estimator: ``"learned"`` resolves through the registry.  This package
does not import the intention estimator: ``mbcbf.intention.training.selector`` calls
``register_selector("learned", factory)`` when it is imported, and the composition root imports it
(the ``mbcbf sim`` / ``mbcbf eval`` command line, ``mbcbf.sim.learned_flags.register_learned``; in Python,
``import mbcbf.intention.training.selector``).  A factory is called as ``factory(context, **options)`` and
returns a selector; ``context`` is a ``SelectorContext`` (filter, scenario, driver).  Unregistered,
"learned" raises a ValueError that says what to import.  A factory may also have ``check_options(**options)``,
which refuses bad options (ValueError / TypeError) without building a selector: ``check_options(name, **options)``
calls it, so that the command line refuses a bad ``--intention-config`` before any episode runs.  It may also have
``describe_options(**options)``, which returns what a selector built with those options runs with, as plain data
(the learned selector: its model file, the file's sha256 and the predictor settings): ``describe_options(name,
**options)`` calls it, for the run.yaml that ``mbcbf eval`` / ``mbcbf sim`` write (mbcbf.sim.run_record).
"""
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Union

from .. import LEAST_INTERVENTION, BackupFilter
from .labels import HindsightSelector

LEARNED = "learned"
ORACLE = "oracle"
HINDSIGHT = "hindsight"
LEARNED_MODULE = "mbcbf.intention.training.selector"  # registers "learned" when imported (by the composition root)


@dataclass
class SelectorContext:
    """What a selector factory may use to build a selector for one episode."""

    filter: BackupFilter
    scenario: Any = None  # mbcbf.sim.Scenario
    driver: Any = None  # the driver callable (ScriptedDriver has .label(t))


class FixedSelector:
    """Always requests one backup (the paper's single-backup baselines): no switching, so the
    Supervisor's anti-blocking law is off for it."""

    unblock = False

    def __init__(self, index: int):
        self.index = self.initial = index

    def reset(self) -> None:
        pass

    def choose(self, t, state, u_des, obstacles, last):
        return self.index


class LeastInterventionSelector:
    """Solves every backup's QP and keeps the smallest |u - u_des| (the filter does it)."""

    initial = 0

    def reset(self) -> None:
        pass

    def choose(self, t, state, u_des, obstacles, last):
        return LEAST_INTERVENTION


class OracleSelector:
    """Requests the scripted driver's own label: the ideal intention estimator."""

    def __init__(self, driver):
        if not callable(getattr(driver, "label", None)):
            raise ValueError("the 'oracle' selector needs a driver with label(t) (a ScriptedDriver)")
        self.driver = driver
        self.initial = int(driver.label(0.0))

    def reset(self) -> None:
        pass

    def choose(self, t, state, u_des, obstacles, last):
        return int(self.driver.label(t))


Factory = Callable[..., Any]
_REGISTRY: Dict[str, Factory] = {}


def register_selector(name: str, factory: Factory) -> None:
    """Make ``name`` resolvable by make_selector; ``factory(context, **options)`` returns a selector."""
    if not isinstance(name, str) or not name:
        raise ValueError(f"a selector name must be a non-empty string; got {name!r}")
    if not callable(factory):
        raise TypeError(f"factory for selector {name!r} must be callable")
    _REGISTRY[name] = factory


def check_options(name: str, **options) -> None:
    """Validate ``options`` for the registered selector ``name`` without building one: its factory's
    ``check_options(**options)`` when it has one (ValueError / TypeError on a bad option); nothing for a name that is
    not registered or whose factory has no such check (make_selector reports those)."""
    check = getattr(_REGISTRY.get(name), "check_options", None)
    if callable(check):
        check(**options)


def describe_options(name: str, **options):
    """What the registered selector ``name`` runs with under ``options``, as plain data: its factory's
    ``describe_options(**options)``; None for a name that is not registered or whose factory cannot say."""
    describe = getattr(_REGISTRY.get(name), "describe_options", None)
    return describe(**options) if callable(describe) else None


def _not_registered(name: str) -> ValueError:
    if name == LEARNED:
        return ValueError(f"selector 'learned' needs the intention estimator: import {LEARNED_MODULE} (which "
                          "registers it; the mbcbf command line does) or register_selector('learned', factory); "
                          "meanwhile use 'least-intervention' or 'oracle'")
    return ValueError(f"selector {name!r} is not registered")


def available() -> List[str]:
    """Selector names make_selector resolves now (besides backup indices)."""
    return [LEAST_INTERVENTION, ORACLE, HINDSIGHT] + sorted(_REGISTRY)


def parse_spec(text: str) -> Union[int, str]:
    """'0' -> 0; other strings stay names (for command lines)."""
    text = str(text).strip()
    return int(text) if text.lstrip("-").isdigit() else text


def make_selector(spec, context: SelectorContext, **options):
    """Resolve a selector spec (see the module docstring) into a selector object."""
    n = context.filter.n_backups
    if isinstance(spec, bool):
        raise ValueError(f"selector must be a backup index, a name or a selector object; got {spec!r}")
    if isinstance(spec, int):
        if not 0 <= spec < n:
            raise ValueError(f"selector backup index must be in 0..{n - 1}; got {spec}")
        return FixedSelector(spec)
    if isinstance(spec, str):
        if spec == LEAST_INTERVENTION:
            return LeastInterventionSelector()
        if spec == ORACLE:
            return OracleSelector(context.driver)
        if spec == HINDSIGHT:
            return HindsightSelector(context, **options)
        if spec == LEARNED and spec not in _REGISTRY:
            raise _not_registered(spec)
        if spec in _REGISTRY:
            return _REGISTRY[spec](context, **options)
        raise ValueError(f"unknown selector {spec!r}; known: 0..{n - 1}, {', '.join(available())}, {LEARNED}")
    if callable(getattr(spec, "choose", None)) and callable(getattr(spec, "reset", None)):
        return spec
    raise ValueError(f"selector must be a backup index, a name or an object with reset() and choose(); got {spec!r}")


def selector_name(spec) -> str:
    """A short display name for a spec: 'k_b0', 'least-intervention', 'learned', ..."""
    if isinstance(spec, int) and not isinstance(spec, bool):
        return f"k_b{spec}"
    if isinstance(spec, str):
        return spec
    return getattr(spec, "name", type(spec).__name__)


def initial_backup(selector, n_backups: int) -> int:
    """The backup the Supervisor should start with: ``selector.initial`` when valid, else 0."""
    init = getattr(selector, "initial", 0)
    return int(init) if isinstance(init, int) and not isinstance(init, bool) and 0 <= init < n_backups else 0

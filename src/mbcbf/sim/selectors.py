"""Selectors: what picks the backup request handed to the Supervisor each step.

A selector is any object with

- ``reset() -> None``: called once before an episode;
- ``choose(t, state, u_des, obstacles, last) -> request``: ``t`` [s], ``state`` (3,) the odometry,
  ``u_des`` (2,) the driver's command, ``obstacles`` the ``mbcbf.Obstacle`` list at t, and ``last``
  the previous step's ``mbcbf.FilterResult`` (None at the first step).  ``request`` is a backup
  index, ``"least-intervention"`` or None (keep the active backup).  The Supervisor accepts a
  switch only when it is safe, so a selector never has to check safety;
- optionally ``initial``: the backup the Supervisor starts with (default 0).

``make_selector(spec, context)`` resolves a spec: an int (a fixed backup), ``"least-intervention"``,
``"oracle"`` (the scripted driver's own label: what a perfect intention estimator would request),
``"hindsight"`` (the hindsight label of ``mbcbf.sim.labels``, recomputed online; slow), a name
registered with ``register_selector``, or a selector object.

The hook for the intention estimator: ``"learned"`` resolves through the registry.  If nothing
registered it, ``make_selector`` imports the module ``LEARNED_PLUGIN`` (``mbcbf.intention.selector``),
which must call ``register_selector("learned", factory)`` at import.  A factory is called as
``factory(context, **options)`` and returns a selector; ``context`` is a ``SelectorContext``
(filter, scenario, driver).  Without that module, "learned" raises a ValueError that says so.
"""
import importlib
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Union

from .. import LEAST_INTERVENTION, BackupFilter

LEARNED = "learned"
ORACLE = "oracle"
HINDSIGHT = "hindsight"
LEARNED_PLUGIN = "mbcbf.intention.selector"


@dataclass
class SelectorContext:
    """What a selector factory may use to build a selector for one episode."""

    filter: BackupFilter
    scenario: Any = None  # mbcbf.sim.Scenario
    driver: Any = None  # the driver callable (ScriptedDriver has .label(t))


class FixedSelector:
    """Always requests one backup (the paper's single-backup baselines)."""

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


def _load_learned() -> None:
    try:
        importlib.import_module(LEARNED_PLUGIN)
    except ModuleNotFoundError as err:
        if err.name is not None and LEARNED_PLUGIN.startswith(err.name):
            raise ValueError(f"selector 'learned' needs the intention estimator: module {LEARNED_PLUGIN} "
                             "is not available yet (use 'least-intervention' or 'oracle' meanwhile)") from None
        raise
    if LEARNED not in _REGISTRY:
        raise ValueError(f"{LEARNED_PLUGIN} did not register_selector('learned', factory)")


def available() -> List[str]:
    """Selector names make_selector resolves now (besides backup indices)."""
    names = [LEAST_INTERVENTION, ORACLE, HINDSIGHT] + sorted(_REGISTRY)
    if LEARNED not in _REGISTRY:
        try:
            _load_learned()
            names.append(LEARNED)
        except ValueError:
            pass
    return names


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
            from .labels import HindsightSelector  # labels builds on the episode loop

            return HindsightSelector(context, **options)
        if spec == LEARNED and spec not in _REGISTRY:
            _load_learned()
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

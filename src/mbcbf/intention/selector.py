"""The "learned" selector for mbcbf.sim (and ``mbcbf eval``), registered at import.

mbcbf.sim.selectors imports this module when a selector named ``"learned"`` is asked for; the
import calls ``register_selector("learned", learned_factory)``.  ``LearnedSelector.choose`` feeds
the Predictor with what a robot has at run time: the odometry pose [x, y, 0, theta], the
world-frame velocity of the previous safe command (``velocity_from_command(state, last.u)``; zero at
the first step), the driver's u_des and the obstacles.  ``FeatureRecorder`` wraps any selector and
records the same features on the same feature-rate grid, with the driver's label: that is how
the synthetic training data are made, so training and run time share one code path.

Options (``make_selector("learned", ctx, **options)``): ``model`` (path, default
``DEFAULT_MODEL``), ``predictor`` (a PredictorConfig or mapping; default the ``predictor`` section
of config/intention.yaml) and ``on_error``: ``"raise"``
(default: a missing or corrupt file raises ModelLoadError) or ``"least-intervention"``, the
documented fallback, which warns and requests least intervention instead.
"""
import os
import warnings
from typing import Dict, List, Optional, Tuple

import numpy as np

from .. import LEAST_INTERVENTION
from .config import DatasetConfig, FeatureConfig, PredictorConfig
from .dataset import Episode
from .features import features, velocity_from_command
from .guard import BlockGuard
from .model import IntentModel, ModelLoadError, load_model
from .predictor import Predictor

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
DEFAULT_MODEL = os.path.join(ROOT, "models", "intent-lstm.pt")
_CACHE: Dict[Tuple[str, float], IntentModel] = {}


def cached_model(path: str) -> IntentModel:
    """load_model(path), cached per (path, mtime) so that many episodes load it once."""
    key = (os.path.abspath(path), os.path.getmtime(path) if os.path.isfile(path) else -1.0)
    if key not in _CACHE:
        _CACHE[key] = load_model(path)
    return _CACHE[key]


def run_time_inputs(state, last) -> Tuple[np.ndarray, np.ndarray]:
    """(pose [x, y, 0, theta] (4,), velocity (4,)) from the odometry state (3,) and the last FilterResult."""
    state = np.asarray(state, dtype=float)
    u = np.zeros(2) if last is None else np.asarray(last.u, dtype=float)
    return np.array([state[0], state[1], 0.0, state[2]]), velocity_from_command(state, u)


class LearnedSelector:
    """Requests kappa = the Predictor's choice each step, or least intervention while blocked.

    See mbcbf.intention.guard: with ``predictor.blocked_intervention > 0``, a previous-step
    intervention above it requests least intervention for ``blocked_hold`` seconds.
    """

    name = "learned"

    def __init__(self, model: IntentModel, predictor: PredictorConfig = PredictorConfig()):
        self.predictor = Predictor(model, predictor)
        self.guard = BlockGuard(predictor.blocked_intervention, predictor.blocked_hold)
        self.initial = predictor.initial

    def reset(self) -> None:
        self.predictor.reset()
        self.guard.reset()

    def choose(self, t, state, u_des, obstacles, last):
        pose, vel = run_time_inputs(state, last)
        kappa = self.predictor.step(t, pose, vel, u_des, obstacles)
        if last is not None and self.guard.blocked(t, last.intervention):
            return LEAST_INTERVENTION
        return kappa


class FeatureRecorder:
    """Wraps a selector; records gamma_t and the label on the feature-rate grid.

    The label is the backup the wrapped selector requests at that step -- the simulated driver's
    button -- so that the recorded run is the one driven under the labelled backups.
    """

    def __init__(self, inner, dataset: DatasetConfig = DatasetConfig(), feat: FeatureConfig = FeatureConfig()):
        self.inner = inner
        self.dataset, self.feat = dataset, feat
        self.initial = getattr(inner, "initial", 0)
        self.reset()

    def reset(self) -> None:
        self.inner.reset()
        self.t: List[float] = []
        self.gamma: List[np.ndarray] = []
        self.label: List[int] = []
        self._t_next: Optional[float] = None

    def choose(self, t, state, u_des, obstacles, last):
        request = self.inner.choose(t, state, u_des, obstacles, last)
        if self._t_next is None or t >= self._t_next - 1e-9:  # the Predictor's grid rule
            if isinstance(request, bool) or not isinstance(request, (int, np.integer)):
                raise ValueError(f"FeatureRecorder needs a selector that requests backup indices; got {request!r}")
            period = 1.0 / self.dataset.rate
            nxt = t + period if self._t_next is None else self._t_next + period
            self._t_next = nxt if nxt > t + 1e-9 else t + period
            pose, vel = run_time_inputs(state, last)
            self.t.append(float(t))
            self.gamma.append(features(pose, vel, u_des, obstacles, self.feat))
            self.label.append(int(request))
        return request

    def episode(self, name: str) -> Episode:
        return Episode(name, np.array(self.t), np.array(self.gamma).reshape(-1, 12), np.array(self.label, np.int64))


def learned_factory(context, model: Optional[str] = None, predictor=None, on_error: str = "raise"):
    """Build a LearnedSelector for one episode (see the module docstring for the options)."""
    if on_error not in ("raise", LEAST_INTERVENTION):
        raise ValueError(f"on_error must be 'raise' or {LEAST_INTERVENTION!r}; got {on_error!r}")
    if predictor is None:
        from .pipeline import load_config

        pcfg = load_config().predictor  # config/intention.yaml's predictor section
    elif isinstance(predictor, PredictorConfig):
        pcfg = predictor
    else:
        pcfg = PredictorConfig.from_dict(predictor)
    try:
        net = cached_model(model or DEFAULT_MODEL)
    except ModelLoadError as exc:
        if on_error == "raise":
            raise
        warnings.warn(f"{exc}; falling back to the least-intervention selector", stacklevel=2)
        from ..sim.selectors import LeastInterventionSelector

        return LeastInterventionSelector()
    if net.n_backups != context.filter.n_backups:
        raise ModelLoadError(f"model has {net.n_backups} outputs but the filter has {context.filter.n_backups} backups")
    return LearnedSelector(net, pcfg)


def _register() -> None:
    from ..sim.selectors import register_selector

    register_selector("learned", learned_factory)


_register()

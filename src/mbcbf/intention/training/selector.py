"""The "learned" selector for mbcbf.sim (and ``mbcbf eval``), registered at import.

mbcbf.sim.selectors imports this module when a selector named ``"learned"`` is asked for; the
import calls ``register_selector("learned", learned_factory)``, the factory carrying ``check_options`` (its options
checked without loading a model: mbcbf.sim.selectors.check_options).  ``LearnedSelector.choose`` feeds
mbcbf.intention.runtime.IntentionEstimator -- the same object nodes/intention_node runs -- with
what the robot's odometry and topics would carry: the pose and the velocity the robot holds (the
previous safe command, zero at the first step; ``runtime.sim_odometry``), the driver's u_des and the
obstacles.  mbcbf.intention.training.simdata's ``FeatureRecorder``
records the same features on the same grid for the synthetic training data.

Options (``make_selector("learned", ctx, **options)``): ``model`` (path, default
``DEFAULT_MODEL``), ``predictor`` (a PredictorConfig or mapping; default the ``predictor`` section
of config/intention.yaml) and ``on_error``: ``"raise"``
(default: a missing or corrupt file, or one trained with another x_g horizon than the filter's
filter.unblock.horizon, raises ModelLoadError) or ``"least-intervention"``, the
documented fallback, which warns and requests least intervention instead.
"""
import os
import warnings
from typing import Dict, Optional, Tuple

import numpy as np

from ... import LEAST_INTERVENTION
from ...sim.selectors import LeastInterventionSelector, register_selector
from ..config import PredictorConfig, load_config
from ..model import DEFAULT_MODEL, IntentModel, ModelLoadError, check_goal_horizon, load_model
from ..runtime import IntentionEstimator, sim_odometry

_CACHE: Dict[Tuple[str, float], IntentModel] = {}


def cached_model(path: str) -> IntentModel:
    """load_model(path), cached per (path, mtime) so that many episodes load it once."""
    key = (os.path.abspath(path), os.path.getmtime(path) if os.path.isfile(path) else -1.0)
    if key not in _CACHE:
        _CACHE[key] = load_model(path)
    return _CACHE[key]


def feed_sim_step(stream, t, state, u_des, obstacles, last):
    """Hand one simulated control step to a FeatureStream or IntentionEstimator, as the node's topics would.

    Returns what ``stream.odometry`` returns (gamma_t or the request on a feature step, else None).
    """
    stream.command(t, u_des)
    stream.obstacles(t, obstacles)
    pose, vel = sim_odometry(state, np.zeros(2) if last is None else last.u)
    return stream.odometry(t, pose, vel)


def check_outputs(n_outputs: int, filt) -> None:
    """The model's outputs are the filter's first backups, evasive ones (the paper's k_b0-k_b2); a holding
    backup after them (k_b3 stop) is never requested by the model, only reached by the filter's fallbacks and
    the anti-blocking law."""
    holding = [i for i in range(min(n_outputs, filt.n_backups)) if i in filt.holding]
    if n_outputs > filt.n_backups or holding:
        raise ModelLoadError(f"model has {n_outputs} outputs, which must be the filter's first backups and evasive "
                             f"ones; the filter has {filt.n_backups} ({', '.join(b.name for b in filt.backups)})")


class LearnedSelector:
    """Requests the IntentionEstimator's choice kappa."""

    name = "learned"

    def __init__(self, model: IntentModel, predictor: PredictorConfig = PredictorConfig()):
        self.estimator = IntentionEstimator(model, predictor)
        self.initial = predictor.initial

    def reset(self) -> None:
        self.estimator.reset()

    def choose(self, t, state, u_des, obstacles, last):
        feed_sim_step(self.estimator, t, state, u_des, obstacles, last)
        return self.estimator.request


def predictor_config(predictor=None) -> PredictorConfig:
    """The ``predictor`` option as a PredictorConfig: None -> config/intention.yaml's predictor section; a mapping
    is checked by PredictorConfig (unknown keys and bad values raise ValueError / TypeError)."""
    if predictor is None:
        return load_config().predictor
    if isinstance(predictor, PredictorConfig):
        return predictor
    return PredictorConfig.from_dict(predictor)


def check_options(model: Optional[str] = None, predictor=None, on_error: str = "raise") -> None:
    """Refuse bad options without loading a model (mbcbf.sim.selectors.check_options; the command line's
    ``--intention-config`` / ``--defer-below``)."""
    if on_error not in ("raise", LEAST_INTERVENTION):
        raise ValueError(f"on_error must be 'raise' or {LEAST_INTERVENTION!r}; got {on_error!r}")
    predictor_config(predictor)


def learned_factory(context, model: Optional[str] = None, predictor=None, on_error: str = "raise"):
    """Build a LearnedSelector for one episode (see the module docstring for the options)."""
    check_options(model, predictor, on_error)
    pcfg = predictor_config(predictor)
    try:
        net = cached_model(model or DEFAULT_MODEL)
        check_goal_horizon(net, context.filter.config.goal_horizon, model or DEFAULT_MODEL)
    except ModelLoadError as exc:
        if on_error == "raise":
            raise
        warnings.warn(f"{exc}; falling back to the least-intervention selector", stacklevel=2)
        return LeastInterventionSelector()
    check_outputs(net.n_backups, context.filter)
    return LearnedSelector(net, pcfg)


def describe_options(model: Optional[str] = None, predictor=None, on_error: str = "raise") -> Dict[str, object]:
    """What a selector built with these options runs with (mbcbf.sim.selectors.describe_options, for run.yaml): the
    model file (its real path), its sha256 and size (None when it is not there) and every predictor setting."""
    from ...sim.run_record import file_sha256

    check_options(model, predictor, on_error)
    path = os.path.realpath(model or DEFAULT_MODEL)
    there = os.path.isfile(path)
    return {"model": path, "model_sha256": file_sha256(path) if there else None,
            "model_bytes": os.path.getsize(path) if there else None,
            "predictor": predictor_config(predictor).to_dict(), "on_error": on_error}


learned_factory.check_options = check_options
learned_factory.describe_options = describe_options
register_selector("learned", learned_factory)

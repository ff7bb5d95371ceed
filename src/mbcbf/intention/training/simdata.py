"""Synthetic training and evaluation data: mbcbf.sim episodes of the families in mbcbf.intention.training.data_families.

Each episode is driven by its scripted driver (a random-scenario driver, or the scripted pad
driver's plan).  The simulated button press is, with ``labels: driver``, the backup the driver's
intention wants (the "oracle" selector), or, with ``labels: hindsight``, the hindsight label of
mbcbf.sim.labels (the backup whose rollout lets the driver's maneuver go on with the least
intervention; the driver's own choice on ties).  It is both requested from the Supervisor (data
are recorded while the filter runs the chosen backup, as in the paper) and recorded as the label.
``FeatureRecorder`` records gamma_t through mbcbf.intention.runtime.FeatureStream with the inputs
the "learned" selector hands the IntentionEstimator at run time (mbcbf.intention.training.selector.feed_sim_step).
"""
from dataclasses import replace
from typing import Callable, List, Optional, Sequence

import numpy as np

from ... import BackupFilter, FilterConfig
from ...sim.episode import run_episode
from ...sim.selectors import OracleSelector, SelectorContext
from ..config import DatasetConfig, FeatureConfig, IntentConfig, SimDataConfig
from ..runtime import FeatureStream
from .data_families import TRAIN_FAMILY, Case, family_case
from .dataset import Episode, WindowSet, make_windows
from .selector import feed_sim_step

LABEL_SOURCES = ("driver", "hindsight")


class FeatureRecorder:
    """Wraps a selector; records gamma_t and the label on the feature-rate grid.

    The label is the backup the wrapped selector requests at that step -- the simulated driver's
    button -- so that the recorded run is the one driven under the labelled backups.
    """

    def __init__(self, inner, dataset: DatasetConfig = DatasetConfig(), feat: FeatureConfig = FeatureConfig()):
        self.inner = inner
        self.stream = FeatureStream(feat, dataset.rate)
        self.initial = getattr(inner, "initial", 0)
        self.reset()

    def reset(self) -> None:
        self.inner.reset()
        self.stream.reset()
        self.t: List[float] = []
        self.gamma: List[np.ndarray] = []
        self.label: List[int] = []

    def choose(self, t, state, u_des, obstacles, last):
        request = self.inner.choose(t, state, u_des, obstacles, last)
        gamma = feed_sim_step(self.stream, t, state, u_des, obstacles, last)
        if gamma is not None:
            if isinstance(request, bool) or not isinstance(request, (int, np.integer)):
                raise ValueError(f"FeatureRecorder needs a selector that requests backup indices; got {request!r}")
            self.t.append(float(t))
            self.gamma.append(gamma)
            self.label.append(int(request))
        return request

    def episode(self, name: str) -> Episode:
        return Episode(name, np.array(self.t), np.array(self.gamma).reshape(-1, 12), np.array(self.label, np.int64))


def sim_episode(scenario, seed: int, filt: BackupFilter, dataset: DatasetConfig = DatasetConfig(),
                feat: FeatureConfig = FeatureConfig(), duration: Optional[float] = None,
                labels: str = "driver", driver=None, name: Optional[str] = None) -> Episode:
    """One simulated episode of ``scenario`` (its own driver, or ``driver``), recorded at the feature rate.

    labels: "driver" (the intention's backup, as pressed) or "hindsight" (mbcbf.sim.labels).
    """
    from ...sim.drivers import make_driver

    driver = driver if driver is not None else make_driver(scenario.driver)
    if labels == "driver":
        inner = OracleSelector(driver)
    elif labels == "hindsight":
        from ...sim.labels import HindsightSelector

        inner = HindsightSelector(SelectorContext(filt, scenario, driver))
    else:
        raise ValueError(f"labels must be one of {LABEL_SOURCES}; got {labels!r}")
    rec = FeatureRecorder(inner, dataset, feat)
    run_episode(scenario, driver=driver, selector=rec, seed=seed, filt=filt, duration=duration)
    return rec.episode(name or f"{scenario.name}-s{seed}")


def case_episode(case: Case, seed: int, filt: BackupFilter, dataset: DatasetConfig = DatasetConfig(),
                 feat: FeatureConfig = FeatureConfig(), labels: str = "driver") -> Episode:
    return sim_episode(case.scenario, seed, filt, dataset, feat, labels=labels, driver=case.make_driver(),
                       name=f"{case.name}-s{seed}")


def family_episodes(families: Sequence[str], n: int, seed: int, dataset: DatasetConfig = DatasetConfig(),
                    feat: FeatureConfig = FeatureConfig(), filter_config: Optional[FilterConfig] = None,
                    duration: float = 15.0, labels: str = "driver", kinds=None,
                    progress: Optional[Callable[[int], None]] = None, population=None) -> List[Episode]:
    """n episodes of each family; episode i uses family_case(family, i, seed) and the episode seed seed + i
    (``population``: the PopulationConfig the population family draws from, default LEGACY)."""
    filt = BackupFilter(filter_config)
    out, k = [], 0
    extra = {} if kinds is None else {"kinds": kinds}
    for fam in families:
        for i in range(n):
            case = family_case(fam, i, seed, duration, population=population, **extra)
            out.append(case_episode(case, seed + i, filt, dataset, feat, labels))
            if progress is not None:
                progress(k)
            k += 1
    return out


def sim_episodes(config: SimDataConfig = SimDataConfig(), dataset: DatasetConfig = DatasetConfig(),
                 feat: FeatureConfig = FeatureConfig(), filter_config: Optional[FilterConfig] = None,
                 progress: Optional[Callable[[int], None]] = None) -> List[Episode]:
    """The training data: config.episodes episodes of the ``base`` family (kinds per cycle config.kinds)."""
    return family_episodes([TRAIN_FAMILY], config.episodes, config.seed, dataset, feat, filter_config,
                           config.duration, config.labels, config.kinds, progress)


def episode_index(name: str) -> int:
    """Episode i of a family from its name '<family>/<kind>-<i>-s<seed>' (ValueError otherwise)."""
    try:
        return int(name.rsplit("-s", 1)[0].rsplit("-", 1)[1])
    except (IndexError, ValueError):
        raise ValueError(f"episode name {name!r} is not '<family>/<kind>-<i>-s<seed>'") from None


def validation_episodes(meta, dataset: DatasetConfig, feat: FeatureConfig,
                        progress: Optional[Callable[[int], None]] = None) -> List[Episode]:
    """A model's validation episodes, regenerated from its metadata: the training-family episodes listed in
    ``val_episodes``, with the seed, duration, kinds and labels of ``data_info.simdata``.  ValueError for a
    model that was not trained on simulated data with a split."""
    info = meta.get("data_info", {})
    names = meta.get("val_episodes") or []
    if info.get("source") != "sim" or not names or "parts" in info:
        raise ValueError("the model was not trained on one simulated data set with a validation split: no validation "
                         "episodes to regenerate (for joined sets, `mbcbf intent train` printed the calibration and "
                         "the deferral threshold of its split, and the card holds them)")
    sim = SimDataConfig.from_dict(info["simdata"])
    filt, out = BackupFilter(), []
    for k, name in enumerate(names):
        i = episode_index(name)
        case = family_case(TRAIN_FAMILY, i, sim.seed, sim.duration, sim.kinds)
        ep = case_episode(case, sim.seed + i, filt, dataset, feat, sim.labels)
        if ep.name != name:
            raise ValueError(f"regenerated episode {ep.name!r} is not the model's {name!r}")
        out.append(ep)
        if progress is not None:
            progress(k)
    return out


def validation_windows(model, cfg: IntentConfig) -> WindowSet:
    """A model's validation windows, regenerated (validation_episodes) with the model's features, rate,
    window and latency: the data on which predictor.defer_below is chosen (``mbcbf intent dataset --source
    validation``)."""
    dataset = replace(cfg.dataset, rate=model.dataset.rate, window=model.window, latency=model.dataset.latency)
    ws = make_windows(validation_episodes(model.meta, dataset, model.features), dataset)
    ws.info = {"source": "validation", "families": [TRAIN_FAMILY], "model": model.meta.get("name"),
               "features": model.features.to_dict(), "rate": dataset.rate, "window": dataset.window,
               "latency": dataset.latency}
    return ws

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
from typing import Callable, List, Optional, Sequence

import numpy as np

from ... import BackupFilter, FilterConfig
from ...sim.episode import run_episode
from ...sim.selectors import OracleSelector, SelectorContext
from ..config import DatasetConfig, FeatureConfig, SimDataConfig
from ..runtime import FeatureStream
from .data_families import TRAIN_FAMILY, Case, family_case
from .dataset import Episode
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
                    progress: Optional[Callable[[int], None]] = None) -> List[Episode]:
    """n episodes of each family; episode i uses family_case(family, i, seed) and the episode seed seed + i."""
    filt = BackupFilter(filter_config)
    out, k = [], 0
    extra = {} if kinds is None else {"kinds": kinds}
    for fam in families:
        for i in range(n):
            case = family_case(fam, i, seed, duration, **extra)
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

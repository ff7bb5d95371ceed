"""Synthetic training data: seeded random scenarios driven by mbcbf.sim's scripted drivers.

Each episode is a ``random_scenario`` (every kind in turn, geometry drawn from the seed) driven by
its scripted driver.  The simulated button press is, with ``labels: driver``, the backup the
driver's intention wants (the "oracle" selector), or, with ``labels: hindsight``, the hindsight
label of mbcbf.sim.labels (the backup whose rollout lets the driver's maneuver go on with the
least intervention; the driver's own choice on ties).  It is both requested from the Supervisor
(data are recorded while the filter runs the chosen backup, as in the paper) and recorded as the
label.  ``FeatureRecorder``
records gamma_t on the same feature-rate grid and with the same inputs as the "learned" selector
at run time.
"""
from typing import Callable, List, Optional

import numpy as np

from .. import BackupFilter, FilterConfig
from .config import DatasetConfig, FeatureConfig, SimDataConfig
from .dataset import Episode
from .selector import FeatureRecorder

LABEL_SOURCES = ("driver", "hindsight")


def sim_episode(scenario, seed: int, filt: BackupFilter, dataset: DatasetConfig = DatasetConfig(),
                feat: FeatureConfig = FeatureConfig(), duration: Optional[float] = None,
                labels: str = "driver") -> Episode:
    """One simulated episode of ``scenario`` (its own driver), recorded at the feature rate.

    labels: "driver" (the intention's backup, as pressed) or "hindsight" (mbcbf.sim.labels).
    """
    from ..sim.drivers import make_driver
    from ..sim.episode import run_episode
    from ..sim.selectors import OracleSelector, SelectorContext

    driver = make_driver(scenario.driver)
    if labels == "driver":
        inner = OracleSelector(driver)
    elif labels == "hindsight":
        from ..sim.labels import HindsightSelector

        inner = HindsightSelector(SelectorContext(filt, scenario, driver))
    else:
        raise ValueError(f"labels must be one of {LABEL_SOURCES}; got {labels!r}")
    rec = FeatureRecorder(inner, dataset, feat)
    run_episode(scenario, driver=driver, selector=rec, seed=seed, filt=filt, duration=duration)
    return rec.episode(f"{scenario.name}-s{seed}")


def sim_episodes(config: SimDataConfig = SimDataConfig(), dataset: DatasetConfig = DatasetConfig(),
                 feat: FeatureConfig = FeatureConfig(), filter_config: Optional[FilterConfig] = None,
                 progress: Optional[Callable[[int], None]] = None) -> List[Episode]:
    """config.episodes episodes; episode i is of kind config.schedule()[i % len] and uses seed + i.

    The default kind weights give each backup roughly a third of the windows.
    """
    from ..sim.scenarios import random_scenario

    filt = BackupFilter(filter_config)
    kinds = config.schedule()
    out = []
    for i in range(config.episodes):
        seed = config.seed + i
        sc = random_scenario(np.random.default_rng(seed), duration=config.duration, kind=kinds[i % len(kinds)])
        out.append(sim_episode(sc, seed, filt, dataset, feat, labels=config.labels))
        if progress is not None:
            progress(i)
    return out

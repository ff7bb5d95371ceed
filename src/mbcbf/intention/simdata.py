"""Synthetic training data: seeded random scenarios driven by mbcbf.sim's scripted drivers.

Each episode is a ``random_scenario`` (every kind in turn, geometry drawn from the seed) driven by
its scripted driver, whose label -- the backup its intention wants, what a person would press --
is both requested from the Supervisor (the "oracle" selector: data are recorded while the filter
runs the driver's chosen backup, as in the paper) and recorded as the label.  ``FeatureRecorder``
records gamma_t on the same feature-rate grid and with the same inputs as the "learned" selector
at run time.
"""
from typing import Callable, List, Optional

import numpy as np

from .. import BackupFilter, FilterConfig
from .config import DatasetConfig, FeatureConfig, SimDataConfig
from .dataset import Episode
from .selector import FeatureRecorder


def sim_episode(scenario, seed: int, filt: BackupFilter, dataset: DatasetConfig = DatasetConfig(),
                feat: FeatureConfig = FeatureConfig(), duration: Optional[float] = None) -> Episode:
    """One simulated episode of ``scenario`` (its own driver), recorded at the feature rate."""
    from ..sim.drivers import make_driver
    from ..sim.episode import run_episode
    from ..sim.selectors import OracleSelector

    driver = make_driver(scenario.driver)
    rec = FeatureRecorder(OracleSelector(driver), driver.label, dataset, feat)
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
        out.append(sim_episode(sc, seed, filt, dataset, feat))
        if progress is not None:
            progress(i)
    return out

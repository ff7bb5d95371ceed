"""mbcbf.bench's closed-loop workloads run on their own clock: the never-block law's holds (mbcbf.unblock) count
the run's time, not the machine's, so the bench times the same steps however loaded the machine is."""
import numpy as np

import mbcbf.supervisor as supervisor
from mbcbf import BackupFilter, FilterConfig
from mbcbf.bench import trajectory


def _states(filt):
    return np.array([x for x, _, _, _ in trajectory(filt)])


def test_the_open_field_workload_does_not_depend_on_the_wall_clock(monkeypatch):
    cfg = FilterConfig()  # the bench's open-field row
    calm = _states(BackupFilter(cfg))
    clock = iter(np.arange(0.0, 1e6, 0.7))  # a machine 35 times slower than the 50 Hz loop
    monkeypatch.setattr(supervisor.time, "monotonic", lambda: float(next(clock)))
    slow = _states(BackupFilter(cfg))
    assert np.array_equal(calm, slow)

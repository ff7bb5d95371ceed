"""mbcbf: a safety filter with multiple backup control barrier functions (BCBFs).

Public API::

    from mbcbf import FilterConfig, BackupFilter, Obstacle
    filt = BackupFilter(FilterConfig(v_max=1.0, w_max=1.5))
    res = filt.filter([x, y, theta], [v, w], [Obstacle(3.0, 0.0, radius=0.6)], backup=0)
    res.u, res.feasible, res.backup, res.h
"""
from .config import FilterConfig
from .filter import BackupDiagnostics, BackupFilter, FilterResult
from .obstacles import Obstacle, barrier
from .supervisor import LEAST_INTERVENTION, Supervisor

__all__ = [
    "BackupDiagnostics", "BackupFilter", "FilterConfig", "FilterResult", "LEAST_INTERVENTION", "Obstacle",
    "Supervisor", "barrier",
]

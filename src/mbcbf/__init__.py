"""mbcbf: a safety filter with multiple backup control barrier functions (BCBFs).

Public API::

    from mbcbf import FilterConfig, BackupFilter, Obstacle
    filt = BackupFilter(FilterConfig(v_max=1.0, w_max=1.5))
    res = filt.filter([x, y, theta], [v, w], [Obstacle(3.0, 0.0, radius=0.6)], backup=0)
    res.u, res.feasible, res.backup, res.h

The names are loaded on first use (PEP 562), so ``import mbcbf.msg`` (the generated messages) needs
nothing but genpy: /usr/bin/rostopic, rqt_plot and other tools on the system python, which has no
numba or osqp, can read /mbcbf/safety_status.
"""
import importlib

from . import _kernel_cache

_kernel_cache.configure()  # before any kernel compiles: the numba cache is keyed on the core's source

_EXPORTS = {
    "FilterConfig": ".config",
    "BackupDiagnostics": ".filter", "BackupFilter": ".filter", "FilterResult": ".filter",
    "Obstacle": ".obstacles", "barrier": ".obstacles",
    "LEAST_INTERVENTION": ".supervisor", "Supervisor": ".supervisor",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__():
    return sorted(set(globals()) | set(_EXPORTS))

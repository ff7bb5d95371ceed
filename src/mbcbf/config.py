"""Filter configuration: one frozen dataclass, validated once.

Every field has its default and its meaning in ``config/default.yaml``.
"""
import math
from dataclasses import dataclass, fields
from typing import Any, Iterable, Mapping, Optional

import yaml


def from_mapping(cls, data: Optional[Mapping[str, Any]], ignore: Iterable[str] = (), what: str = "keys"):
    """``cls(**data)`` for a dataclass ``cls``, rejecting keys that are not its fields by name.

    Keys in ``ignore`` are dropped silently (e.g. params that belong to a node, not to the config).
    """
    data = dict(data or {})
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - known - set(ignore))
    if unknown:
        raise ValueError(f"unknown {cls.__name__} {what} {unknown}; known: {sorted(known)}")
    return cls(**{k: v for k, v in data.items() if k in known})


class FromDict:
    """``from_dict(mapping)`` for config dataclasses (see ``from_mapping``)."""

    @classmethod
    def from_dict(cls, data: Optional[Mapping[str, Any]]):
        return from_mapping(cls, data)


@dataclass(frozen=True)
class FilterConfig(FromDict):
    """Parameters of the BCBF-QP safety filter (paper, "BCBF" and "Backup Controllers")."""

    v_max: float = 1.0  # |v| bound [m/s]
    w_max: float = 1.5  # |w| bound [rad/s]
    eps: float = 0.1  # tanh smoothing of the backup controllers
    horizon: float = 3.0  # T [s], length of the backup flow
    n_samples: int = 60  # N_tau, flow samples tau_i = i T / N_tau, i = 0..N_tau
    alpha: float = 1.0  # alpha(h) = alpha * h for the sampled flow constraints
    alpha_b: float = 1.0  # alpha_b(h_b) = alpha_b * h_b for the terminal constraint
    membership_tol: float = 1e-4  # x in C_E when min h >= -tol and h_b >= -tol [m]
    osqp_eps: float = 1e-3  # OSQP eps_abs = eps_rel; finds the active set, then an exact polish
    osqp_eps_refine: float = 1e-7  # tolerance of the re-solve when the polish cannot certify
    osqp_max_iter: int = 4000  # OSQP iteration cap

    def __post_init__(self):
        for name in ("v_max", "w_max", "eps", "horizon", "alpha", "alpha_b", "osqp_eps", "osqp_eps_refine"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise TypeError(f"{name} must be a number; got {value!r}")
            if not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be finite and > 0; got {value!r}")
        for name in ("n_samples", "osqp_max_iter"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} must be an integer >= 1; got {value!r}")
        tol = self.membership_tol
        if isinstance(tol, bool) or not isinstance(tol, (int, float)) or not (0 <= tol < math.inf):
            raise ValueError(f"membership_tol must be finite and >= 0; got {tol!r}")

    @property
    def dt_flow(self) -> float:
        """RK4 step T / N_tau [s]."""
        return self.horizon / self.n_samples

    @classmethod
    def from_yaml(cls, path: str, section: str = "filter") -> "FilterConfig":
        """Read ``section`` of a YAML file (``config/default.yaml`` layout)."""
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
        if section not in doc:
            raise ValueError(f"{path}: no '{section}' section")
        return cls.from_dict(doc[section])

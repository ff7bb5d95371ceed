"""Filter configuration: one frozen dataclass, validated once.

Every field has its default and its meaning in ``config/default.yaml``.
"""
import math
from dataclasses import dataclass, fields
from typing import Any, Mapping

import yaml


@dataclass(frozen=True)
class FilterConfig:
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
    def from_dict(cls, data: Mapping[str, Any]) -> "FilterConfig":
        """Build from a mapping, rejecting unknown keys by name."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown FilterConfig keys {unknown}; known: {sorted(known)}")
        return cls(**dict(data))

    @classmethod
    def from_yaml(cls, path: str, section: str = "filter") -> "FilterConfig":
        """Read ``section`` of a YAML file (``config/default.yaml`` layout)."""
        with open(path) as fh:
            doc = yaml.safe_load(fh) or {}
        if section not in doc:
            raise ValueError(f"{path}: no '{section}' section")
        return cls.from_dict(doc[section])

"""Filter configuration: one frozen dataclass, validated once.

Every field has its default and its meaning in ``config/default.yaml``.
"""
import math
from dataclasses import dataclass, fields
from typing import Any, Iterable, Mapping, Optional, Tuple

import yaml

from .footprint import POINT, Footprint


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


def _pairs(value):
    """A footprint's circles from YAML ([[offset, radius], ...]), as tuples; Footprint validates them."""
    try:
        return tuple(tuple(c) for c in value)
    except TypeError:
        raise ValueError(f"footprint must be a list of [offset, radius] pairs; got {value!r}") from None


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
    input_weight: Tuple[float, float] = (1.0, 0.02)  # QP objective (u - u_des)^T diag(w_v, w_w) (u - u_des)
    unblock: bool = True  # the Supervisor's anti-blocking switching law (mbcbf.supervisor)
    unblock_horizon: float = 1.0  # T_g: the driver's intermediate goal x_g is u_des held for T_g [s]
    unblock_v_min: float = 0.3  # the law acts while the driver asks |v_des| >= this [m/s] ...
    unblock_w_min: float = 0.5  # ... or |w_des| >= this [rad/s]
    unblock_heading_scale: float = 0.5  # pose distance |dp| + scale * |dtheta| of the progress share [m/rad]
    unblock_progress: float = 0.5  # a backup blocks when its input makes less than this share of the progress
    unblock_margin: float = 0.2  # switch only to a backup whose progress share is larger by this
    unblock_hold: float = 1.0  # keep a backup chosen by the law this long against other requests [s]
    unblock_assist_gain: float = 2.5  # steering assist along the obstacle's edge when no backup helps [1/s]; 0 off
    unblock_assist_outward: float = 0.1  # the assist steers along the edge plus this much of the outward normal
    unblock_assist_clearance: float = 0.05  # the assist's path keeps this far off the edge [m]
    unblock_assist_hold: float = 1.0  # the assist stays on (its side too) this long after its last step [s]
    unblock_assist_weight: Tuple[float, float] = (1.0, 1.0)  # the assist's QP objective diag(w_v, w_w)
    # the robot's footprint: circles (offset along the heading [m], radius [m]); the default is the point robot,
    # whose obstacles' radii carry the robot's size (mbcbf.footprint)
    footprint: Footprint = POINT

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
        for name in ("input_weight", "unblock_assist_weight"):  # QP objectives diag(w_v, w_w)
            value = getattr(self, name)
            try:
                weight = tuple(float(w) for w in value)
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be 2 numbers [w_v, w_w]; got {value!r}") from None
            if len(weight) != 2 or not all(math.isfinite(w) and w > 0 for w in weight):
                raise ValueError(f"{name} must be 2 finite numbers > 0; got {value!r}")
            object.__setattr__(self, name, weight)
        if not isinstance(self.unblock, bool):
            raise TypeError(f"unblock must be true or false; got {self.unblock!r}")
        for name in ("unblock_horizon", "unblock_v_min", "unblock_w_min", "unblock_heading_scale", "unblock_progress",
                     "unblock_margin", "unblock_hold", "unblock_assist_gain", "unblock_assist_outward",
                     "unblock_assist_hold"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number; got {value!r}")
            if value < 0 or (name == "unblock_horizon" and value == 0):
                raise ValueError(f"{name} must be {'> 0' if name == 'unblock_horizon' else '>= 0'}; got {value!r}")
        value = self.unblock_assist_clearance
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (0 < value < math.inf):
            raise ValueError(f"unblock_assist_clearance must be finite and > 0; got {value!r}")
        if not isinstance(self.footprint, Footprint):  # YAML: a list of [offset, radius] pairs
            object.__setattr__(self, "footprint", Footprint(_pairs(self.footprint)))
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

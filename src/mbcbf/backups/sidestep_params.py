"""k_b4's tunables in the kernels' parameter vector, and the constants its kernels share (mbcbf.backups.sidestep,
mbcbf.backups.sidestep_candidates); the values come from config/default.yaml, filter.sidestep
(mbcbf.config.SidestepConfig.kernel_values)."""
from numba import njit

from ..obstacles import N_BASE_PARAMS, n_circles

# Defaults of the tunables (mbcbf.config.SidestepConfig, config/default.yaml filter.sidestep, which the filter
# appends to the kernels' parameters after the footprint; these apply to a vector without them, e.g. in tests):
# v_s / v_max, sin(beta), h_t [m], delta [m], eps_h [m], eps_c, b, ahead (1: step aside driving forward; 0: away)
DEFAULTS = (1.0, 0.5, 0.03, 0.2, 0.05, 0.1, 0.05, 1.0)
EPS_W = 0.1  # tanh smoothing of the turn (as the paper's eps for its backups' turns)
# far_clearance's t_s = tanh(h_s / eps_h) is exactly 1.0 (and its derivative 0) in double precision from h_s / eps_h
# ~ 19.06 on: static structure farther than this many eps_h cannot change k_b4's input (candidates)
SATURATED = 20.0
CANDIDATE_SLACK = 1e-6  # [m]: round-off allowance of candidates' ray tests


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def tunables(params):
    """(v_s / v_max, sin(beta), h_t, delta, eps_h, eps_c, b, ahead) from after the footprint in ``params``, or
    DEFAULTS."""
    at = N_BASE_PARAMS + 1 + 2 * n_circles(params) if params.shape[0] > N_BASE_PARAMS else N_BASE_PARAMS
    if params.shape[0] >= at + 8:
        return (params[at], params[at + 1], params[at + 2], params[at + 3], params[at + 4], params[at + 5],
                params[at + 6], params[at + 7])
    return DEFAULTS

# Safety-filter parameters (mbcbf.FilterConfig). Loaded by the filter node and the CLI.
filter:
  v_max: 1.0            # |v| bound [m/s]; the backup controllers drive at this speed
  w_max: 1.5            # |w| bound [rad/s]
  eps: 0.1              # tanh smoothing of the backup controllers (paper's epsilon)
  horizon: 3.0          # T [s]: length of each backup flow
  n_samples: 60         # N_tau: flow constraints at tau_i = i T / N_tau, i = 0..N_tau
  alpha: 1.0            # class-K gain of the flow constraints, alpha(h) = alpha * h [1/s]
  alpha_b: 1.0          # class-K gain of the terminal backup-set constraint [1/s]
  membership_tol: 1.0e-4  # x counts as in C_E when min h >= -tol and h_b >= -tol [m]
  osqp_eps: 1.0e-3      # OSQP eps_abs = eps_rel: enough to find the active set, then polished exactly
  osqp_eps_refine: 1.0e-7  # OSQP tolerance of the re-solve when the exact polish cannot certify
  osqp_max_iter: 4000   # OSQP iteration cap per solve

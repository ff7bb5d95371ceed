# One safety-filter step.
Header header
float64 h                  # h(x) = min over obstacles of |p - p_o| - R_o [m]
float64 tanh_h             # tanh(h(x)), the dial value in [-1, 1]
int8 active_backup         # backup controller actually used (index into the backups)
int8 requested_backup      # backup controller requested by the intention node or the driver
bool[] in_backup_set       # per backup: is x in its C_E
float64[] min_h_flow       # per backup: min h along its backup flow [m]
float64[] terminal_h_b     # per backup: h_b at the end of its flow
string qp_status           # OSQP status of the QP used, "<fallback>: <status>" or the fallback rule (mbcbf.reasons.Fallback); "" on a stop
bool fallback              # true when the requested backup could not be used as asked (never a stop)
uint16 n_active            # number of active QP constraints
float64 intervention       # |u - u_des|
float64 solve_time         # wall time of the whole filter step [s]
geometry_msgs/Twist u_des  # the driver's command
geometry_msgs/Twist u      # the safe command
string stop_reason         # '' while the filter runs; else why it commands u = 0 (mbcbf.reasons.StopReason[: detail])

# Driver-intention estimator (mbcbf.intention.IntentConfig). Read by `mbcbf intent ...`, the "learned"
# selector's training and the intention node. Paper, section "Intention Estimation".

# gamma_t, the 12 features of one step: [x, y, z, theta, xdot, ydot, zdot, thetadot, v_des, w_des, h(x), h(x_g)].
# h(x_g): x_g = u_des held for the filter's filter.unblock.horizon (config/default.yaml: the one x_g horizon, not set
# here); a model file records the horizon it was trained with, and a model trained with another one is refused.
features:
  frame: robot            # "robot": the nearest obstacle seen from the robot (R(-theta) (p_o - p), its bearing, the
                          # relative velocity in the robot's axes): invariant to the world frame, so a model trained
                          # in one place and heading works in any other; "obstacle": x, y (and xdot, ydot) relative
                          # to the nearest obstacle in world axes; "inertial": as measured (the paper)
  h_clip: 10.0            # h(x) and h(x_g) are clipped to at most this [m]; without obstacles both equal it
  obstacle_point: edge    # robot frame: x, y of the nearest obstacle's nearest "edge" point (the same for a small and
                          # a big obstacle at the same gap h and bearing; held-out families 94.6 % vs 93.9 % with
                          # "centre", the paper's, on the development families) or of its "centre"
  commands: none          # "history": the slots z, ydot, zdot (constant for a planar robot, so masked) carry what
                          # the driver's commands did before this step (mbcbf.intention.commands; issue 22):
                          # v_hold = v_des at the last non-zero command (a deadman pause keeps the speed let go at),
                          # w_low, v_low = w_des, v_des low-passed; "none": as measured. A model file records the
                          # setting it was trained with. "history" measured no better on held-out styles (82.32 vs
                          # 82.30 %; docs/intention.md, "Command history"), so the shipped model is trained without
  w_tau: 1.0              # [s] time constant of w_low: a tap cycle (0.3-0.6 s in the population) is averaged out
  v_tau: 2.0              # [s] time constant of v_low: the speed habit over the last seconds (the window is 1.5 s)

# Windows and labels.
dataset:
  rate: 10.0              # feature rate [Hz]: gamma_t is computed on this grid at the odometry messages
  window: 15              # H + 1 steps per window: 1.5 s at 10 Hz (the paper: 0.75 s at 20 Hz; the longer window
                          # sees how a maneuver began, e.g. the U-turn before driving back to stop near the cone,
                          # at the same LSTM cost per step)
  stride: 1               # feature steps between the ends of consecutive windows
  latency: 0.0            # labels are shifted back in time by this much [s] on top of the next-step label (the
                          # window ending at t is labelled with the backup chosen at t + 1/rate). The paper shifts
                          # them to cover the time until the QP has solved for the new backup; here that is the
                          # LSTM step (~0.5 ms), the wait for the next 50 Hz odometry message (<= 20 ms) and the
                          # filter's step (p99 5.5 ms, `python -m mbcbf.ros.bench`): under 0.03 s, less than the
                          # 0.1 s the next-step label already looks ahead. 0.1 (used before 2026-12-14) labelled
                          # 0.2 s ahead: windows that no driver's motion could explain yet
  val_fraction: 0.2       # fraction of the EPISODES held out for validation (split by episode, never by window)
  seed: 0                 # seed of that split
  min_val_episodes: 5     # fewer validation episodes than this -> a warning (its accuracy says little)

# LSTM-DNN (paper's parameters).
model:
  n_features: 12          # size of gamma_t
  hidden: 100             # LSTM hidden units
  layers: 2               # LSTM layers
  lstm_dropout: 0.1       # dropout between the LSTM layers
  decoder: [50, 25]       # DNN decoder hidden layers (ReLU)
  decoder_dropout: 0.2    # dropout after each decoder hidden layer
  n_backups: 3            # m_k outputs (sigmoid rewards R_i), one per backup controller

# Training: softmax cross-entropy on the logits, Adam, stepped learning rate.
training:
  epochs: 30
  batch_size: 256
  lr: 2.0e-3              # Adam's initial learning rate
  lr_step: 10             # epochs between learning-rate steps
  lr_gamma: 0.5           # learning-rate factor at each step
  weight_decay: 0.0       # Adam's L2 penalty
  seed: 0                 # torch seed (weights, dropout, batch order)
  threads: 1              # torch threads while training (2 threads ran slower on the shared 2-core CI machine)
  patience: 6             # early stopping: stop after this many epochs without a lower validation loss (0: off);
                          # the weights of the best epoch are kept either way
  input_noise: 0.0        # std of Gaussian noise added to every normalised training feature (0.1 and 0.25 were tried
                          # for the noisy-delay family: no gain on the held-out families)
  time_stretch: 1.0       # K > 1: half the training windows (drawn anew each epoch) replayed slowed by k ~ U(1, K),
                          # as a slower driver in a slower world would give them (mbcbf.intention.training.train.
                          # _Stretch; needs frame robot, obstacle_point edge); 1: off. K = 1.3 and 1.6 measured no
                          # better on held-out styles (85.74 / 86.54 vs 86.42 %; docs/intention.md, "slow motion")
  mirror: true            # flip each training window in y (y, theta, ydot, thetadot, w_des negated) with
                          # probability 1/2 each epoch: the mirror is an exact symmetry of the task and its labels

# Run time: kappa(t+1) = argmax R, with optional hysteresis.
predictor:
  hysteresis: 0.0         # switch from kappa to j only when R_j - R_kappa exceeds this
  hold_steps: 1           # ... on this many consecutive feature steps
  initial: 0              # kappa(t_0): the backup the filter starts with (and requested until the buffer holds H + 1
                          # steps when warmup is "initial")
  warmup: least-intervention  # until the buffer holds H + 1 steps (1.5 s) request "least-intervention" or the
                          # "initial" backup. least-intervention: on 13 families x 10 scenarios (issue 22,
                          # docs/simulation.md) it cut the integrated intervention by 0.03-0.84 s in 10 of them, no
                          # driver metric worse than "initial" except 1-3 more backup switches per episode where the
                          # driver starts with a stop or a reverse
  defer_below: 0.51       # when the model is unsure -- its top softmax probability is below this -- request
                          # "least-intervention" instead of its argmax (0: never defer, the behaviour before issue 22).
                          # Chosen on the model's VALIDATION windows by mbcbf.intention.calibration.choose_threshold
                          # (the highest threshold whose deferred windows are mostly wrong, <= 20 % deferred), which
                          # `mbcbf intent train` prints and writes in the card: 0.51 for the shipped model (0.8 % of
                          # its validation windows deferred, 50.0 % of them right; 0.54 and 0.57 for the two models
                          # before it). Closed loop (2026-12-24, 13 families x 30 scenarios, docs/simulation.md): at 0.51
                          # 0.1 % of the steps defer and no driver metric differs from 0 (never); 0.7 and 0.9 trade
                          # slow-into-cone's time to goal (+0.05, +0.08 s) for its smoothness; kept at 0.51.
                          # For a model trained on the base family alone, `mbcbf intent dataset --source validation`
                          # regenerates its validation windows; docs/intention.md#deferring-when-unsure

# Synthetic training data: family "base" of mbcbf.intention.training.data_families (random scenarios with their scripted drivers,
# and random plans of the scripted pad driver); labels = the driver's intention.
simdata:
  episodes: 420           # number of episodes (about 26k training windows)
  seed: 1000              # episode i uses seed + i (geometry, driver noise); `mbcbf eval` uses seeds 0..n-1
  duration: 15.0          # cap on a random-scenario episode [s]; they also end at the goal (plans run their legs)
  labels: driver          # the simulated button: "driver" = the intention's backup (mbcbf.sim.drivers LABELS);
                          # "hindsight" = mbcbf.sim.labels' hindsight label (about 5x slower to generate)
  kinds:                  # per cycle (interleaved): random-scenario kind, or "plan" (5 random legs of the scripted pad
    pass-left: 1          # driver round one cone, as launch/collect.launch drives); moving-obstacle and go-around
    pass-right: 1         # are left out: they are the held-out families "moving" and "two-obstacles"
    change-mind: 2
    approach-and-stop: 10
    reverse-away: 12
    plan: 3

# The driver-style population (family "population" of mbcbf.intention.training.styles; issue 22): the ranges and
# shares from which one mbcbf.sim.driver_styles.DriverStyle is drawn per episode (`mbcbf intent dataset --source
# families --families population`). A data set records them, so a model's episodes regenerate from its own ranges
# (a data set made before the record was drawn from mbcbf.intention.population.LEGACY: reaction 0.1-0.4 s, pauses
# 0.03-0.1 /s of 0.3-0.8 s, presses -0.3..+0.3 s, no exclusion; otherwise as here). These are the shipped model's
# (2026-12-23, session 9): held-out styles 86.42 % against 82.30 % for the LEGACY-trained model, held-out families
# 95.13 % against 95.41 % (interval across 0). With speed 0.4-1.0 too: styles +3.6, families -2.3 points (beyond
# the interval), not shipped; docs/intention.md, "Population ranges as data".
population:
  p_pulse: 0.3              # share of drivers who tap the stick (pulse steering); the rest steer continuously
  pulse_period: [0.3, 0.6]  # [s] one tap cycle
  w_pulse: [0.8, 1.2]       # [rad/s] the turn rate of a tap (the held-out tapper's 1.5 lies outside)
  delay: [0.1, 0.5]         # [s] reaction time (the range issue 22 asks for)
  speed: [0.6, 0.9]         # [m/s] habitual speed (the hesitant's 0.5 and the brisk's 1.0, and the held-out
                            # families slow and fast, lie outside)
  p_pauses: 0.4             # share of drivers who let go of the deadman now and then
  pause_rate: [0.03, 0.25]  # [1/s] their pauses (a Poisson process)
  pause_length: [0.3, 1.2]  # [s] each pause
  label_lag: [-0.6, 0.6]    # [s] the label press against the motion: > 0 late, < 0 early
  p_arrival: 0.3            # share of drivers whose plan legs end on arrival
  dwell: [0.5, 1.5]         # [s] how long they hold still after arriving
  noise: [0.5, 1.5]         # factor on the driver's command noise
  exclusion: 0.3            # a draw closer than this to a held-out style is drawn again, so that their combinations
                            # are never drawn (styles.style_distance: each parameter's difference over its range's
                            # width, Euclidean over the parameters of the habits both have; inf when a habit --
                            # steering kind, pauses, arrival-ended legs -- differs). 0: never

# Evaluation by held-out family (`mbcbf intent dataset --source families`; mbcbf.intention.training.data_families).
families:
  names: held-out         # "held-out" (all but base), "all", or a comma-separated list of family names
  episodes: 48            # episodes per family (16 left a family's accuracy uncertain by several points: each
                          # family's plan episodes hold most of its windows)
  seed: 50000             # episode i of a family uses seed + i (never a training seed)
  duration: 15.0          # cap on a random-scenario episode [s]

# The late-label check of a recorded data set (`mbcbf intent dataset --source bags` reports it;
# mbcbf.intention.training.dataset.late_labels): a press that comes well after the motion it labels began.
label_check:
  v_move: 0.15            # the driver's |v_des| at or above this is "forward" or "reverse", below it "still" [m/s]
  smooth: 0.3             # v_des is averaged over this long (centred) before it is classed [s]
  max_lag: 1.0            # a press more than this long after its motion began is flagged as late [s]
  motion: [forward, still, reverse]   # the motion each backup's label means: k_b0 drive on, k_b1 stop near,
                                      # k_b2 back away

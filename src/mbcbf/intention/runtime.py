"""The one run-time path of the intention estimator (no rospy): inputs -> gamma_t -> R -> request.

Who uses it, with the same inputs:

- ``IntentionEstimator``: the simulator's "learned" selector (mbcbf.intention.training.selector) and
  nodes/intention_node, a thin adapter that hands it the messages and publishes the request;
- ``FeatureStream`` alone: the training data, synthetic (mbcbf.intention.training.simdata) and from
  rosbags (mbcbf.intention.training.bags replays a bag's messages in record order, as the node receives them).

The inputs are those of a robot:

- odometry as nav_msgs/Odometry carries it: position (3,), orientation quaternion (fields x, y, z,
  w) and the twist (linear (3,), angular (3,)) in the child (body) frame.  :func:`odometry_inputs`
  turns them into base_link's pose and world velocity with the filter's own function
  (mbcbf.ros.frames.BaseInImu, base_in_imu applied), for the node, the bags and the simulator.
  The simulator reports what its odometry would: the true state's pose and the velocity the robot
  holds (the last safe command, as nodes/sim_robot's twist), through :func:`sim_odometry`, which
  builds the same quaternion the ROS robot publishes;
- the driver's command u_des with its time; one older than ``cmd_timeout`` counts as zero (stale
  input means stop);
- the obstacles with their time, moved on at their velocity to the odometry's time.

The request is kappa; a backup that blocks the driver is the Supervisor's anti-blocking law's
business (core, the same in the simulator and on the robot).

Feature grid: a feature step is due at the first odometry time >= t_next - 1 us, and t_next advances
by 1 / rate (it restarts at t when the caller fell behind), whatever the odometry's rate.
"""
import math
from collections import namedtuple
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from ..geometry import quaternion_from_yaw
from ..obstacles import Obstacle
from ..ros.frames import IDENTITY, BaseInImu, base_odometry
from .calibration import top_probability
from .commands import CommandHistory
from .config import FeatureConfig, PredictorConfig
from .features import features
from .model import IntentModel
from .predictor import Predictor

Quaternion = namedtuple("Quaternion", "x y z w")
GRID_TOL = 1e-6  # [s] a step this close before the grid point counts as on it (ROS stamps are cut to 1 ns)
LEAST_INTERVENTION = "least-intervention"  # mbcbf.supervisor's request name (not imported: the node stays light)
Request = Union[int, str]  # a backup index (the estimator requests kappa)


def odometry_inputs(position, orientation, linear, angular, base: BaseInImu = IDENTITY
                    ) -> Tuple[np.ndarray, np.ndarray]:
    """(pose [x, y, z, theta] (4,), world velocity [xdot, ydot, zdot, thetadot] (4,)) of base_link.

    position (3,); orientation: a quaternion with fields x, y, z, w; linear, angular (3,): the twist
    in the body (child) frame; ``base``: the pose of base_link in that frame (mbcbf.ros.frames, the
    filter's own conversion).  ValueError on a zero or non-finite quaternion or non-finite numbers.
    """
    return base.odometry(position, orientation, linear, angular)


def odometry_msg_inputs(msg, base: BaseInImu = IDENTITY) -> Tuple[np.ndarray, np.ndarray]:
    """odometry_inputs of a nav_msgs/Odometry (any object laid out like one; no ROS import):
    mbcbf.ros.frames.base_odometry, the one pose every node uses."""
    return base_odometry(msg, base)


def sim_odometry(state, u) -> Tuple[np.ndarray, np.ndarray]:
    """odometry_inputs of the simulated robot at state [x, y, theta] holding u = [v, w] (its odometry twist)."""
    return odometry_inputs((state[0], state[1], 0.0), Quaternion(*quaternion_from_yaw(float(state[2]))),
                           (float(u[0]), 0.0, 0.0), (0.0, 0.0, float(u[1])))


class FeatureStream:
    """The latest command and obstacles; ``odometry(t, pose, velocity)`` gives gamma_t when a step is due."""

    def __init__(self, config: FeatureConfig, rate: float, cmd_timeout: float = 0.5):
        if not (rate > 0 and math.isfinite(rate)) or not (cmd_timeout >= 0 and math.isfinite(cmd_timeout)):
            raise ValueError(f"FeatureStream needs rate > 0 and cmd_timeout >= 0; got {rate!r}, {cmd_timeout!r}")
        self.config, self.period, self.cmd_timeout = config, 1.0 / rate, cmd_timeout
        self.history = CommandHistory(config.w_tau, config.v_tau) if config.commands == "history" else None
        self.reset()

    def reset(self) -> None:
        if self.history is not None:
            self.history.reset()
        self._u, self._t_cmd = np.zeros(2), -math.inf
        self._obstacles: List[Obstacle] = []
        self._t_obs: Optional[float] = None
        self._t_next: Optional[float] = None

    @property
    def ready(self) -> bool:
        """Whether a command and an obstacle list have been seen (training data start there)."""
        return self._t_obs is not None and self._t_cmd > -math.inf

    def command(self, t: float, u_des) -> None:
        u = np.asarray(u_des, dtype=float).reshape(-1)
        if u.shape != (2,) or not np.all(np.isfinite(u)):
            raise ValueError(f"u_des must be 2 finite numbers; got {u_des!r}")
        self._u, self._t_cmd = u, float(t)

    def obstacles(self, t: float, obstacles: Sequence[Obstacle]) -> None:
        self._obstacles, self._t_obs = list(obstacles), float(t)

    def command_at(self, t: float) -> np.ndarray:
        return self._u if t - self._t_cmd <= self.cmd_timeout else np.zeros(2)

    def obstacles_at(self, t: float) -> List[Obstacle]:
        return [o.at(t - self._t_obs) for o in self._obstacles] if self._t_obs is not None else []

    def due(self, t: float) -> bool:
        return self._t_next is None or t >= self._t_next - GRID_TOL

    def odometry(self, t: float, pose, velocity) -> Optional[np.ndarray]:
        """gamma_t (12,) when a feature step is due at t [s], else None."""
        if not self.due(t):
            return None
        nxt = t + self.period if self._t_next is None else self._t_next + self.period
        self._t_next = nxt if nxt > t + GRID_TOL else t + self.period  # fell behind: restart the grid at t
        u = self.command_at(t)
        history = None if self.history is None else self.history.update(t, u)  # on the feature grid only
        return features(pose, velocity, u, self.obstacles_at(t), self.config, history)


class IntentionEstimator:
    """FeatureStream + Predictor (buffer, LSTM-DNN, switching law kappa = argmax R).

    Feed it ``command`` and ``obstacles`` as they come; ``odometry(t, pose,
    velocity)`` returns the new request on a feature step (else None); ``request`` holds the
    latest one (the warm-up request before the first full window).  When the model is unsure -- its
    top softmax probability (mbcbf.intention.calibration) is below ``predictor.defer_below`` -- the
    request is least intervention instead of kappa (the switching law still runs on R).
    """

    def __init__(self, model: IntentModel, predictor: PredictorConfig = PredictorConfig(), cmd_timeout: float = 0.5):
        self.model = model
        self.stream = FeatureStream(model.features, model.dataset.rate, cmd_timeout)
        self.predictor = Predictor(model, predictor)
        self.initial = predictor.initial
        # until the window is full: the initial backup, or least intervention (predictor.warmup)
        self.warmup_request: Request = LEAST_INTERVENTION if predictor.warmup == LEAST_INTERVENTION else self.initial
        self.defer_below = predictor.defer_below
        self.reset()

    def reset(self) -> None:
        self.stream.reset()
        self.predictor.reset()
        self.gamma: Optional[np.ndarray] = None
        self.confidence: Optional[float] = None  # top softmax probability of the last full window
        self.request: Request = self.warmup_request

    @property
    def rewards(self) -> Optional[np.ndarray]:
        """R of the last full window (None until the buffer is full)."""
        return self.predictor.rewards

    @property
    def kappa(self) -> int:
        """argmax R through the switching law (the request)."""
        return self.predictor.choice

    def command(self, t: float, u_des) -> None:
        self.stream.command(t, u_des)

    def obstacles(self, t: float, obstacles: Sequence[Obstacle]) -> None:
        self.stream.obstacles(t, obstacles)

    def odometry(self, t: float, pose, velocity) -> Optional[Request]:
        gamma = self.stream.odometry(t, pose, velocity)
        if gamma is None:
            return None
        self.gamma = gamma
        kappa = self.predictor.push(gamma)
        # kappa only: a backup that blocks the driver is handled by the supervisor's anti-blocking law
        rewards = self.predictor.rewards
        if rewards is None:
            self.request = self.warmup_request
            return self.request
        self.confidence = top_probability(rewards)
        # unsure (top softmax probability below predictor.defer_below; 0 = never): least intervention
        self.request = LEAST_INTERVENTION if self.confidence < self.defer_below else kappa
        return self.request

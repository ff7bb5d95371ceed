"""The simulated robot's integrator (nodes/sim_robot): the exact unicycle step (no rospy)."""
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SimRobotConfig:
    """Params of nodes/sim_robot (config/robot.yaml, section sim_robot)."""

    rate: float = 50.0  # integration and odometry rate [Hz]
    x0: float = 0.0  # initial pose [m, m, rad]
    y0: float = 0.0
    theta0: float = 0.0
    cmd_timeout: float = 0.5  # no drive command for this long -> the robot stops (comms lost) [s]
    angular_sign: float = 1.0  # the drive computer's yaw convention; must match the bridge's
    frame_id: str = "global"  # odometry frame (as OpenVINS)
    child_frame_id: str = "base_link"

    def __post_init__(self):
        for name in ("rate", "cmd_timeout"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"SimRobotConfig.{name} must be a finite number > 0; got {value!r}")
        for name in ("x0", "y0", "theta0"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"SimRobotConfig.{name} must be finite; got {getattr(self, name)!r}")
        if self.angular_sign not in (1, -1):
            raise ValueError(f"SimRobotConfig.angular_sign must be 1 or -1; got {self.angular_sign!r}")


def unicycle_step(state, u, dt: float) -> np.ndarray:
    """x' = [v cos(theta), v sin(theta), w] integrated exactly over dt for constant u, shape (3,)."""
    x, y, th = (float(s) for s in state)
    v, w = float(u[0]), float(u[1])
    th1 = th + w * dt
    if abs(w * dt) < 1e-9:
        c = 0.5 * (th + th1)
        return np.array([x + v * dt * math.cos(c), y + v * dt * math.sin(c), th1])
    return np.array([x + v / w * (math.sin(th1) - math.sin(th)), y - v / w * (math.cos(th1) - math.cos(th)), th1])

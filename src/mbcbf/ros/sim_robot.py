"""Params of the simulated robot (nodes/sim_robot); it integrates with mbcbf.plant.unicycle_step (no rospy)."""
import math
from dataclasses import dataclass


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


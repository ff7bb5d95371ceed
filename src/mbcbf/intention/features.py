"""The per-step feature vector gamma_t of the intention estimator (paper, "Intention Estimation").

gamma_t, shape (12,), in this order (``FEATURE_NAMES``):

    [x, y, z, theta, xdot, ydot, zdot, thetadot, v_des, w_des, h(x), h(x_g)]

- position [x, y, z, theta] and velocity [xdot, ydot, zdot, thetadot], in one of three frames:

  - ``frame="robot"`` (default): invariant to the world frame (any rotation and translation of the
    whole scene gives the same gamma).  x, y are the nearest obstacle's centre seen from the robot
    (for a wall, a segment, the nearest point of the segment: mbcbf.obstacles.nearest_point),
    R(-theta) (p_o - p) (ahead > 0, left > 0), clipped to length <= ``h_clip``; theta is its bearing
    atan2(y, x); xdot, ydot the robot's own velocity in its axes, R(-theta) pdot (forward, left; an
    obstacle's motion enters through h(x_g), which moves it on, and through x, y over the window, so
    that a moving obstacle looks like a static one that shifts).  Without obstacles the obstacle
    counts as ``h_clip`` straight ahead.  With ``obstacle_point="edge"`` (config/intention.yaml) x, y
    are those of the nearest point of its edge instead, (1 - R/|d|) R(-theta) d, the same for a small
    and a big obstacle at the same gap h and bearing (the robot itself when inside; theta stays the
    centre's bearing).  z is 0 (the obstacles are vertical cylinders, so the odometry's height is only
    an offset of the world frame) and zdot the world's vertical speed;
  - ``frame="obstacle"``: x, y relative to the centre of the nearest obstacle and xdot, ydot relative
    to its velocity, in the world's axes (invariant to translations only);
  - ``frame="inertial"``: as measured (the paper);

  theta is wrapped to (-pi, pi];
- the driver's command u_des = [v, w];
- h(x) = min_j dist(p, obstacle_j) - R_j (|p - p_oj| - R_j for a disc), and h(x_g) at the
  intermediate goal x_g (mbcbf.plant.intermediate_goal, the filter's x_g): u_des held constant along the
  unicycle for ``goal_horizon`` = T_g seconds (config/default.yaml filter.unblock.horizon; a model file records
  the one it was trained with), against the obstacles moved on by the same time.  Both are clipped to
  <= ``h_clip``; without obstacles they equal ``h_clip`` and the relative position/velocity are
  those of the robot itself.

With ``commands: history`` (config/intention.yaml) the slots z, ydot, zdot, constant for a planar robot,
carry what the driver's commands did before this step instead (mbcbf.intention.commands: v_hold, w_low,
v_low), which the caller's CommandHistory gives (FeatureStream keeps one).

The mirror y -> -y (with w -> -w) is an exact symmetry of the task and of its labels: in every
frame it flips the sign of y, theta, ydot, thetadot and w_des (``MIRROR_SIGN``, :func:`mirror`);
training uses it as augmentation.

Training (mbcbf.intention.training.dataset, .bags) and run time (the intention node, the "learned" selector)
all call :func:`features` once per step, through mbcbf.intention.runtime.FeatureStream.
"""
import math
from typing import Optional, Sequence

import numpy as np

from ..geometry import wrap_angle
from ..obstacles import NearestPoint, Obstacle, barrier, nearest_point, pack
from ..plant import intermediate_goal
from .commands import SLOTS
from .config import FeatureConfig

FEATURE_NAMES = ("x", "y", "z", "theta", "xdot", "ydot", "zdot", "thetadot", "v_des", "w_des", "h", "h_goal")
N_FEATURES = len(FEATURE_NAMES)
MIRROR_SIGN = np.array([1, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1, 1], dtype=float)  # gamma of the scene mirrored in y


def velocity_from_command(state, u) -> np.ndarray:
    """World-frame [xdot, ydot, zdot, thetadot] of the unicycle at state [x, y, theta] under u = [v, w], shape (4,)."""
    th = float(state[2])
    return np.array([u[0] * math.cos(th), u[0] * math.sin(th), 0.0, u[1]])


def _check(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float).reshape(-1)
    if arr.shape != (size,):
        raise ValueError(f"{name} must have {size} elements; got shape {np.shape(value)}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite; got {arr}")
    return arr


def features(pose, velocity, u_des, obstacles: Sequence[Obstacle],
             config: FeatureConfig = FeatureConfig(), history: Optional[Sequence[float]] = None) -> np.ndarray:
    """gamma_t, shape (12,), from pose [x, y, z, theta] (4,), world-frame velocity (4,), u_des (2,).

    ``obstacles`` are the obstacles at the time of the step.  With ``config.commands == "history"``,
    ``history`` = (v_hold, w_low, v_low) of mbcbf.intention.commands.CommandHistory after this step's command
    goes into the slots z, ydot, zdot (ValueError without it).
    """
    pose = _check("pose", pose, 4)
    vel = _check("velocity", velocity, 4)
    u = _check("u_des", u_des, 2)
    T = config.goal_horizon
    x_g = intermediate_goal(pose[[0, 1, 3]], u, T)  # the driver's intermediate goal (the filter's x_g)
    obs = pack(obstacles)
    near = nearest_point(pose[:2], obs)  # h(x) = min_j dist(p, obstacle_j) - R_j, the point robot
    h = math.inf if near is None else near.h
    h_g = barrier(x_g, obs, T)  # at x_g, against the obstacles moved on by T
    g = np.empty(N_FEATURES)
    g[:4], g[4:8], g[8:10] = pose, vel, u
    g[3] = wrap_angle(pose[3])
    if config.frame == "robot":
        _robot_frame(g, pose, vel, near, config.h_clip, config.obstacle_point == "edge")
    elif near is not None and config.frame == "obstacle":
        g[0], g[1] = pose[0] - near.point[0], pose[1] - near.point[1]
        g[4], g[5] = vel[0] - near.velocity[0], vel[1] - near.velocity[1]
    g[10], g[11] = min(h, config.h_clip), min(h_g, config.h_clip)
    if config.commands == "history":
        if history is None:
            raise ValueError("features with commands: history need the command history (v_hold, w_low, v_low) "
                             "of mbcbf.intention.commands.CommandHistory")
        g[[SLOTS["v_hold"], SLOTS["w_low"], SLOTS["v_low"]]] = _check("history", history, 3)
    return g


def _robot_frame(g: np.ndarray, pose: np.ndarray, vel: np.ndarray, near: Optional[NearestPoint], clip: float,
                 edge: bool = False) -> None:
    """g[0], g[1], g[3], g[4], g[5] in the robot's heading frame (see the module docstring)."""
    c, s = math.cos(pose[3]), math.sin(pose[3])
    k = 1.0
    if near is None:
        dx, dy = clip * c, clip * s
    else:
        dx, dy = near.point[0] - pose[0], near.point[1] - pose[1]
        d = math.hypot(dx, dy)
        if edge and d > 0.0:  # the nearest point of its edge (the robot itself when inside)
            k = max(d - near.clearance, 0.0) / d
            d *= k
        if d > clip:
            k *= clip / d
    bx, by = c * dx + s * dy, -s * dx + c * dy  # R(-theta) (p_o - p)
    g[0], g[1] = k * bx, k * by
    g[2] = 0.0  # the obstacles are vertical cylinders: the odometry's height is a world-frame offset
    g[3] = math.atan2(by, bx)  # the bearing of the centre (defined on the edge too)
    g[4], g[5] = c * vel[0] + s * vel[1], -s * vel[0] + c * vel[1]  # R(-theta) pdot


def mirror(gamma: np.ndarray) -> np.ndarray:
    """gamma (..., 12) of the scene mirrored in y (y -> -y, w -> -w); theta stays in (-pi, pi]."""
    out = np.asarray(gamma) * MIRROR_SIGN.astype(np.asarray(gamma).dtype)
    th = out[..., 3]
    th[th <= -math.pi] = math.pi
    return out

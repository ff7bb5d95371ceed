"""The unicycle model of the tracked robot (paper, eq. uni_nom).

A model is one njit function ``dynamics(x, u, xdot, A, G)`` over the state x (shape (n,)) and
input u (shape (m,)) that fills, without allocating, xdot = f(x) + g(x) u (n,), A = d(f + g u)/dx
at fixed u (n, n) and G = g(x) (n, m).  A new model is a module with such a function and a
``Model`` record; the backup modules bind the model into their cached flow kernels.
"""
import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from numba import njit


@dataclass(frozen=True)
class Model:
    n: int  # state dimension
    m: int  # input dimension
    dynamics: Callable


@njit(cache=True, inline="always", error_model="numpy", fastmath=True)
def unicycle(x, u, xdot, A, G):
    """f = 0, g = [[cos, 0], [sin, 0], [0, 1]] (paper, eq. uni_nom)."""
    c, s = math.cos(x[2]), math.sin(x[2])
    xdot[0], xdot[1], xdot[2] = c * u[0], s * u[0], u[1]
    A[:] = 0.0
    A[0, 2] = -s * u[0]
    A[1, 2] = c * u[0]
    G[:] = 0.0
    G[0, 0], G[1, 0], G[2, 1] = c, s, 1.0


UNICYCLE = Model(n=3, m=2, dynamics=unicycle)


def unicycle_step(state, u, dt: float):
    """The exact unicycle flow over dt for a constant u = [v, w] from [x, y, theta], shape (3,).

    The one integrator of the plant shared by the simulator, the simulated ROS robot and the
    driver's intermediate goal x_g (intermediate_goal): a circular arc, or a straight
    line (midpoint heading, smooth as w -> 0) when |w dt| < 1e-9.
    """
    x, y, th = (float(s) for s in state[:3])
    v, w = float(u[0]), float(u[1])
    dth = w * dt
    if abs(dth) < 1e-9:
        mid = th + 0.5 * dth
        return np.array([x + v * dt * math.cos(mid), y + v * dt * math.sin(mid), th + dth])
    r = v / w
    return np.array([x + r * (math.sin(th + dth) - math.sin(th)),
                     y - r * (math.cos(th + dth) - math.cos(th)), th + dth])


def intermediate_goal(state, u_des, horizon: float):
    """The driver's intermediate goal x_g (the paper's): the pose [x, y, theta] reached from ``state`` holding
    u_des = [v, w] for ``horizon`` T_g [s] (unicycle_step).  The one x_g of the never-block law (mbcbf.unblock),
    the intention features' h(x_g) and the rviz markers; T_g is config/default.yaml's filter.unblock.horizon."""
    return unicycle_step(state, u_des, horizon)

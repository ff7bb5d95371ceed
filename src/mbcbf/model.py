"""The unicycle model of the tracked robot (paper, eq. uni_nom).

A model is one njit function ``dynamics(x, u, xdot, A, G)`` over the state x (shape (n,)) and
input u (shape (m,)) that fills, without allocating, xdot = f(x) + g(x) u (n,), A = d(f + g u)/dx
at fixed u (n, n) and G = g(x) (n, m).  A new model is a module with such a function and a
``Model`` record; the backup modules bind the model into their cached flow kernels.
"""
import math
from dataclasses import dataclass
from typing import Callable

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

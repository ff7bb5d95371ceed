"""Sanity of input values and times at the ROS edge (no rospy here).

NaN/inf is rejected by :mod:`.conversions`; finite but absurd values (a pose at 1e308 m, an obstacle
at 1e308 m/s) are no measurement either: :meth:`InputLimits.check` rejects them with ValueError, so
the node drops the message and logs it.  A header stamp ahead of the receipt time is clamped to it
(:func:`receipt_stamp`): an input is never younger than when it arrived, so a stamp in the future
cannot keep a frozen state fresh.
"""
import math
from dataclasses import dataclass
from typing import Sequence, Tuple

import numpy as np

from ..config import FromDict

# The kinds of input fault, each its own cause in the fault log (mbcbf.ros.faults.FaultLog): the first of
# each kind is logged at once, whatever came before it on the same topic.
NAN, OUT_OF_RANGE, BAD_RADIUS, BAD_QUATERNION, BAD_FRAME, MALFORMED, WRONG_TYPE, INVALID = (
    "NaN/inf", "out of range", "bad radius", "bad quaternion", "bad frame", "malformed", "wrong type", "invalid")


class BadInput(ValueError):
    """A ValueError that says its kind (NAN, OUT_OF_RANGE, ...): the fault log's cause."""

    def __init__(self, kind: str, text: str):
        super().__init__(text)
        self.kind = kind


def fault_kind(exc: BaseException) -> str:
    """The kind of an input fault: a BadInput's own, else INVALID (e.g. a segment of zero length)."""
    return getattr(exc, "kind", INVALID)


@dataclass(frozen=True)
class InputLimits(FromDict):
    """Bounds beyond which an input value is a fault (config/robot.yaml, ``input_limits``)."""

    max_position: float = 1.0e4  # |x|, |y| of a pose or an obstacle centre [m]
    max_speed: float = 20.0  # |(vx, vy)| of an obstacle [m/s]
    max_radius: float = 1.0e3  # obstacle radius [m]
    max_command: float = 100.0  # |v|, |w| of a desired command [m/s, rad/s] (sane ones are clipped to the bounds)
    future_tolerance: float = 0.05  # a stamp this far ahead of its receipt time is clamped silently [s]

    def __post_init__(self):
        for name in ("max_position", "max_speed", "max_radius", "max_command", "future_tolerance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"InputLimits.{name} must be a finite number > 0; got {value!r}")

    def check_pose(self, what: str, x: float, y: float):
        if not (abs(x) <= self.max_position and abs(y) <= self.max_position):
            raise BadInput(OUT_OF_RANGE, f"{what} position ({x!r}, {y!r}) is beyond max_position "
                                         f"{self.max_position} m")

    def check_command(self, what: str, u: Sequence[float]):
        if not all(abs(float(c)) <= self.max_command for c in u):
            raise BadInput(OUT_OF_RANGE, f"{what} {[float(c) for c in u]!r} is beyond max_command {self.max_command}")

    def check_obstacle(self, what: str, x: float, y: float, vx: float, vy: float, radius: float):
        self.check_pose(what, x, y)
        if not math.hypot(vx, vy) <= self.max_speed:
            raise BadInput(OUT_OF_RANGE, f"{what} speed ({vx!r}, {vy!r}) is beyond max_speed {self.max_speed} m/s")
        if not 0 < radius <= self.max_radius:
            raise BadInput(BAD_RADIUS, f"{what} radius {radius!r} is not in (0, max_radius {self.max_radius}] m")


    def check_discs(self, rows, what: str = "obstacle"):
        """Every disc of ``rows`` (n, 5) = [x, y, vx, vy, radius] at once (500 per array at 50 Hz); the first bad
        one raises BadInput as :meth:`check_obstacle` does, named ``what i`` (NAN first)."""
        rows = np.asarray(rows, dtype=float).reshape(-1, 5)
        finite = np.isfinite(rows).all(axis=1)
        if not finite.all():
            i = int(np.argmin(finite))
            raise BadInput(NAN, f"{what} {i} has NaN/inf: {rows[i].tolist()}")
        x, y, vx, vy, r = rows.T
        ok = (np.abs(x) <= self.max_position) & (np.abs(y) <= self.max_position) \
            & (np.hypot(vx, vy) <= self.max_speed) & (r > 0) & (r <= self.max_radius)
        if not ok.all():
            i = int(np.argmin(ok))
            self.check_obstacle(f"{what} {i}", *rows[i].tolist())

    def check_segments(self, rows, what: str = "segment"):
        """Every segment of ``rows`` (n, 5) = [x1, y1, x2, y2, margin] at once; the first bad one raises BadInput."""
        rows = np.asarray(rows, dtype=float).reshape(-1, 5)
        finite = np.isfinite(rows).all(axis=1)
        if not finite.all():
            i = int(np.argmin(finite))
            raise BadInput(NAN, f"{what} {i} has NaN/inf: {rows[i].tolist()}")
        ends = (np.abs(rows[:, :4]) <= self.max_position).all(axis=1)
        if not ends.all():
            i = int(np.argmin(ends))
            self.check_pose(f"{what} {i} end 1", rows[i, 0], rows[i, 1])
            self.check_pose(f"{what} {i} end 2", rows[i, 2], rows[i, 3])
        margin = (rows[:, 4] >= 0) & (rows[:, 4] <= self.max_radius)
        if not margin.all():
            i = int(np.argmin(margin))
            raise BadInput(BAD_RADIUS, f"{what} {i} margin {rows[i, 4]!r} is not in [0, max_radius "
                                       f"{self.max_radius}] m")


def receipt_stamp(stamp: float, received: float) -> Tuple[float, float]:
    """(min(stamp, received), how far the stamp was ahead of its receipt [s], >= 0)."""
    ahead = stamp - received
    return (received, ahead) if ahead > 0 else (stamp, 0.0)

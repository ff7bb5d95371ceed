"""The filter's obstacle sources: static obstacles plus the latest array of each publisher (no rospy).

docs/obstacle-sources.md: an array replaces only its own source's obstacles; a publisher not listed is
refused by name; silence is staleness (``timeout``); every source's discs move with their velocity from
its own stamp to the time asked.
"""
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..obstacles import OVX, OVY, OX, OX2, OY, OY2, Obstacle, pack
from .bridge import ANY_SOURCE, Refused


class ObstacleSources:
    """Static obstacles plus the latest array of each source, each moved from its own stamp to any time.

    ``sources`` are the publishers taken (``'*'``: any); ``timeout`` > 0 makes a source that has sent
    an array and then none for that long stale (0: never).  An array replaces only its own source's
    obstacles, and an empty one is a source that sees nothing, not a stale one.
    """

    def __init__(self, static_obstacles: Sequence = (), sources: Sequence[str] = (ANY_SOURCE,),
                 timeout: float = 0.0, required: Sequence[str] = ()):
        self.static = list(static_obstacles)
        self.sources, self.timeout, self.required = tuple(sources), float(timeout), tuple(required)
        # source -> (obstacles, indices of the moving ones, stamp, receipt time)
        self._latest: Dict[str, Tuple[list, List[int], float, float]] = {}
        # packed_at's caches, touched only by the thread that steps: source -> (its _latest entry, pack of it)
        self._packed: Dict[str, Tuple[tuple, np.ndarray]] = {}
        self._static_packed: Optional[Tuple[tuple, np.ndarray]] = None

    def allowed(self, source: Optional[str]) -> bool:
        """An in-process caller (None) always; a publisher when it is listed (or '*' is)."""
        return source is None or ANY_SOURCE in self.sources or source in self.sources

    def check(self, source: Optional[str]):
        """Refused, naming the publisher, unless ``source`` is allowed."""
        if not self.allowed(source):
            raise Refused(f"ObstacleArray from {source or 'an unknown publisher'!r} refused "
                          f"(obstacle_sources: {list(self.sources)})")

    def update(self, obstacles: Sequence, stamp: float, received: Optional[float] = None,
               source: Optional[str] = None):
        """``source``'s latest array (Refused when it is not a listed source); the others are untouched."""
        self.check(source)
        stamp, items = float(stamp), list(obstacles)
        moving = [i for i, o in enumerate(items) if isinstance(o, Obstacle) and (o.vx != 0.0 or o.vy != 0.0)]
        self._latest["" if source is None else source] = (items, moving, stamp,
                                                         stamp if received is None else float(received))

    def heard(self) -> List[str]:
        """The sources that have sent an array, in name order."""
        return sorted(self._latest)

    def stale(self, now: float) -> str:
        """Why the obstacles cannot be trusted at ``now`` ("" when they can): the stale source named."""
        if self.timeout <= 0:
            return ""
        missing = [s for s in self.required if s not in self._latest]
        if missing:
            return f"no array yet from {', '.join(missing)}"
        if not self._latest:
            return f"no array yet from any of {', '.join(self.sources)}"
        for source in self.heard():
            age = now - self._latest[source][3]
            if age > self.timeout:
                return f"{source or 'the in-process source'} silent for more than {self.timeout:g} s"
        return ""

    def at(self, t: float) -> list:
        """Static obstacles plus every source's obstacles moved with their velocity to time t [s]."""
        out = list(self.static)
        for source in self.heard():
            obstacles, moving, stamp, _ = self._latest[source]
            part = list(obstacles)  # still discs and segments are their own position at any time: no new objects
            for i in moving:
                part[i] = obstacles[i].at(t - stamp)
            out.extend(part)
        return out

    def packed_at(self, t: float) -> np.ndarray:
        """``pack(self.at(t))``, value for value, without packing every obstacle on every call: each source's
        array is packed once (on the first call after it arrived) and only its moving discs are moved, with
        Obstacle.at's arithmetic (x + vx dt).  TypeError on an object that is no Obstacle or Segment, as pack.
        For the stepping thread: update (the subscriber's) only swaps a source's entry, never this cache."""
        static = tuple(self.static)  # a public list: packed again whenever it changes
        if self._static_packed is None or self._static_packed[0] != static:
            self._static_packed = (static, pack(static))
        parts = [self._static_packed[1]]
        for source in self.heard():
            entry = self._latest[source]
            cached = self._packed.get(source)
            if cached is None or cached[0] is not entry:
                cached = self._packed[source] = (entry, pack(entry[0]))
            base, (_, moving, stamp, _) = cached[1], entry
            if moving:
                base = base.copy()
                dt = t - stamp
                for col, vel in ((OX, OVX), (OY, OVY), (OX2, OVX), (OY2, OVY)):
                    base[moving, col] = base[moving, col] + base[moving, vel] * dt
            parts.append(base)
        return np.concatenate(parts) if len(parts) > 1 else parts[0].copy()

"""Defined failure at the ROS edge: log each cause once, never let a callback raise (no rospy here).

A rospy.Timer callback that raises silently ends its timer thread (Debian's rospy has no try
around it), and with it, e.g., the stale-odometry stop.  :func:`guarded` wraps a callback so that
any exception runs the node's ``on_error`` (publish a stop) and is logged once per cause through a
:class:`FaultLog`; after shutdown a callback does nothing (no publish to a closed topic).
"""
import math
import time
import traceback
from typing import Callable, Dict, Hashable, Optional, Tuple

from .inputs import fault_kind


class FaultLog:
    """Rate-limited fault reports: a cause is logged the first time, then at most every ``every`` s.

    ``log`` is e.g. rospy.logerr; ``clock`` a monotonic clock [s].  A repeated report says how many
    were suppressed since the last line, so nothing is silent and nothing floods the log.
    """

    def __init__(self, log: Callable[[str], None], every: float = 10.0, clock: Callable[[], float] = time.monotonic):
        if not 0 < every < math.inf:
            raise ValueError(f"every must be a finite number > 0; got {every!r}")
        self.log, self.every, self.clock = log, float(every), clock
        self._seen: Dict[Hashable, Tuple[float, int]] = {}  # cause -> (time of the last line, suppressed)

    def report(self, cause: Hashable, text: str) -> bool:
        """Log ``text`` if ``cause`` is new or its last line is ``every`` s old; True when logged."""
        now = self.clock()
        last = self._seen.get(cause)
        if last is not None and now - last[0] < self.every:
            self._seen[cause] = (last[0], last[1] + 1)
            return False
        suppressed = f" ({last[1]} more since the last report)" if last is not None and last[1] else ""
        self._seen[cause] = (now, 0)
        self.log(text + suppressed)
        return True

    def seen(self, cause: Hashable) -> bool:
        return cause in self._seen

    def count(self, cause: Hashable) -> int:
        """Reports of ``cause`` suppressed since its last line (0 when unknown)."""
        return self._seen.get(cause, (0.0, 0))[1]


def report_dropped(faults: FaultLog, node: str, what: str, exc: BaseException, source: str = "") -> bool:
    """Log a dropped input: each kind of fault (``exc.kind``: NaN/inf, out of range, bad radius, ...) on
    each input is its own cause, so a new kind is named at once even while another repeats; repeats
    of a cause are counted and reported every ``faults.every`` s.  True when a line was logged."""
    kind = fault_kind(exc)
    where = f" from {source}" if source else ""
    article = "an" if what[:1].lower() in "aeiou" else "a"
    return faults.report(("dropped", what, kind), f"{node}: dropped {article} {what}{where} ({kind}): {exc}")


def cause_of(exc: BaseException) -> Tuple[str, str, int]:
    """An exception's cause: its type and the file and line that raised it (not its changing message)."""
    frames = traceback.extract_tb(exc.__traceback__)
    where = frames[-1] if frames else None
    return type(exc).__name__, where.filename if where else "", where.lineno if where else 0


def guarded(name: str, callback: Callable, faults: FaultLog, on_error: Optional[Callable[[], None]] = None,
            is_shutdown: Callable[[], bool] = lambda: False) -> Callable:
    """``callback`` that never raises: after shutdown it does nothing; an exception runs ``on_error``.

    The first exception of each cause is logged with its traceback, later ones rate-limited.  An
    exception raised while shutting down (a publish to a closed topic) is ignored.
    """
    def wrapper(*args):
        if is_shutdown():
            return None
        try:
            return callback(*args)
        except Exception as exc:  # noqa: BLE001 - the point: a callback must not die; the fault is logged
            if is_shutdown():
                return None
            cause = (name,) + cause_of(exc)
            text = f"{name}: {type(exc).__name__}: {exc}"
            if not faults.seen(cause):
                text += "\n" + "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
            faults.report(cause, text + ("; commanding a stop" if on_error is not None else ""))
            if on_error is not None:
                try:
                    on_error()
                except Exception as exc2:  # noqa: BLE001
                    faults.report((name, "on_error") + cause_of(exc2), f"{name}: the stop failed too: {exc2!r}")
            return None
    return wrapper

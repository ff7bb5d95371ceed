"""Why the safety filter stops and which fallback rule chose its command: the names, in one place.

Both are ``str``-valued :class:`enum.Enum` members whose values are the names on the wire
(mbcbf/SafetyStatus ``stop_reason`` and ``qp_status``), in logs, bags and the episode files of
mbcbf.sim, so a member equals its string (``StopReason.STALE_ODOMETRY == "stale_odometry"``) and
``str()``/f-strings give the bare value on every Python.  Each enum has a ``NONE`` member, ``""``,
the one falsy member: the filter runs (``StopReason``) or the requested backup's QP was used
(``Fallback``).  Producers and readers use the members, never the bare strings.

- :class:`StopReason`: why :class:`mbcbf.ros.safety.SafetyLoop` commands u = 0 instead of
  filtering; on the wire ``SafetyStatus.stop_reason`` is ``"<value>"`` or ``"<value>: <detail>"``
  (:meth:`StopReason.text`, read back by :meth:`StopReason.parse`).
- :class:`Unblock`: whether the never-block law chose u, by a switch or the steering assist
  (``FilterResult.unblocked``).
- :class:`Fallback`: the rule of :meth:`mbcbf.filter.BackupFilter.filter` that chose u
  (``FilterResult.fallback``); on the wire ``SafetyStatus.qp_status`` is the OSQP status, prefixed
  with ``"<value>: "`` when a rule other than the requested backup's QP chose u
  (:func:`qp_status_text`, read back by :meth:`Fallback.from_status`).

No rospy, numba or numpy here: the system python's tools and the ROS nodes import it as they are.
"""
import enum
from typing import Tuple


class _Name(str, enum.Enum):
    """A str-valued member: equal to its value; ``str()`` and ``format()`` give the value (Python 3.12
    changed Enum.__format__ to use __str__, so __str__ is set for both)."""

    def __str__(self) -> str:
        return str(self.value)


class StopReason(_Name):
    """Why the filter loop commands u = 0 this step (mbcbf.ros.safety.SafetyLoop.step).

    Every stop publishes u = 0 and a SafetyStatus with ``stop_reason`` set, empty per-backup arrays,
    ``qp_status`` "" and ``fallback`` false; the loop keeps stepping and filters again as soon as the
    cause is gone.  One reason is named per step, the first found: no odometry, obstacles that fail,
    stale odometry, a stale source, then a failing filter step.
    """

    NONE = ""
    """Not a stop: the filter ran and its u is the command (``SafetyStatus.stop_reason`` is "")."""

    NO_ODOMETRY = "no_odometry"
    """No odometry has arrived since the node started: no state to filter from.  Commands u = 0;
    h is nan and the stamp is the step's time."""

    STALE_ODOMETRY = "stale_odometry"
    """The latest odometry is older than ``odom_timeout`` (its time is min(stamp, receipt), so a stamp
    in the future cannot keep it fresh): the state is no longer where the robot is.  Commands u = 0."""

    STALE_OBSTACLES = "stale_obstacles"
    """With ``obstacles_timeout`` > 0: an obstacle source that sent an array and then none for that
    long, no array from any source yet, or none yet from a source in ``required_obstacle_sources``
    (docs/obstacle-sources.md).  What it saw last is no longer the world.  Commands u = 0; the detail
    names the source (e.g. ``"/obstacle_tracker silent for more than 1 s"``)."""

    FILTER_ERROR = "filter_error"
    """The obstacles or the core raised ValueError, TypeError or ArithmeticError on this step (an
    obstacle the core refuses, a numerical failure): a defined failure, not a crash.  Commands u = 0;
    the detail is the exception's text."""

    def text(self, detail: str = "") -> str:
        """The wire and log form: the value, then ``": <detail>"`` when there is one ("" for NONE)."""
        if self is StopReason.NONE:
            return ""
        return f"{self.value}: {detail}" if detail else self.value

    @classmethod
    def parse(cls, text: str) -> Tuple["StopReason", str]:
        """(member, detail) of a ``stop_reason`` text; ValueError when it names no member."""
        name, sep, detail = str(text).partition(":")
        try:
            reason = cls(name.strip())
        except ValueError:
            raise ValueError(f"{text!r} is not a stop reason ({', '.join(m.value for m in cls if m.value)})") \
                from None
        if reason is cls.NONE and (sep or detail):
            raise ValueError(f"{text!r} is not a stop reason")
        return reason, detail.strip()


class Fallback(_Name):
    """The rule of BackupFilter.filter (mbcbf.filter, docs/filter.md) that chose u this step.

    Members after NO_OBSTACLES are the fallbacks proper (:data:`FALLBACKS`, ``is_fallback``): the
    requested backup could not be used as asked, which ``SafetyStatus.fallback`` reports.  None of
    them is a stop (:class:`StopReason`): the filter still commands a safe u.
    """

    NONE = ""
    """The requested backup's C_E holds x and its QP solved: u is that QP's solution (also when the
    never-block law, mbcbf.unblock, chose u from the QP of the backup it switched to)."""

    NO_OBSTACLES = "no_obstacles"
    """No obstacle at all: no constraint, u is u_des clipped to the bounds and h is +inf.  Not a
    fallback (``is_fallback`` false)."""

    OTHER_BACKUP = "other_backup"
    """The requested backup's C_E does not hold x or its QP failed: u is the QP solution of another
    backup whose C_E holds x (the preferred/active one first, then by least intervention, holding
    backups such as k_b3 stop last)."""

    BACKUP_INPUT = "backup_input"
    """x is in some backup's C_E but no QP solved: u is that backup's input k_b(x) itself (evasive
    backups first), safe by the definition of C_E; each is checked held for ``hold_check``.  With
    ``hold_reversal``, where the only inputs that stay clear reverse within their held step, u = 0 if
    standing stays clear held (checked for that step only)."""

    RECOVER = "recover"
    """x is in no C_E but outside every obstacle, and some backup's BCBF-QP still solves (its rows ask every h
    along its flow, and h_b, to climb back at rate alpha |h|): u is the solved one with least intervention
    (``FilterConfig.recovery``)."""

    BEST_FLOW = "best_flow"
    """x is in no C_E (e.g. inside an obstacle, a perception ghost or a wall's margin) and no QP recovers: u is
    the input of the backup whose flow does least harm (lexicographic over the obstacles x is outside of first)."""

    @property
    def is_fallback(self) -> bool:
        """The requested backup could not be used as asked (OTHER_BACKUP, BACKUP_INPUT, RECOVER, BEST_FLOW)."""
        return self in FALLBACKS

    @classmethod
    def from_status(cls, qp_status: str) -> "Fallback":
        """The member named by a ``SafetyStatus.qp_status`` (:func:`qp_status_text`); NONE for a bare
        OSQP status."""
        name = str(qp_status).partition(":")[0].strip()
        try:
            return cls(name) if name else cls.NONE
        except ValueError:
            return cls.NONE


FALLBACKS = (Fallback.OTHER_BACKUP, Fallback.BACKUP_INPUT, Fallback.RECOVER, Fallback.BEST_FLOW)
"""The FilterResult.fallback values counted as fallbacks (mbcbf.sim, mbcbf.perception)."""


class Unblock(_Name):
    """Whether and how the never-block law (mbcbf.unblock.NeverBlock, docs/never-block.md) chose u this
    step (``FilterResult.unblocked``); the values are the strings it carried before it was an enum."""

    NONE = ""
    """The law did not act: u is the BCBF step of the backup the supervisor asked for."""

    SWITCH = "switch"
    """The requested backup blocked the driver: u is the QP solution of the backup that makes the most
    progress toward the driver's intermediate goal x_g (held for ``unblock.hold``)."""

    ASSIST = "assist"
    """The steering assist: u is the QP input, of a backup whose C_E holds x, closest to a turn along the
    nearest obstacle's edge (held, with its side, for ``unblock.assist.hold``)."""

    NUDGE = "nudge"
    """A driver turning in place was refused the turn (a long body beside furniture): u is the QP input, of a
    backup whose C_E holds x, closest to the turn with a small move forward or backward (``unblock.nudge``)."""

    BACKOFF = "backoff"
    """A driver turning in place was refused most of the turn for ``unblock.backoff.after`` seconds: u is the QP
    input, of a backup whose C_E holds x, closest to the turn while backing off straight at
    ``unblock.backoff.speed``, away from the nearest obstacle (kept up to ``unblock.backoff.time``)."""


def qp_status_text(fallback: Fallback, qp_status: str) -> str:
    """``SafetyStatus.qp_status`` of a filtered step: the OSQP status, ``"<fallback>: <status>"`` when a
    rule other than the requested backup's QP chose u, or the fallback alone when no QP was solved
    (BACKUP_INPUT, BEST_FLOW: their FilterResult.qp_status is the rule's own name)."""
    fallback = Fallback(fallback)
    if fallback is Fallback.NONE:
        return str(qp_status)
    return fallback.value if str(qp_status) in ("", fallback.value) else f"{fallback.value}: {qp_status}"

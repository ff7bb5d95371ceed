"""Never block the driver: the anti-blocking law and the steering assist, run after each BCBF step.

The BCBF step (mbcbf.filter.BackupFilter) keeps the robot in C_E of the backup it uses.  It may still
hold a driver still who could safely move on with another backup.  ``NeverBlock.step`` then, after the
requested backup's step (docs/never-block.md):

1. **blocks?** The driver asks to move (|v_des| >= ``v_min``) or to turn (|w_des| >= ``w_min``) and the
   safe input makes less than ``progress`` of the progress toward the driver's intermediate goal x_g
   (u_des held for ``horizon``, ``progress_share``).
2. **switch.** The other backup whose C_E holds x, whose QP solves and whose input makes the most
   progress is used, if it makes ``margin`` more; the Supervisor then keeps it for ``hold`` seconds
   whatever is requested (no chatter between a blocking request and the law).
3. **assist.** Else, when the driver heads into the nearest obstacle, a C_E-holding backup's QP is
   solved for the driver's speed with a turn rate along that obstacle's edge (``assist_command``), so
   the robot goes round instead of standing.  Once on, the assist stays on -- with its way round --
   while the driver still heads into the obstacle, until ``assist.hold`` seconds after its last step,
   and goes first on those steps, blocked or not: a slow driver who steers back into the obstacle is
   not "blocked" on such a step (turning counts as progress), and taking its turn undid the assist's.
   With ``assist.follow.undos`` > 0 (the building profile), a driver who undoes the assist that many times
   within ``follow.window`` -- turns hard in place against the assist's turn of the step before -- gets their
   own way round for ``follow.time``: an assist that starts then, while the driver turns hard, takes the side whose
   turn has the driver's sign (once on it keeps its side).  The assist and a driver who picked opposite ways round
   otherwise rock the robot in place.
4. **nudge.** Else, a driver turning in place (|v_des| < ``v_min``) who is refused the turn -- a long
   footprint beside furniture swings a corner into it -- gets the C_E-holding backup's QP input for the
   turn with ``nudge`` m/s forward or backward (``nudge_targets``), whichever keeps more of the driver's
   turn rate (``turn_share``), if that is ``margin`` more than the refused step's.
5. **back off.** A driver who turns in place (|v_des| < ``backoff.v_des_max``: a creeping driver is not backed
   off against their own push -- unless below ``backoff.creep_max`` and the creep was refused too, net less than
   ``progress`` of the distance asked) and for ``backoff.after`` seconds got less than ``progress`` of the
   turn asked (net, so a robot turning back and forth is refused too) is backed off straight at
   ``backoff.speed`` -- away from the nearest obstacle along the heading, or the other way if that one does not
   move -- turning what the rows allow (filter.keep_turn does not apply), for up to ``backoff.time`` seconds while
   the driver still turns the same way; then the turn is tried again.  At h ~ 0 beside furniture the rows allow
   only motions that do not shrink h, often a straight move the driver never asks for: the back-off is that move (a
   person backs off, then turns).

Step 2 compares the progress toward x_g in position; with ``switch_turns``, when neither it nor the assist
(step 3, which goes first: it steers round an obstacle the driver heads into) acts, the comparison is made again
with the heading counted (``heading_scale``), so that a backup that turns the robot toward the driver's heading
is taken over one that holds it still (lab scenario 26: the stop turned 1.5 rad/s, the backup in use 0).

Every candidate is a backup whose C_E holds x, solved with its own BCBF-QP: the law changes which
backup is used and the QP's target and objective weight, never the constraints, so its result is
exactly as safe as any supervisor switch (the paper's rule).  Parameters: ``UnblockConfig``
(config/default.yaml, section filter.unblock).
"""
import math
import time
from dataclasses import replace
from typing import Optional, Sequence

import numpy as np

from .config import UnblockConfig
from .filter import BackupFilter, FilterResult
from .geometry import wrap_angle
from .obstacles import OR, OVX, OVY, Obstacle, as_packed, closest_point, nearest_point
from .plant import intermediate_goal, unicycle_step
from .reasons import Fallback, Unblock


class NeverBlock:
    """The never-block law over a BackupFilter, with its own state: the hold of a backup it chose and the
    steering assist's hold and way round."""

    def __init__(self, filt: BackupFilter, config: Optional[UnblockConfig] = None):
        self.filter = filt
        self.config = filt.config.unblock if config is None else config
        if not isinstance(self.config, UnblockConfig):
            raise TypeError(f"config must be an UnblockConfig; got {type(self.config).__name__}")
        self.unblocks = 0  # steps on which the law chose u
        self._hold_until = -math.inf  # keep the backup the law chose until then
        self._assist_until = -math.inf  # the steering assist stays on until then, while the driver heads in
        self._assist_side = 0  # its way round (FilterResult.assist_side) while it is on
        # step 5: the driver's turn in place watched over backoff.after (its sign, start, turn asked and turned)
        self._turn_sign, self._turn_start, self._asked, self._turned = 0.0, None, 0.0, 0.0
        self._asked_v, self._moved, self._crept = 0.0, 0.0, False  # and its creep (backoff.creep_max)
        self._last_now = None
        self._backoff_until, self._backoff_dir = -math.inf, 0.0
        # the assist following the driver (assist.follow): the driver's undos, the assist's turn of the last step
        self._undos, self._follow_until, self._following, self._assist_turn = [], -math.inf, False, 0.0

    def holds(self, now: float) -> bool:
        """Whether the backup the law last chose is still held against other requests at ``now`` [s]."""
        return now < self._hold_until

    def step(self, state, result: FilterResult, obstacles: Sequence[Obstacle], active: int,
             now: float) -> FilterResult:
        """``result`` (the BCBF step of the requested backup) after the law, at time ``now`` [s];
        ``active`` is the backup the supervisor used on the previous step."""
        dt = 0.0 if self._last_now is None else min(max(now - self._last_now, 0.0), 0.5)
        self._last_now = now
        sign = self._watch_turn(result)
        self._watch_undo(result.u_des, now)
        alt = self._backoff_step(state, result) if now < self._backoff_until else None  # step 5, while it lasts
        # while the assist is on it goes first, blocked or not (module docstring, step 3)
        if alt is None and now < self._assist_until:
            alt = self.assist(state, result, obstacles, side=self._assist_side)
        if alt is None:
            alt = self.unblock(state, result, obstacles)
        out = result
        if alt is None:
            self._assist_until = -math.inf  # the driver no longer heads into the obstacle: the assist is off
        else:
            if alt.unblocked is Unblock.ASSIST:
                self._assist_until = now + self.config.assist.hold
                self._assist_side = alt.assist_side
            self.unblocks += 1
            if alt.backup != active:
                self._hold_until = now + self.config.hold
            out = alt
        if sign and now >= self._backoff_until:
            self._count_turn(state, result, out, obstacles, sign, dt, now)
        self._assist_turn = float(np.sign(out.u[1])) if out.unblocked is Unblock.ASSIST else 0.0
        return out

    def following(self, now: float) -> bool:
        """Whether the assist takes the driver's way round at ``now`` [s] (``assist.follow``)."""
        return now < self._follow_until

    # ---------------------------------------------------------------- the assist following the driver
    def _watch_undo(self, u_des, now: float) -> None:
        """Count the driver's undos of the assist -- a hard turn in place (``follow.crawl``, ``follow.turn``) against
        the assist's turn of the step before -- and, ``follow.undos`` of them within ``follow.window``, let the
        assist take the driver's way round for ``follow.time`` (module docstring, step 3)."""
        f = self.config.assist.follow
        if f.undos > 0 and self._assist_turn != 0.0:
            v, w = float(u_des[0]), float(u_des[1])
            if abs(v) < f.crawl and abs(w) >= f.turn and w * self._assist_turn < 0.0:
                self._undos = [t for t in self._undos if now - t <= f.window] + [now]
                if len(self._undos) >= f.undos:
                    self._follow_until, self._undos = now + f.time, []
        self._following = self.following(now)

    def _driver_side(self, x, u_des, obstacles) -> int:
        """The way round (+1, -1) whose assist turn has the sign of the driver's hard turn (``follow.turn``); 0 when
        the driver does not turn hard, or both ways or neither turn that way."""
        w_des = float(u_des[1])
        if abs(w_des) < self.config.assist.follow.turn:
            return 0
        sides = []
        for side in (1, -1):
            found = self._assist_target(x, u_des, obstacles, side)
            if found is not None and found[0][1] * w_des > 0.0:
                sides.append(side)
        return sides[0] if len(sides) == 1 else 0

    # ---------------------------------------------------------------- step 5: the back-off
    def _watch_turn(self, result: FilterResult) -> float:
        """The sign of the turn in place the driver asks for (0: none, or the back-off is off); a new turn, or none,
        starts the watch afresh and ends a back-off."""
        c, u_des = self.config, result.u_des
        slow = max(min(c.v_min, c.backoff.v_des_max), c.backoff.creep_max)
        turning = (c.backoff.speed > 0.0 and result.feasible and bool(result.backups) and abs(u_des[0]) < slow
                   and abs(u_des[1]) >= c.w_min and u_des[1] != 0.0)
        sign = math.copysign(1.0, u_des[1]) if turning else 0.0
        if sign != self._turn_sign:
            self._turn_sign, self._turn_start, self._backoff_until = sign, None, -math.inf
        return sign

    def _count_turn(self, state, result, out, obstacles, sign, dt, now):
        """Add this step's turn to the watch; at its end, back off (``_backoff_direction``) if the robot turned less
        than ``progress`` of the turn asked, net."""
        if self._turn_start is None:
            self._turn_start, self._asked, self._turned = now, 0.0, 0.0
            self._asked_v, self._moved, self._crept = 0.0, 0.0, False
        v_des = float(result.u_des[0])
        self._asked += abs(float(result.u_des[1])) * dt
        self._turned += sign * float(out.u[1]) * dt
        self._asked_v += abs(v_des) * dt
        self._moved += math.copysign(1.0, v_des) * float(out.u[0]) * dt
        self._crept |= abs(v_des) >= min(self.config.v_min, self.config.backoff.v_des_max)
        if now - self._turn_start < self.config.backoff.after:
            return
        p = self.config.progress
        # a creeping driver (backoff.creep_max) is backed off only if the creep was refused too
        if self._turned < p * self._asked and (not self._crept or self._moved < p * self._asked_v):
            d = self._backoff_direction(state, result, obstacles)
            if d:
                self._backoff_until, self._backoff_dir = now + self.config.backoff.time, d
        self._turn_start = None

    def _backoff_target(self, result, d: float) -> np.ndarray:
        return np.array([d * self.config.backoff.speed, float(result.u_des[1])])

    def _backoff_direction(self, state, result, obstacles) -> float:
        """+1 (forward) or -1 (backward): away from the nearest obstacle point along the heading, else the other way,
        whichever a C_E-holding backup's QP moves at least half the back-off speed; 0 if neither."""
        x = np.asarray(state, dtype=float)
        near = nearest_point(x, obstacles, footprint=self.filter.config.footprint)
        first = -1.0
        if near is not None:
            n = near.centre - near.point
            first = 1.0 if n[0] * math.cos(x[2]) + n[1] * math.sin(x[2]) > 0.0 else -1.0
        for d in (first, -first):
            found = self._most_progress(x, self._backoff_target(result, d), result.backups, heading=True,
                                        keep_turn=False)
            if found is not None and d * found[2].u[0] >= 0.5 * self.config.backoff.speed:
                return d
        return 0.0

    def _backoff_step(self, state, result) -> Optional[FilterResult]:
        """The back-off's step: the C_E-holding backup's QP input for (direction x speed, w_des) that makes the most
        progress toward it; None (and the back-off ends) once it no longer moves a fifth of the speed that way."""
        if self._turn_sign == 0.0:
            return None
        t0 = time.perf_counter()
        x, d = np.asarray(state, dtype=float), self._backoff_dir
        found = self._most_progress(x, self._backoff_target(result, d), result.backups, heading=True,
                                    keep_turn=False)
        if found is None or d * found[2].u[0] < 0.2 * self.config.backoff.speed:
            self._backoff_until = -math.inf
            return None
        return self._unblocked(t0, found[2], found[1], result, Unblock.BACKOFF)

    # ---------------------------------------------------------------- progress toward x_g
    def progress_share(self, state, u, u_des, heading: bool = False) -> float:
        """The share of the driver's progress toward the intermediate goal x_g that u makes.

        x_g is the pose reached by holding u_des for ``horizon`` (the paper's intermediate goal); with
        the distance d(a, b) = |p_a - p_b| (+ ``heading_scale`` |theta_a - theta_b| when the driver asks
        to turn rather than to move, |v_des| < ``v_min``, or with ``heading``) the share is
        1 - d(x_g, x_u) / d(x_g, x), x_u the pose reached holding u: 1 for u = u_des, about 0 for a
        robot held still, < 0 for one that moves away.
        """
        c = self.config
        x = np.asarray(state, dtype=float)
        turn = heading or abs(u_des[0]) < c.v_min
        scale = c.heading_scale if turn else 0.0
        g = intermediate_goal(x, u_des, c.horizon)
        need = math.hypot(g[0] - x[0], g[1] - x[1]) + scale * abs(g[2] - x[2])
        if need < 1e-9:
            return 1.0
        p = unicycle_step(x, u, c.horizon)
        return 1.0 - (math.hypot(g[0] - p[0], g[1] - p[1]) + scale * abs(g[2] - p[2])) / need

    def blocks(self, state, result: FilterResult) -> bool:
        """Whether ``result`` blocks the driver (module docstring, step 1)."""
        c = self.config
        wants = abs(result.u_des[0]) >= c.v_min or abs(result.u_des[1]) >= c.w_min
        return wants and self.progress_share(state, result.u, result.u_des) < c.progress

    # ---------------------------------------------------------------- the law's two moves
    def unblock(self, state, result: FilterResult, obstacles: Sequence[Obstacle] = (),
                side: int = 0) -> Optional[FilterResult]:
        """None unless ``result`` blocks the driver; then the switch of step 2 if one makes ``margin`` more
        progress, else the assist of step 3 (``assist``; ``side`` as there), else None."""
        if not result.feasible or not result.backups or not self.blocks(state, result):
            return None
        t0 = time.perf_counter()
        x, u_des = np.asarray(state, dtype=float), result.u_des
        share = self.progress_share(x, result.u, u_des)
        best = self._most_progress(x, u_des, result.backups, exclude=result.backup)
        if best is not None and best[0] > share + self.config.margin:
            _, i, sol = best
            return self._unblocked(t0, sol, i, result, Unblock.SWITCH)
        alt = self.assist(state, result, obstacles, side)
        if alt is not None:
            return replace(alt, solve_time=result.solve_time + time.perf_counter() - t0)
        if self.config.switch_turns:  # the switch's comparison with the heading counted (module docstring)
            share = self.progress_share(x, result.u, u_des, heading=True)
            best = self._most_progress(x, u_des, result.backups, exclude=result.backup, heading=True)
            if best is not None and best[0] > share + self.config.margin:
                _, i, sol = best
                return self._unblocked(t0, sol, i, result, Unblock.SWITCH)
        return self._nudge(x, result, t0)

    def assist(self, state, result: FilterResult, obstacles: Sequence[Obstacle] = (),
               side: int = 0) -> Optional[FilterResult]:
        """The steering assist on its own, whether or not ``result`` blocks: None without a feasible result,
        with the assist off (``assist.gain`` = 0), for a driver turning in place (|v_des| < ``min_speed``: on, it
        held such a driver still for 10 s and more in the room family) or when the driver does not head into
        the nearest obstacle; else the C_E-holding backup whose QP input for the assist's target
        (``assist_command``) makes the most progress toward it.  That QP weighs its input by
        ``assist.weight``, so that it keeps the assist's turn rather than trading it for a little speed.
        With ``assist.min_progress`` > 0 that progress share must exceed it, else None: a turn the rows refuse
        leaves the input standing, and the assist, on again every step, held the robot still.
        The result's ``assist_side`` is the way round it took."""
        if not result.feasible or not result.backups or self.config.assist.gain <= 0:
            return None
        if abs(result.u_des[0]) < self.config.assist.min_speed:  # turning in place: nothing to steer (step 4)
            return None
        t0 = time.perf_counter()
        x = np.asarray(state, dtype=float)
        if self._following and side == 0:  # the driver kept undoing the assist: the driver's way round, when the
            # assist starts (assist.follow); once on it keeps its side, as without the follow
            side = self._driver_side(x, result.u_des, obstacles) or side
        found = self._assist_target(x, result.u_des, obstacles, side)
        if found is None:
            return None
        target, side = found
        # the assist's target is a turn along the edge: its progress counts the heading too, or a backup that
        # creeps on without turning (the robot pressed against the obstacle) would tie with one that turns
        best = self._most_progress(x, target, result.backups, prefer=result.backup, heading=True,
                                   weight=self.config.assist.weight)
        floor = self.config.assist.min_progress
        if best is None or (floor > 0.0 and best[0] <= floor):
            return None  # min_progress: an assist whose best input stands still holds the robot (YAML lab 13 of seed 0)
        _, i, sol = best
        return replace(self._unblocked(t0, sol, i, result, Unblock.ASSIST), assist_side=side)

    def _most_progress(self, x, u_target, diags, exclude=None, prefer=None, heading=False, weight=None,
                       keep_turn=True):
        """(share, index, QPSolution) of the C_E-holding backup whose QP input for ``u_target`` (objective
        ``weight``, default the filter's; ``keep_turn``: BackupFilter.solve's) makes the most progress toward
        u_target's x_g (``prefer`` wins ties within ``margin``), or None."""
        found = []
        for d in diags:
            if d.index == exclude or not d.in_ce:
                continue
            sol = self.filter.solve(d, u_target, weight, keep_turn)
            if sol.solved:
                found.append((self.progress_share(x, sol.u, u_target, heading), d.index, sol))
        if not found:
            return None
        best = max(found, key=lambda f: f[0])
        for f in found:
            if f[1] == prefer and f[0] >= best[0] - self.config.margin:
                return f
        return best

    def _nudge(self, x, result, t0):
        """Step 4: the nudge (``nudge_targets``) whose QP input turns the most (``turn_share``: the measure is the
        turn, its small move is the turn's price), if that is ``margin`` more than ``result``'s; else None."""
        best, w_des = None, result.u_des[1]
        for target in nudge_targets(result.u_des, self.config):
            found = self._most_progress(x, target, result.backups, heading=True)
            if found is not None and (best is None or turn_share(found[2].u, w_des) > turn_share(best[2].u, w_des)):
                best = found
        if best is None or turn_share(best[2].u, w_des) <= turn_share(result.u, w_des) + self.config.margin:
            return None
        return self._unblocked(t0, best[2], best[1], result, Unblock.NUDGE)

    def _unblocked(self, t0, sol, index, result, how):
        """``result`` with the law's choice; its solve_time includes the law's time since ``t0``."""
        return self.filter.rebuild(result, u=sol.u, feasible=True, backup=index, fallback=Fallback.NONE,
                                   qp_status=sol.status, active=sol.active, unblocked=how,
                                   solve_time=result.solve_time + time.perf_counter() - t0)

    # ---------------------------------------------------------------- the assist's target
    def assist_command(self, state, u_des, obstacles: Sequence[Obstacle], side: int = 0) -> Optional[np.ndarray]:
        """The steering assist's target (v_des, w), or None when there is no obstacle or the driver is not
        heading into the nearest one (its intermediate goal x_g lies nearer that obstacle's centre than x).

        w = ``assist.gain`` * (heading error to the assist's direction round the nearest obstacle), on the
        side ``side`` (+1 counter-clockwise, -1 clockwise; 0: the way round the robot already heads,
        forward or, for a reversing driver, backward -- not the driver's momentary turn, which near the
        centre line is noise and, for a slow driver steering back at the goal, flips the side).  The
        direction keeps ``assist.clearance`` off the edge: for a standing obstacle seen from outside that
        ring it is the line from x that touches the ring (less of a turn away from the driver's goal than
        the edge's tangent); otherwise the edge's tangent, turned outward within the ring the more the
        nearer the edge (45 deg at the edge), so that the robot peels off the edge instead of riding it at
        h ~ 0; ``assist.outward`` of the outward normal is added in every case."""
        found = self._assist_target(np.asarray(state, dtype=float), u_des, obstacles, side)
        return None if found is None else found[0]

    def _assist_target(self, x, u_des, obstacles, side):
        """(target, side) of ``assist_command``, or None."""
        c, a, w_max = self.config, self.config.assist, self.filter.config.w_max
        # the nearest (footprint circle, obstacle) pair: a disc's centre or the nearest point of a wall, and the
        # circle's centre (the robot's position for the point robot)
        near = nearest_point(x, obstacles, footprint=self.filter.config.footprint)
        if near is None:
            return None
        n = near.centre - near.point
        dist = float(np.hypot(n[0], n[1]))
        g = intermediate_goal(x, u_des, c.horizon)
        travel = g[:2] - x[:2]
        if dist < 1e-9 or float(np.hypot(travel[0], travel[1])) < 1e-9:
            return None
        n /= dist
        if float(np.dot(travel, n)) >= 0.0:  # not heading into it: not this obstacle that blocks
            return None
        if a.through_gap > 0.0 and through_gap(near, travel, obstacles, a.through_gap):
            return None  # aiming between two door posts: going round the nearer one meets the other
        tangent = np.array([-n[1], n[0]])  # counter-clockwise round the obstacle
        if side == 0:  # the way round the robot already heads (forward or backward, as the driver drives)
            sign = -1.0 if u_des[0] < 0 else 1.0
            side = 1 if sign * (tangent[0] * math.cos(x[2]) + tangent[1] * math.sin(x[2])) >= 0.0 else -1
        tangent = tangent if side > 0 else -tangent
        ring = near.clearance + a.clearance
        if dist > ring and not near.velocity.any():
            # a standing obstacle, seen from outside the ring: the line from x that touches the ring,
            # asin(ring / dist) off the direction to the centre (a moving one is not passed on a line: along its edge)
            s = ring / dist
            direction = math.sqrt(1.0 - s * s) * (-n) + s * tangent
        else:  # along the edge, turned outward the more the nearer the edge within the ring (45 deg at the edge)
            direction = tangent + max(0.0, ring - dist) / a.clearance * n
        direction = direction + a.outward * n
        heading = math.atan2(direction[1], direction[0]) + (math.pi if u_des[0] < 0 else 0.0)
        err = wrap_angle(heading - x[2])
        w = float(np.clip(a.gain * err, -w_max, w_max))
        return np.array([float(u_des[0]), w]), int(side)


def through_gap(near, travel, obstacles, reach: float) -> bool:
    """Whether the driver aims through a gap (``assist.through_gap``): the footprint circle of the nearest pair
    ``near`` (mbcbf.obstacles.NearestPoint), moved along ``travel`` (u_des held for the x_g horizon), stays clear of
    the nearest obstacle's nearest point, and on the line's other side another obstacle's core point nearest the
    circle lies alongside the travel (its projection on the line within the circle's radius of the travel) and
    within ``reach`` of contact (its distance from the line less its radius and the circle's in [0, reach]); both
    standing (walls, posts, furniture: a walking person is no gap's side, the assist goes round them as before).
    Between two door posts the assist steered round the nearer one into the other (sensed doorway-narrow 6 of
    seed 0: the robot turned to face the wall beside the door and stood there for 18 s)."""
    tt = float(np.dot(travel, travel))
    p, q0 = np.asarray(near.centre, dtype=float), np.asarray(near.point, dtype=float)
    if tt <= 0.0 or near.velocity.any():
        return False  # a person is no gap's side: the assist goes round them as before
    d0 = q0 - p
    s0 = min(max(float(np.dot(d0, travel)) / tt, 0.0), 1.0)
    if float(np.hypot(d0[0] - s0 * travel[0], d0[1] - s0 * travel[1])) < near.clearance:
        return False  # the line hits the nearest obstacle: the assist's case
    obs = as_packed(obstacles)
    length = math.sqrt(tt)
    u = np.asarray(travel, dtype=float) / length
    side = u[0] * d0[1] - u[1] * d0[0]  # which side of the line the nearest obstacle lies on
    r_circle = near.clearance - float(obs[near.index, OR])
    for j in range(obs.shape[0]):
        if j == near.index or obs[j, OVX] != 0.0 or obs[j, OVY] != 0.0:
            continue
        cx, cy, _ = closest_point(p[0], p[1], 0.0, obs, j)  # its core's point nearest the circle's centre
        dx, dy = cx - p[0], cy - p[1]
        along, across = dx * u[0] + dy * u[1], u[0] * dy - u[1] * dx
        gap = abs(across) - obs[j, OR] - r_circle
        if across * side < 0.0 and -r_circle <= along <= length + r_circle and 0.0 <= gap <= reach:
            return True
    return False


def nudge_targets(u_des, config: UnblockConfig) -> list:
    """Step 4's QP targets: [(nudge, w_des), (-nudge, w_des)] for a driver turning in place (|v_des| < v_min,
    |w_des| >= w_min); [] when ``config.nudge`` is 0 or the driver does not turn in place."""
    v, w = float(u_des[0]), float(u_des[1])
    if config.nudge <= 0 or abs(v) >= config.v_min or abs(w) < config.w_min or w == 0.0:  # (w_min may be 0)
        return []
    return [np.array([config.nudge, w]), np.array([-config.nudge, w])]


def turn_share(u, w_des: float) -> float:
    """The share of the driver's turn rate ``w_des`` that ``u`` keeps: 1 - |w_des - w| / |w_des|."""
    return 1.0 - abs(float(w_des) - float(u[1])) / abs(float(w_des))

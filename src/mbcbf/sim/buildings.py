"""Scenes in buildings: seeded generators of corridors, doorways, rooms and labs for ``mbcbf eval``.

Each generator ``make(rng, duration) -> Scenario`` builds an ``mbcbf.maps.Map`` (walls as polylines,
boxes, discs with their physical sizes) and puts people (moving discs) in it; the scenario's
obstacles are ``Map.obstacles()`` plus the people, with the clearance ``margin`` of the ``config``
given (an mbcbf.sim.config.BuildingConfig; default: config/sim.yaml's section ``buildings``).  The
robot starts at the origin heading along +x (jitter +-0.1 rad).  The driver's intention is drawn per
scenario from ``INTENTIONS`` (every intention of mbcbf.sim.drivers, plus the families' hold-their-line
and steer-late drivers):

=================  ===========================================================================
family             scene
=================  ===========================================================================
corridor           a corridor 1.3-2.0 m wide and 10 m long; a person walks toward the robot at
                   0.3-0.8 m/s along one wall, leaving >= PASS_WIDTH beside them (a person keeps
                   to the side); the goal is the far end
doorway            a wall 3-5 m ahead with a door 0.9-1.2 m wide (its centre within 0.8 m of
                   the start's line) into a 5 x 5 m room; the goal lies in the room
doorway-narrow     the same with a 0.9 m door, the driver aiming through its middle (go-to-goal)
room               a 7 x 5 m room with a table (four legs as discs) and four chairs (boxes) in the
                   middle, a person standing and one walking across; the goal is the far side
lab                a 10 x 6 m lab: benches (boxes) along both walls, 4 pieces of clutter (stools,
                   bins, crates) in the aisle 1.8-2.0 m apart, a person crossing the aisle
=================  ===========================================================================

Intentions (``driver`` of each scenario): go-to-goal (through the scene's waypoints: the corridor's
middle, the door's middle, round the table), pass-left / pass-right / go-around (of the people and
round discs), hold-their-line (aims 0.05-0.35 m beside what it passes at 1 m/s and holds that line;
at a door it aims 0.1-0.25 m off the door's middle), steer-late (turns for the pass point, or the
door, only 0.6-1.2 m before it), stop-near (drives to a point in front of the door, the table or a
person and stops: label k_b1), back-away (reverses to a goal behind: label k_b2) and change-mind.
"""
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..maps import Box, Disc, Map, Wall
from ..obstacles import Segment
from .scenarios import WALL_GAP, Scenario, Walker, walk_until

INTENTIONS = ("go-to-goal", "pass-left", "pass-right", "go-around", "hold-their-line", "steer-late", "stop-near",
              "back-away", "change-mind")
PERSON_HEIGHT = 1.7  # [m], for the simulated sensors
PASS_WIDTH = 0.75  # [m]: the corridor's person leaves this much beside them (GVR-Bot 0.6 m + margins + 5 cm)


def _cfg(config=None):
    """The given BuildingConfig, or config/sim.yaml's ``buildings`` section."""
    from .config import load_buildings

    return config if config is not None else load_buildings()


def polyline(points: Sequence[Sequence[float]], margin: float, where: str, height: float = 2.0) -> List[Wall]:
    """Walls along consecutive points."""
    return [Wall(Segment(*points[i], *points[i + 1], margin=margin), height, f"{where} {i}")
            for i in range(len(points) - 1)]


def box(x: float, y: float, length: float, width: float, margin: float, where: str, yaw: float = 0.0,
        height: float = 0.9) -> Box:
    return Box(x, y, length, width, yaw, margin, height, where)


def person(x: float, y: float, vx: float, vy: float, radius: float, margin: float, where: str) -> Disc:
    return Disc(x, y, radius, vx, vy, margin, PERSON_HEIGHT, where)


def _scenario(name: str, the_map: Map, people: Sequence[Disc], start, goal, driver, duration,
              intention: str, furniture: Sequence[Box] = ()) -> Scenario:
    """The scenario: the map's walls, boxes and discs, and the people, each of whom walks until a wall, a box, a
    standing disc (a stool, a table leg, a person who stands) or ``furniture`` stops them (a Walker).
    ``furniture``: what people cannot walk through that the map holds only in part (a table: the map, which the
    filter sees, has its legs; a person walks round its top).  Before 2026-12-24 people walked through stools,
    table legs and table tops."""
    driver = {**driver, "kind": intention}
    all_map = Map(the_map.walls, the_map.boxes, tuple(the_map.discs) + tuple(people), the_map.frame_id, name)
    walls = [w.segment for w in all_map.all_walls()] + [w.segment for f in furniture for w in f.walls()]
    standing = [(d.x, d.y, d.radius) for d in all_map.discs if d.vx == 0.0 and d.vy == 0.0]
    moving = [Walker(o.x, o.y, o.vx, o.vy, o.radius,
                     walk_until(d.x, d.y, d.vx, d.vy, d.radius, walls, duration, standing))
              for d, o in ((d, d.obstacle()) for d in people)]
    obstacles = [w.segment for w in all_map.all_walls()] + [d.obstacle() for d in the_map.discs] + moving
    return Scenario(start=start, obstacles=obstacles, goal=goal, duration=duration, name=name,
                    driver=driver, map=all_map)


def _driver(rng, intention: str, waypoints: List[Tuple[float, float]], **extra) -> Dict[str, Any]:
    """A driver spec of ``intention`` with the scene's waypoints; hold-their-line and steer-late become the
    pass intentions with their parameters (as in mbcbf.sim.families)."""
    u = rng.uniform
    side = "pass-left" if rng.random() < 0.5 else "pass-right"
    wps = [list(map(float, w)) for w in waypoints]
    if intention == "hold-their-line":
        return {"intention": side, "margin": float(u(0.05, 0.35)), "speed": 1.0, "waypoints": wps, **extra}
    if intention == "steer-late":
        return {"intention": side, "steer_at": float(u(0.6, 1.2)), "margin": float(u(0.2, 0.4)), "waypoints": wps,
                **extra}
    if intention == "change-mind":
        first, then = ("pass-left", "pass-right") if rng.random() < 0.5 else ("pass-right", "pass-left")
        return {"intention": "change-mind", "first": first, "then": then, "at": float(u(1.5, 3.5)), "waypoints": wps,
                **extra}
    return {"intention": intention, "waypoints": wps, **extra}


def _pick(rng, intentions: Sequence[str] = INTENTIONS) -> str:
    return intentions[int(rng.integers(len(intentions)))]


# ------------------------------------------------------------------------------------------------ corridor
def corridor(rng, duration: float, intention: Optional[str] = None, config=None) -> Scenario:
    c, u = _cfg(config), rng.uniform
    m, width, length = c.margin, u(1.3, 2.0), 10.0
    half = 0.5 * width
    walls = polyline([(length + 1.0, half), (-4.0, half), (-4.0, -half), (length + 1.0, -half)], m, "corridor wall")
    radius = min(u(0.2, 0.3), 0.5 * (width - PASS_WIDTH - 0.02))  # a person walking past keeps to the wall
    side = 1.0 if rng.random() < 0.5 else -1.0
    gap = max(0.02, min(u(0.05, 0.2), width - 2.0 * radius - PASS_WIDTH))  # between the person and the wall
    p_y = side * (half - radius - gap)
    walker = person(u(6.0, 9.0), p_y, -u(0.3, 0.8), 0.0, radius, m, "person")
    intention = intention or _pick(rng)
    start, goal = (0.0, 0.0, u(-0.1, 0.1)), (length, u(-0.1, 0.1))
    if intention == "stop-near":
        goal = (u(2.5, 4.0), 0.0)  # stops in the corridor; the person walks up to it
    elif intention == "back-away":
        goal = (-u(2.0, 3.0), 0.0)
    driver = _driver(rng, intention, [])
    if intention == "stop-near":
        driver["stop_at"] = list(goal)
    return _scenario("corridor", Map(tuple(walls)), [walker], start, goal, driver, duration, intention)


# ------------------------------------------------------------------------------------------------ doorway
def _doorway_map(m: float, d: float, door: float, y_c: float) -> Map:
    """A start room x in [-2, d], |y| <= 2.5, and a room x in [d, d + 5] behind a door at x = d."""
    lo, hi = y_c - 0.5 * door, y_c + 0.5 * door
    walls = polyline([(d, hi), (d, 2.5), (-2.0, 2.5), (-2.0, -2.5), (d, -2.5), (d, lo)], m, "start room wall")
    walls += polyline([(d, 2.5), (d + 5.0, 2.5), (d + 5.0, -2.5), (d, -2.5)], m, "room wall")
    return Map(tuple(walls))


def doorway(rng, duration: float, door: Optional[float] = None, intention: Optional[str] = None,
            config=None) -> Scenario:
    c, u = _cfg(config), rng.uniform
    d = u(3.0, 5.0)
    door = door if door is not None else u(0.9, 1.2)
    y_c = u(-0.8, 0.8)
    the_map = _doorway_map(c.margin, d, door, y_c)
    intention = intention or _pick(rng)
    start = (0.0, 0.0, math.atan2(y_c, d) + u(-0.1, 0.1))
    goal = (d + u(2.0, 3.5), u(-1.5, 1.5))
    through = [(d - 0.8, y_c), (d + 0.8, y_c)]
    if intention == "hold-their-line":  # aims off the door's middle and holds that line
        off = math.copysign(u(0.1, 0.25), u(-1, 1))
        driver = {"intention": "go-to-goal", "speed": 1.0, "waypoints": [[d - 0.8, y_c + off], [d + 0.8, y_c + off]]}
    elif intention == "steer-late":  # heads straight for the goal, turns for the door just before the wall
        driver = {"intention": "go-to-goal", "waypoints": [[d - u(0.3, 0.6), y_c], [d + 0.8, y_c]]}
        start = (0.0, 0.0, math.atan2(goal[1], goal[0]) + u(-0.1, 0.1))
    elif intention == "stop-near":
        goal = (d - u(0.6, 1.0), y_c)
        driver = {"intention": "stop-near", "waypoints": [], "stop_at": list(goal)}
    elif intention == "back-away":  # starts in the door facing into the room, reverses out
        start = (d + u(0.6, 1.0), y_c, u(-0.1, 0.1))
        goal = (d - u(1.5, 2.5), u(-1.0, 1.0))
        driver = {"intention": "back-away", "waypoints": [[d + 0.3, y_c], [d - 0.8, y_c]]}
    else:
        driver = _driver(rng, intention, through)
    return _scenario("doorway", the_map, [], start, goal, driver, duration, intention)


def doorway_narrow(rng, duration: float, config=None) -> Scenario:
    sc = doorway(rng, duration, door=0.9, intention="go-to-goal", config=config)
    return Scenario(start=sc.start, obstacles=sc.obstacles, goal=sc.goal, duration=sc.duration,
                    name="doorway-narrow", driver=sc.driver, map=sc.map)


# ------------------------------------------------------------------------------------------------ room
def room(rng, duration: float, intention: Optional[str] = None, config=None) -> Scenario:
    c, u = _cfg(config), rng.uniform
    m = c.margin
    x0, x1, half = -1.0, 6.0, 2.5
    walls = polyline([(x0, -half), (x1, -half), (x1, half), (x0, half), (x0, -half)], m, "room wall")
    tx, ty = u(2.3, 2.8), u(-0.4, 0.4)  # table centre
    tl, tw = u(1.2, 1.6), u(0.7, 0.9)
    legs = [Disc(tx + sx * (0.5 * tl - 0.05), ty + sy * (0.5 * tw - 0.05), 0.025, margin=m, height=0.75,
                 source=f"table leg {k}") for k, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1)))]
    chairs = [box(tx + sx * 0.3 * tl, ty + sy * (0.5 * tw + 0.3), 0.45, 0.45, m, f"chair {k}", math.radians(u(-15, 15)))
              for k, (sx, sy) in enumerate(((1, 1), (-1, 1), (-1, -1), (1, -1)))]
    side = 1.0 if rng.random() < 0.5 else -1.0  # the side the driver goes round
    lane = 0.5 * (ty + side * (0.5 * tw + 0.525) + side * half)  # between the chairs and the wall
    standing = person(u(4.6, 5.0), -side * u(0.8, 1.6), 0.0, 0.0, u(0.2, 0.3), m, "person standing")
    walker = person(u(1.0, 4.5), -side * (half - 0.5), 0.0, side * u(0.2, 0.5), u(0.2, 0.3), m, "person walking")
    intention = intention or _pick(rng)
    start, goal = (0.0, 0.0, u(-0.1, 0.1)), (5.2, u(-0.5, 0.5))
    round_table = [(tx - 0.5 * tl - 0.2, lane), (tx + 0.5 * tl + 0.2, lane)]
    if intention == "stop-near":
        goal = (tx - 0.5 * tl - 0.45 - m - u(0.3, 0.6), ty)  # in front of the table
        driver = {"intention": "stop-near", "waypoints": [], "stop_at": list(goal)}
    elif intention == "back-away":
        goal = (-0.4, u(-1.0, 1.0))
        start = (u(0.6, 0.9), 0.0, u(-0.1, 0.1))
        driver = {"intention": "back-away", "waypoints": []}
    else:
        driver = _driver(rng, intention, round_table)
    the_map = Map(tuple(walls), tuple(chairs), tuple(legs))
    top = box(tx, ty, tl, tw, m, "table top", height=0.75)  # people walk round it (the map has the legs)
    return _scenario("room", the_map, [standing, walker], start, goal, driver, duration, intention, [top])


# ------------------------------------------------------------------------------------------------ lab
def lab(rng, duration: float, intention: Optional[str] = None, config=None) -> Scenario:
    c, u = _cfg(config), rng.uniform
    m = c.margin
    x0, x1, half = -1.0, 10.0, 3.0
    walls = polyline([(x0, -half), (x1, -half), (x1, half), (x0, half), (x0, -half)], m, "lab wall")
    benches, x = [], 0.5
    while x < x1 - 1.5:  # benches along both walls, 0.7 m deep, with gaps
        ln = u(1.2, 2.2)
        for sgn in (1.0, -1.0):
            if rng.random() < 0.8:
                benches.append(box(x + 0.5 * ln, sgn * (half - 0.4), ln, 0.7, m, f"bench {len(benches)}", height=0.9))
        x += ln + u(0.3, 1.0)
    clutter_discs, clutter_boxes = [], []
    xs = 1.8 + np.cumsum(np.concatenate([[0.0], u(1.8, 2.0, 3)]))
    for k, cx in enumerate(xs):
        cy = u(-1.0, 1.0)
        if rng.random() < 0.6:
            clutter_discs.append(Disc(cx, cy, u(0.15, 0.3), margin=m, height=0.6, source=f"stool {k}"))
        else:
            s = u(0.4, 0.6)
            clutter_boxes.append(box(cx, cy, s, s, m, f"crate {k}", math.radians(u(0, 90)), height=0.5))
    px = u(3.0, 7.0)
    sgn = 1.0 if rng.random() < 0.5 else -1.0
    speed = u(0.3, 0.6)
    py, body = -sgn * u(1.0, 1.6), 0.25
    # steps out from the benches: from where their body clears the clutter (it stood inside a stool in some scenes);
    # a crate counts as its circumscribed circle
    clutter = [(d.x, d.y, d.radius) for d in clutter_discs] + \
        [(b.x, b.y, 0.5 * math.hypot(b.length, b.width)) for b in clutter_boxes]
    while abs(py) < 2.0 and any(math.hypot(px - x, py - y) <= body + r + WALL_GAP for x, y, r in clutter):
        py -= sgn * 0.05
    walker = person(px, py, 0.0, sgn * speed, body, m, "person")
    intention = intention or _pick(rng)
    start, goal = (0.0, 0.0, u(-0.1, 0.1)), (9.0, u(-0.5, 0.5))
    if intention == "stop-near":
        goal = (float(xs[0]) - 0.3 - m - u(0.3, 0.6), 0.0)
        driver = {"intention": "stop-near", "waypoints": [], "stop_at": list(goal)}
    elif intention == "back-away":
        start = (0.8, 0.0, u(-0.1, 0.1))
        goal = (-0.3, u(-0.8, 0.8))
        driver = {"intention": "back-away", "waypoints": []}
    else:
        driver = _driver(rng, intention, [])
    the_map = Map(tuple(walls), tuple(benches + clutter_boxes), tuple(clutter_discs))
    return _scenario("lab", the_map, [walker], start, goal, driver, duration, intention)


BUILDING_FAMILIES = {
    "corridor": corridor,
    "doorway": doorway,
    "doorway-narrow": doorway_narrow,
    "room": room,
    "lab": lab,
}

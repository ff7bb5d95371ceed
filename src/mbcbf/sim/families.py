"""Named, seeded scenario families: evaluation that shows where single backups fail.

``family_scenarios(name, n, seed)`` draws n scenarios of one family; scenario i comes from
``np.random.default_rng([seed, i, family index])``, so a family's scenarios do not change when
others are added or n grows.  The geometry is in the frame of the start (robot at the origin).

=================  ==================================================================  =======
family             what the driver does                                                moves?
=================  ==================================================================  =======
hold-their-line    aims 0.05-0.35 m beside an obstacle at 1 m/s (left or right) and     yes
                   holds that line when stopped, as a person who pushes and waits
steer-late         heads for the goal behind an obstacle and only steers round it       yes
                   0.6-1.2 m before its edge
small-clearance    goes straight for a goal whose line grazes the obstacle's edge        yes
                   (0.02-0.25 m clearance)
reversed           starts facing away (theta = pi +- 0.6) with the obstacle between     yes
                   it and the goal; turns and passes
slow-into-cone     a slow driver (0.5 m/s) heads straight for a goal behind an obstacle   yes
                   and leaves the obstacle to the filter
moving             crosses the path of an obstacle moving at 0.2-0.5 m/s               yes
two-obstacles      slaloms past two obstacles                                          yes
stop-near          drives up to the obstacle and stops in front of it (label k_b1)       no
back-away          reverses from an obstacle just ahead to a goal behind (label k_b2)   yes
corridor,          building scenes of mbcbf.sim.buildings (walls, boxes, table legs,      yes
doorway, ...       people), drivers of every intention (label 1 steps are not counted)
=================  ==================================================================  =======

The building families (``BUILDING_FAMILIES``: corridor, doorway, doorway-narrow, room, lab) are not in
``all``: ``--families buildings`` names them all.
"moves?" says whether the driver means to move throughout, i.e. whether a blocked stretch is a
failure (stop-near's stop is what that driver wants; its steps are not counted as blocked).
"""
import math
import re
import zlib
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .. import Obstacle
from .buildings import BUILDING_FAMILIES
from .scenarios import Scenario, random_scenario

Maker = Callable[[np.random.Generator, float], Scenario]


def _side(rng) -> Tuple[str, float]:
    return ("pass-left", 1.0) if rng.random() < 0.5 else ("pass-right", -1.0)


def hold_their_line(rng, duration):
    u = rng.uniform
    d, r = u(3.0, 5.0), u(0.5, 0.8)
    intention, _ = _side(rng)
    obstacle = Obstacle(d, u(-0.2, 0.2), radius=r)
    goal = (2.0 * d + u(-0.5, 0.5), u(-0.5, 0.5))
    driver = {"intention": intention, "margin": float(u(0.05, 0.35)), "speed": 1.0}
    return Scenario(start=(0.0, 0.0, u(-0.1, 0.1)), obstacles=[obstacle], goal=goal, duration=duration,
                    name="hold-their-line", driver=driver)


def steer_late(rng, duration):
    u = rng.uniform
    d, r = u(3.5, 5.0), u(0.5, 0.8)
    intention, _ = _side(rng)
    obstacle = Obstacle(d, u(-0.2, 0.2), radius=r)
    goal = (2.0 * d + u(-0.5, 0.5), u(-0.3, 0.3))
    driver = {"intention": intention, "steer_at": float(u(0.6, 1.2)), "margin": float(u(0.2, 0.4))}
    return Scenario(start=(0.0, 0.0, u(-0.1, 0.1)), obstacles=[obstacle], goal=goal, duration=duration,
                    name="steer-late", driver=driver)


def small_clearance(rng, duration):
    u = rng.uniform
    d, r = u(3.0, 5.0), u(0.5, 0.8)
    _, side = _side(rng)
    clearance = u(0.02, 0.25)
    goal = (2.0 * d, side * 2.0 * (r + clearance))  # the straight line passes x = d at r + clearance
    theta = math.atan2(goal[1], goal[0]) + u(-0.05, 0.05)
    return Scenario(start=(0.0, 0.0, theta), obstacles=[Obstacle(d, 0.0, radius=r)], goal=goal, duration=duration,
                    name="small-clearance", driver={"intention": "go-to-goal"})


def reversed_start(rng, duration):
    u = rng.uniform
    d, r = u(2.5, 4.0), u(0.5, 0.8)
    intention, _ = _side(rng)
    obstacle = Obstacle(d, u(-0.2, 0.2), radius=r)
    goal = (2.0 * d + u(-0.5, 0.5), u(-0.5, 0.5))
    return Scenario(start=(0.0, 0.0, math.pi + u(-0.6, 0.6)), obstacles=[obstacle], goal=goal, duration=duration,
                    name="reversed", driver={"intention": intention})


def slow_into_cone(rng, duration):
    u = rng.uniform
    d, r = u(3.0, 4.5), u(0.5, 0.8)
    obstacle = Obstacle(d, u(-0.3, 0.3), radius=r)
    goal = (2.0 * d + u(-0.5, 0.5), u(-0.5, 0.5))
    driver = {"intention": "go-to-goal", "speed": 0.5}
    return Scenario(start=(0.0, 0.0, u(-0.1, 0.1)), obstacles=[obstacle], goal=goal, duration=duration,
                    name="slow-into-cone", driver=driver)


def _kind(kind: str, name: str) -> Maker:
    def make(rng, duration):
        sc = random_scenario(rng, duration=duration, kind=kind)
        return Scenario(start=sc.start, obstacles=sc.obstacles, goal=sc.goal, tolerance=sc.tolerance,
                        duration=sc.duration, rate=sc.rate, name=name, driver=sc.driver)
    return make


FAMILIES: Dict[str, Maker] = {
    "hold-their-line": hold_their_line,
    "steer-late": steer_late,
    "small-clearance": small_clearance,
    "reversed": reversed_start,
    "slow-into-cone": slow_into_cone,
    "moving": _kind("moving-obstacle", "moving"),
    "two-obstacles": _kind("go-around", "two-obstacles"),
    "stop-near": _kind("approach-and-stop", "stop-near"),
    "back-away": _kind("reverse-away", "back-away"),
}

# ---- issue 22: families where the choice of backup changes what the driver gets (mbcbf.sim.choice_families)
from .choice_families import CHOICE_FAMILIES, STOP_FAMILIES  # noqa: E402

FAMILIES.update(CHOICE_FAMILIES)
# ---- end of issue 22's block

MOVING_FAMILIES = tuple(f for f in FAMILIES if f not in ("stop-near",) + STOP_FAMILIES)  # the driver means to move
ALL_FAMILIES: Dict[str, Maker] = {**FAMILIES, **BUILDING_FAMILIES}
GROUPS = {"all": list(FAMILIES), "buildings": list(BUILDING_FAMILIES)}


def family_names(spec: str = "all") -> List[str]:
    """'all' (the open-space families), 'buildings', or a comma-separated list of names and groups -> family
    names (checked)."""
    names: List[str] = []
    for s in (s.strip() for s in spec.split(",")):
        if s:
            names += GROUPS.get(s, [s])
    unknown = [n for n in names if n not in ALL_FAMILIES]
    if unknown or not names:
        raise ValueError(f"unknown scenario families {unknown or spec!r}; known: {', '.join(ALL_FAMILIES)} "
                         f"(groups: {', '.join(GROUPS)})")
    return list(dict.fromkeys(names))


def family_scenarios(name: str, n: int, seed: int = 0, duration: float = 25.0, buildings=None) -> List[Scenario]:
    """n seeded scenarios of the family ``name``; ``buildings`` (a BuildingConfig, default config/sim.yaml's)
    sets the building families' margin."""
    if name not in ALL_FAMILIES:
        raise ValueError(f"unknown scenario family {name!r}; known: {', '.join(ALL_FAMILIES)}")
    tag = zlib.crc32(name.encode())
    make = ALL_FAMILIES[name]
    if name in BUILDING_FAMILIES:
        return [make(np.random.default_rng([seed, i, tag]), duration, config=buildings) for i in range(n)]
    return [make(np.random.default_rng([seed, i, tag]), duration) for i in range(n)]


FAMILY_EPISODE = re.compile(r"^([A-Za-z0-9_-]+)/([0-9]+)$")  # "FAMILY/INDEX", as episodes.csv names an episode


def family_episode(spec: str, seed: int = 0, duration: float = 25.0, buildings=None) -> Optional[Tuple[Scenario, int]]:
    """(scenario, episode seed) of ``spec`` = "FAMILY/INDEX" (e.g. "lab/12"): the episode that ``mbcbf eval
    --families FAMILY --seed SEED`` ran as row INDEX of episodes.csv -- scenario INDEX of the family and the
    episode seed SEED + INDEX, as run_eval gives it; None when ``spec`` is not of that form.  An unknown family is a
    ValueError naming the known ones."""
    parsed = parse_family_episode(spec)
    if parsed is None:
        return None
    name, index = parsed
    return family_scenarios(name, index + 1, seed, duration, buildings)[index], seed + index


def parse_family_episode(spec: str) -> Optional[Tuple[str, int]]:
    """(family, index) of "FAMILY/INDEX", or None when ``spec`` is not of that form (the family is not checked)."""
    m = FAMILY_EPISODE.match(spec)
    return None if m is None else (m.group(1), int(m.group(2)))

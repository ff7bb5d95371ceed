"""Families of simulated episodes for training and for evaluation by held-out family.

A family is a way of drawing episodes: scenes, a driver style and a plan.  The model trains on
``base`` and is judged on the others, which it never sees in training:

=============  ============================================================================  ==========
family         episodes                                                                      in training
=============  ============================================================================  ==========
base           random_scenario kinds pass-left, pass-right, change-mind, approach-and-stop,  yes
               reverse-away (one obstacle, radius 0.5-0.8 m, static) and random plans:
               legs of the scripted pad driver (mbcbf.sim.scripted_pad) round one cone;
               each episode's driver style drawn: speed 0.65-0.9 m/s, noise x0.5-1.5,
               reaction delay 0.1-0.3 s (config/sim.yaml's driver: 0.8, x1, 0.2)
mirror         base mirrored in y (y -> -y, pass-left <-> pass-right)                         by symmetry
fast           base scenes, a faster driver (speed 1.0 m/s, k_heading 3.0)                   no
slow           base scenes, a slower driver (speed 0.5 m/s)                                  no
noisy-delay    base scenes, twice the noise and a 0.4 s reaction delay                       no
big-radius     base with obstacle radii 0.9-1.2 m                                             no
moving         kind moving-obstacle; stop and back away from an obstacle drifting sideways   no
               at 0.05-0.15 m/s
two-obstacles  kind go-around (a slalom past two); stop, back away or plan with a second     no
               obstacle 1-2 m beside the first
plans          the shipped plan of config/scripted_joy.yaml and its mirror, cone at (3, 0)   no
=============  ============================================================================  ==========

The driver-style families (population, style-tapper, style-hesitant, style-brisk: base scenes driven in a
mbcbf.sim.driver_styles style) are listed in mbcbf.intention.training.styles; ``family_names("styles")`` gives
the held-out ones.
"mirror" is held out as episodes, but training flips every window in y with probability 1/2
(TrainConfig.mirror), so the model sees the mirrored world by symmetry.  Episode i of a family
comes from ``np.random.default_rng([seed, i, crc32(family)])``; its driver's noise from seed + i.
"""
import zlib
from dataclasses import dataclass, replace
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from ...config import load_yaml, repo_path
from ...obstacles import Obstacle
from ...sim.config import DriverParams
from ...sim.scenarios import Scenario, random_scenario
from ...sim.scripted_pad import Leg, ScriptedPad, legs_from

TRAIN_FAMILY = "base"
SCENE_FAMILIES = ("base", "mirror", "fast", "slow", "noisy-delay", "big-radius", "moving", "two-obstacles", "plans")
HELD_OUT = SCENE_FAMILIES[1:]
# driver-style families (mbcbf.intention.training.styles): a population for training, held-out styles to judge
STYLE_FAMILIES = ("population", "style-tapper", "style-hesitant", "style-brisk")
HELD_OUT_STYLES = STYLE_FAMILIES[1:]
FAMILIES = SCENE_FAMILIES + STYLE_FAMILIES
BASE_RADIUS = (0.5, 0.8)
DRIVER_STYLE: Dict[str, Dict[str, float]] = {
    "fast": {"speed": 1.0, "k_heading": 3.0},
    "slow": {"speed": 0.5},
    "noisy-delay": {"noise_v": 0.1, "noise_w": 0.3, "delay": 0.4},
}
PLAN_FILE = repo_path("config", "scripted_joy.yaml")
FAR_GOAL = (1.0e4, 1.0e4)  # plan episodes end by time, never at the scenario's goal
SWAP_SIDE = {"pass-left": "pass-right", "pass-right": "pass-left"}


class PlanDriver:
    """The scripted pad driver of collect.launch (mbcbf.sim.scripted_pad.ScriptedPad) as a sim driver.

    ``label(t)`` is the current leg's label (the button pressed at the leg's start, held).
    """

    def __init__(self, legs: Sequence[Leg], obstacles: Sequence[Obstacle], params: DriverParams, seed: int = 0,
                 arrival_dwell: Optional[float] = None):
        self.legs, self.obstacles, self.params = list(legs), list(obstacles), params
        self.arrival_dwell = arrival_dwell  # end a leg once the driver has held still this long [s] (None: by time)
        self.reset(seed)

    def reset(self, seed: Optional[int] = None) -> None:
        self.pad = ScriptedPad(self.legs, self.obstacles, self.params, seed=int(seed or 0) % (2 ** 31))
        self._still_since: Optional[float] = None

    def __call__(self, t: float, state, scenario) -> Tuple[float, float]:
        u, _ = self.pad.step(t, state)
        if self.arrival_dwell is not None:  # arrival-ended legs: the driver, arrived, lets go (exactly (0, 0))
            still = u[0] == 0.0 and u[1] == 0.0
            self._still_since = (self._still_since if self._still_since is not None else t) if still else None
            if still and t - self._still_since >= self.arrival_dwell:
                self.pad.t_leg = t - self.pad.leg.duration  # the pad starts the next leg at its next step
                self._still_since = None
        return float(u[0]), float(u[1])

    def label(self, t: float) -> int:
        return self.pad.leg.label if self.pad.driver is not None else self.legs[0].label


@dataclass(frozen=True)
class Case:
    """One episode to simulate: the scenario and a factory of its (fresh) driver."""

    name: str
    scenario: Scenario
    make_driver: Callable[[], Any]
    family: str = TRAIN_FAMILY


# ------------------------------------------------------------------------------ plans
def random_plan(rng: np.random.Generator, radius: Tuple[float, float] = BASE_RADIUS, n_legs: int = 5
                ) -> Tuple[List[Leg], Obstacle, Tuple[float, float, float]]:
    """Random legs round one cone: (legs, cone, start).  Passes go beyond it, stops in front of it, back-aways
    reverse from it, each from the side the robot is on (a Markov chain over the three labels)."""
    u = rng.uniform
    r = u(*radius)
    cone = Obstacle(u(2.5, 4.0), u(-0.3, 0.3), radius=r)
    side, label, legs = -1.0, 0, []
    follow = {0: ((0, 1), (0.4, 0.6)), 1: ((0, 2), (0.3, 0.7)), 2: ((0, 1), (0.6, 0.4))}
    for k in range(n_legs):
        if k:
            choices, p = follow[label]
            label = int(rng.choice(choices, p=p))
        cx, cy = cone.x, cone.y
        if label == 0:
            intention = ("go-to-goal", "pass-left", "pass-right")[int(rng.integers(3))]
            goal = (cx - side * (r + u(1.8, 3.5)), cy + u(-1.5, 1.5))
            legs.append(Leg(intention, goal, float(u(9.0, 13.0))))
            side = -side
        elif label == 1:
            legs.append(Leg("stop-near", (cx + side * (r + u(0.45, 0.9)), cy + u(-0.3, 0.3)), float(u(6.0, 8.0))))
        else:
            legs.append(Leg("back-away", (cx + side * (r + u(2.5, 4.0)), cy + u(-1.0, 1.0)), float(u(5.0, 7.0))))
    return legs, cone, (0.0, 0.0, float(u(-0.3, 0.3)))


def shipped_plan(path: str = PLAN_FILE) -> Tuple[List[Leg], Obstacle, Tuple[float, float, float]]:
    """The legs of config/scripted_joy.yaml with the cone of config/robot.yaml, from the origin."""
    legs = legs_from(load_yaml(path).get("legs"))
    return legs, Obstacle(3.0, 0.0, radius=0.6), (0.0, 0.0, 0.0)


def plan_case(name: str, legs: Sequence[Leg], obstacles: Sequence[Obstacle], start, params: DriverParams,
              family: str) -> Case:
    duration = float(sum(leg.duration for leg in legs))
    sc = Scenario(start=start, obstacles=list(obstacles), goal=FAR_GOAL, duration=duration, name=name)
    return Case(name, sc, lambda: PlanDriver(legs, obstacles, params), family)


# ------------------------------------------------------------------------------ transformations
def mirror_obstacle(o: Obstacle) -> Obstacle:
    return Obstacle(o.x, -o.y, o.vx, -o.vy, o.radius)


def mirror_spec(spec: Mapping[str, Any]) -> Dict[str, Any]:
    out = dict(spec)
    for key in ("intention", "first", "then"):
        if key in out:
            out[key] = SWAP_SIDE.get(out[key], out[key])
    return out


def mirror_scenario(sc: Scenario) -> Scenario:
    """The scene mirrored in y (start, obstacles, goal and the driver's side)."""
    driver = mirror_spec(sc.driver) if sc.driver else sc.driver
    return replace(sc, start=(sc.start[0], -sc.start[1], -sc.start[2]),
                   obstacles=[mirror_obstacle(o) for o in sc.obstacles], goal=(sc.goal[0], -sc.goal[1]), driver=driver)


def mirror_legs(legs: Sequence[Leg]) -> List[Leg]:
    return [Leg(SWAP_SIDE.get(leg.intention, leg.intention), (leg.goal[0], -leg.goal[1]), leg.duration) for leg in legs]


# ------------------------------------------------------------------------------ families
BASE_KINDS = (("pass-left", 1), ("pass-right", 1), ("change-mind", 2), ("approach-and-stop", 10),
              ("reverse-away", 12), ("plan", 3))  # = SimDataConfig's default kinds


def _kind_case(rng, kind: str, i: int, family: str, duration: float, params: DriverParams,
               radius=BASE_RADIUS, extra: Optional[Callable] = None, style=None) -> Case:
    """Episode i of a kind; with ``style`` (a mbcbf.sim.driver_styles.DriverStyle) its driver drives in it."""
    if kind == "plan":
        legs, cone, start = random_plan(rng, radius)
        obstacles = extra(rng, [cone]) if extra else [cone]
        if style is None:
            return plan_case(f"{family}/plan-{i}", legs, obstacles, start, params, family)
        dwell = style.dwell if style.arrival_ended else None
        case = plan_case(f"{family}/plan-{i}", legs, obstacles, start, params, family)
        sp = style.params(params)
        return replace(case, make_driver=lambda: _styled(PlanDriver(legs, obstacles, sp, arrival_dwell=dwell), style))
    sc = random_scenario(rng, duration=duration, kind=kind, radius=radius)
    if extra:
        sc = replace(sc, obstacles=extra(rng, list(sc.obstacles)))
    spec = dict(sc.driver)
    if style is not None:
        sp = style.params(params)
        return Case(f"{family}/{kind}-{i}", sc, lambda: _styled(_spec_driver(spec, sp), style), family)
    return Case(f"{family}/{kind}-{i}", sc, lambda: _spec_driver(spec, params), family)


def _styled(driver, style):
    from ...sim.driver_styles import StyledDriver

    return StyledDriver(driver, style)


def _spec_driver(spec, params):
    from ...sim.drivers import make_driver

    return make_driver(spec, params)


def _drift(rng, obstacles):
    return [Obstacle(o.x, o.y, 0.0, float(rng.choice([-1.0, 1.0]) * rng.uniform(0.05, 0.15)), o.radius)
            for o in obstacles]


def _beside(rng, obstacles):
    o = obstacles[0]
    r2 = rng.uniform(*BASE_RADIUS)
    side = float(rng.choice([-1.0, 1.0]))
    y = o.y + side * (o.radius + r2 + rng.uniform(1.0, 2.0))
    return list(obstacles) + [Obstacle(o.x + rng.uniform(-1.0, 1.0), y, radius=r2)]


def _jitter(rng, p: DriverParams) -> DriverParams:
    """The training family's driver styles (ranges that leave out the held-out styles)."""
    k = rng.uniform(0.5, 1.5)
    return replace(p, speed=float(rng.uniform(0.65, 0.9)), noise_v=p.noise_v * k, noise_w=p.noise_w * k,
                   delay=float(rng.uniform(0.1, 0.3)))


def _schedule(kinds) -> List[str]:
    """One cycle of kinds, interleaved (kind k at positions (j + 1/2) / w_k), so that any n episodes mix them."""
    slots = [((j + 0.5) / int(w), n, k) for n, (k, w) in enumerate(kinds) for j in range(int(w))]
    return [k for _, _, k in sorted(slots)]


def family_case(family: str, i: int, seed: int, duration: float = 15.0, kinds=BASE_KINDS,
                params: Optional[DriverParams] = None, population=None) -> Case:
    """Episode i of a family (see the module docstring); ``population`` (a PopulationConfig, default LEGACY): the
    ranges the population family draws its styles from."""
    if family not in FAMILIES:
        raise ValueError(f"unknown intention family {family!r}; known: {', '.join(FAMILIES)}")
    rng = np.random.default_rng([seed, i, zlib.crc32(family.encode())])
    if family in STYLE_FAMILIES:
        from .styles import style_case

        return style_case(family, rng, i, duration, kinds, params, population)
    base = params if params is not None else DriverParams()
    styled = replace(base, **DRIVER_STYLE[family]) if family in DRIVER_STYLE else \
        _jitter(rng, base) if family in ("base", "mirror") and params is None else base
    if family in ("base", "mirror", "fast", "slow", "noisy-delay", "big-radius"):
        sched = _schedule(kinds)
        kind = sched[i % len(sched)]
        case = _kind_case(rng, kind, i, family, duration, styled, (0.9, 1.2) if family == "big-radius" else BASE_RADIUS)
        return mirror_case(case) if family == "mirror" else case
    if family == "moving":
        kind = ("moving-obstacle", "approach-and-stop", "reverse-away", "reverse-away")[i % 4]
        return _kind_case(rng, kind, i, family, duration, styled, extra=None if kind == "moving-obstacle" else _drift)
    if family == "two-obstacles":
        kind = ("go-around", "approach-and-stop", "reverse-away", "plan")[i % 4]
        return _kind_case(rng, kind, i, family, duration, styled, extra=None if kind == "go-around" else _beside)
    legs, cone, start = shipped_plan()  # "plans"
    if i % 2:
        legs, cone = mirror_legs(legs), mirror_obstacle(cone)
    return plan_case(f"plans/{'mirrored' if i % 2 else 'shipped'}-{i}", legs, [cone], start, styled, family)


def mirror_case(case: Case) -> Case:
    """The case mirrored in y (plan drivers get mirrored legs)."""
    sc = mirror_scenario(case.scenario)
    name = case.name.replace(TRAIN_FAMILY + "/", "mirror/", 1)
    probe = case.make_driver()
    if isinstance(probe, PlanDriver):
        legs, obstacles, params = mirror_legs(probe.legs), [mirror_obstacle(o) for o in probe.obstacles], probe.params
        return Case(name, sc, lambda: PlanDriver(legs, obstacles, params), "mirror")
    spec = dict(sc.driver)
    params = probe.params
    return Case(name, sc, lambda: _spec_driver(spec, params), "mirror")


def family_names(spec: str = "held-out") -> List[str]:
    """'all' (the scene families), 'held-out' (all but base), 'styles' (the held-out driver styles) or a
    comma-separated list -> family names (checked)."""
    text = spec.strip()
    names = list(SCENE_FAMILIES) if text == "all" else list(HELD_OUT) if text == "held-out" else \
        list(HELD_OUT_STYLES) if text == "styles" else [s.strip() for s in text.split(",") if s.strip()]
    unknown = [n for n in names if n not in FAMILIES]
    if unknown or not names:
        raise ValueError(f"unknown intention families {unknown or spec!r}; known: {', '.join(FAMILIES)}")
    return names


def family_of(episode_name: str) -> str:
    """The family of an episode name '<family>/...' ('' when it has none, e.g. a bag)."""
    return episode_name.split("/", 1)[0] if "/" in episode_name else ""

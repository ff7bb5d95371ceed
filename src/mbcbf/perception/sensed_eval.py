"""``mbcbf eval`` on sensed obstacles: the building families with the filter fed by the simulated sensors.

The live stack's sensed path (nodes/sim_sensors -> nodes/obstacle_tracker -> the filter), in one process and on
the episodes of mbcbf.sim: every ``1 / rate`` seconds the rig of config/perception.yaml (section sim_sensors: the
three depth cameras, and the laser when one is set) ray-casts the episode's true scene -- the map's walls and box
edges as panels, its discs and the walking people as cylinders of their physical size -- from the robot's true pose;
the points go through mbcbf.perception.Perception (clusters, circles, wall segments, tracks) placed with the
odometry pose; at every control step the filter and the selector are given ``Perception.obstacles(t)`` and, as
nodes/obstacle_tracker does with its ``map``, the map's static structure (walls, box edges, static discs; not the
people).  ``--no-map`` gives the filter the sensed obstacles only (a robot in a building it has no map of).  The
truth (true h, with the footprint) is the episode's own, from the scene.

    python -m mbcbf.perception.sensed_eval --families room,lab --n 10 --selectors least-intervention \\
        --overlay config/scene_building.yaml --out out/sensed
    python -m mbcbf.perception.sensed_eval --episode lab/11 --seed 0 --overlay config/scene_building.yaml \\
        --out out/sensed-lab11     # one row of that eval again: metrics.json, steps.csv and the plots

``--episode FAMILY/INDEX`` runs row INDEX of ``--families FAMILY --seed SEED``'s episodes.csv again (the same
scenario, episode seed and sensors' seed; one selector) and writes its report (mbcbf.sim.plots.write_report) and
run.yaml, as ``mbcbf sim FAMILY/INDEX`` does for the YAML obstacles.

``--overlay`` merges a node-keyed YAML's ``obstacle_tracker`` section over config/perception.yaml's, its
``safety_filter.filter`` section over the filter's, and takes its ``static_obstacles.margin`` as the building
families' margin: ``--overlay config/scene_building.yaml`` is the building scene of the demo (its 5 cm margins, the
building profile).  The segmenter's ``stride`` is ``--stride`` (default SIM_STRIDE = 2, what launch/sim.launch
sets for the simulated cameras' 160 x 120 images: config/perception.yaml's 8 is for the RealSense's 640 x 480, and
on the simulated images it would see a person with a sixteenth of the points the live stack does).  Only
scenarios with a map (the building families) can be sensed: an open-field scenario's discs carry the robot's
buffer in their radius, not a physical size.
"""
import argparse
import sys
from typing import Any, Mapping, Optional, Sequence

import numpy as np

from ..config import REPO_ROOT, deep_merge, overlay_section, yaml_section
from ..obstacles import Obstacle
from ..sim.scenarios import Walker
from ..sim.sensors import Cylinder, SensorRig, SimSensorsConfig, panels_from_map
from .evaluate import sensed_cloud
from .pipeline import SECTIONS, Perception, PerceptionConfig

PERCEPTION_YAML = f"{REPO_ROOT}/config/perception.yaml"
SIM_STRIDE = 2  # the segmenter stride launch/sim.launch sets for the simulated images (a test pins the two)


class SensedView:
    """What the filter sees in one episode: the tracks and segments of the simulated sensors' frames."""

    def __init__(self, scenario, seed: int, perception: PerceptionConfig, sensors: SimSensorsConfig,
                 known_map: bool = True):
        if scenario.map is None:
            raise ValueError(f"scenario {scenario.name!r} has no map: only the building families can be sensed "
                             "(an open-field disc's radius holds the robot's buffer, not the object's size)")
        self.discs = list(scenario.map.discs)  # the map's discs then the people, as in the scenario's obstacles
        self.panels = panels_from_map(scenario.map)
        self.rig = SensorRig(sensors.camera_configs(), sensors.laser_config(), rng=np.random.default_rng(seed))
        self.perception = Perception(perception)
        self.period, self.next_frame = 1.0 / sensors.rate, 0.0
        # the map the tracker node publishes beside its tracks: everything but the people (Walkers)
        self.static = [o for o in scenario.obstacles if not isinstance(o, Walker)] if known_map else []

    def scene(self, obstacles: Sequence[Any]) -> list:
        """The true discs at this step as Cylinders of their physical size (the map's radius and height)."""
        now = [o for o in obstacles if isinstance(o, Obstacle)]
        if len(now) != len(self.discs):
            raise ValueError(f"{len(now)} discs in the episode but {len(self.discs)} in its map")
        return [Cylinder(o.x, o.y, 0.0, 0.0, d.radius, d.height) for o, d in zip(now, self.discs)]

    def points(self, state, t: float, scene):
        """(points (N, 3), edge (N,) bool): every camera's (and the laser's) returns of one frame in the base
        frame and their field-of-view edge flags, as the tracker node builds them (evaluate.sensed_cloud)."""
        return sensed_cloud(self.rig, self.perception, state, t, scene, self.panels)

    def __call__(self, obstacles, t: float, true_state, pose) -> list:
        if t + 1e-9 >= self.next_frame:
            points, edge = self.points(true_state, t, self.scene(obstacles))
            self.perception.frame(t, points, pose, edge)
            self.next_frame += self.period
        return self.static + self.perception.obstacles(t)


def perception_config(path: str = PERCEPTION_YAML, overlay: Optional[str] = None,
                      stride: Optional[int] = None) -> PerceptionConfig:
    """config/perception.yaml's obstacle_tracker sections with ``overlay``'s (a node-keyed YAML) merged over them key
    by key, as the launch file's rosparam load does (mbcbf.config.deep_merge); ``stride`` (not None) replaces the
    segmenter's (the simulated images are smaller: SIM_STRIDE)."""
    base = yaml_section(path, "obstacle_tracker", required=False)
    extra = overlay_section(overlay, "obstacle_tracker") if overlay else {}
    merged = deep_merge({k: base.get(k) or {} for k in SECTIONS}, {k: extra[k] for k in SECTIONS if extra.get(k)})
    if stride is not None:
        merged["segmenter"]["stride"] = stride
    return PerceptionConfig.from_dict(merged)


def view_factory(perception: PerceptionConfig, sensors: SimSensorsConfig, known_map: bool = True):
    """``make(scenario, seed) -> SensedView`` for mbcbf.sim.evaluation.run_eval."""
    return lambda scenario, seed: SensedView(scenario, seed, perception, sensors, known_map)


def main(argv: Optional[Sequence[str]] = None) -> int:
    from ..sim import run_record
    from ..sim.config import SIM_YAML, load_blocked, load_buildings, load_driver_metrics, load_sim_yaml
    from ..sim.evaluation import markdown_table, run_eval, summarise, write_tables
    from ..sim.families import family_names
    from ..sim.learned_flags import register_learned
    from ..sim.settings import filter_config_of, selector_list

    p = argparse.ArgumentParser(prog="python -m mbcbf.perception.sensed_eval", description=__doc__.split("\n")[0])
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--families", help="comma-separated building families (room, lab, ...)")
    what.add_argument("--episode", metavar="FAMILY/INDEX",
                      help="one episode: row INDEX of the --families FAMILY run of this --seed (one selector)")
    p.add_argument("--n", type=int, default=10, help="scenarios per family (default %(default)s)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--selectors", default="least-intervention", help="comma-separated (default %(default)s)")
    p.add_argument("--duration", type=float, default=25.0)
    p.add_argument("--config", help="filter YAML (default config/default.yaml)")
    p.add_argument("--sim-config", default=SIM_YAML)
    p.add_argument("--perception-config", default=PERCEPTION_YAML)
    p.add_argument("--overlay", help="a node-keyed YAML (config/scene_building.yaml): its obstacle_tracker sections "
                                     "over config/perception.yaml's, its safety_filter.filter over --config's filter, "
                                     "its static_obstacles.margin as the building margin (as mbcbf eval --overlay)")
    p.add_argument("--stride", type=_stride, default=SIM_STRIDE,
                   help="segmenter stride on the simulated images (default %(default)s, as launch/sim.launch)")
    p.add_argument("--no-map", dest="known_map", action="store_false",
                   help="the filter gets the sensed obstacles only, not the map's walls (as the node without `map`)")
    p.add_argument("--out", required=True)
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    register_learned()
    start = run_record.started()
    sim, drv, labels, ev = load_sim_yaml(args.sim_config)
    sensors = SimSensorsConfig.from_dict(_sensors_section(args.perception_config))
    perception = perception_config(args.perception_config, args.overlay, args.stride)
    filter_config, selectors = filter_config_of(args.config, args.overlay), selector_list(args.selectors)
    families = family_names(args.families) if args.families is not None else []
    metrics, buildings = load_driver_metrics(args.sim_config), load_buildings(args.sim_config, args.overlay)
    blocked = load_blocked(args.sim_config)
    if args.episode is not None:
        paths = _one_episode(args, filter_config, selectors, sim, drv, buildings, blocked,
                             view_factory(perception, sensors, args.known_map))
        if paths is None:
            return 2
        run = {"selectors": selectors, "episode": args.episode}
    else:
        rows = run_eval(args.n, selectors, seed=args.seed, duration=args.duration, filter_config=filter_config,
                        sim=sim, driver_params=drv, progress=not args.no_progress, families=families,
                        metrics_config=metrics, buildings=buildings,
                        view=view_factory(perception, sensors, args.known_map), blocked=blocked)
        paths = write_tables(rows, args.out, metrics)
        run = {"selectors": selectors, "families": families, "n": args.n}
    run.update(seed=args.seed, duration=args.duration, stride=args.stride, known_map=args.known_map)
    doc = run_record.record("sensed_eval", run,
                            filter_config, run_record.sim_sections(sim, drv, labels, ev, metrics, buildings,
                                                                   blocked),
                            paths={"config": args.config, "sim_config": args.sim_config,
                                   "perception_config": args.perception_config, "overlay": args.overlay},
                            start=start)
    doc["perception"], doc["sim_sensors"] = run_record.plain(perception), run_record.plain(sensors)
    paths["run"] = run_record.write(args.out, doc)
    if args.episode is None:
        sys.stdout.write(markdown_table(summarise(rows)))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def _one_episode(args, filter_config, selectors, sim, drv, buildings, blocked, make_view) -> Optional[dict]:
    """``--episode FAMILY/INDEX``: that row of the eval again, its report (metrics.json, steps.csv, the plots) in
    ``--out``, returning write_report's paths; None (main exits 2) after naming the problem for a spec that is not
    FAMILY/INDEX or more than one selector."""
    import json

    from ..filter import BackupFilter
    from ..sim.episode import run_episode
    from ..sim.families import family_episode
    from ..sim.plots import write_report

    found = family_episode(args.episode, args.seed, args.duration, buildings)
    if found is None:
        sys.stderr.write(f"--episode must be FAMILY/INDEX (e.g. lab/11); got {args.episode!r}\n")
        return None
    if len(selectors) != 1:
        sys.stderr.write(f"--episode runs one selector; got {selectors}\n")
        return None
    scenario, seed = found
    ep = run_episode(scenario, selector=selectors[0], seed=seed, filt=BackupFilter(filter_config), sim=sim,
                     driver_params=drv, view=make_view(scenario, seed))
    paths = write_report(ep, args.out, blocked_rule=blocked)
    m = ep.metrics(blocked)
    print(json.dumps({k: m[k] for k in ("scenario", "selector", "reached_goal", "time_to_goal", "min_h",
                                        "blocked_longest", "stalled_longest")}))
    return paths


def _stride(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"--stride must be an integer >= 1; got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"--stride must be an integer >= 1; got {text!r}")
    return value


def _sensors_section(path: str) -> Mapping[str, Any]:
    """The rig of sim_sensors (its scene and map are the episode's, not the node's)."""
    section = dict(yaml_section(path, "sim_sensors", required=False))
    section.pop("scene", None)
    section.pop("map", None)
    return section


if __name__ == "__main__":
    sys.exit(main())

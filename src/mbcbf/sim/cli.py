"""``mbcbf sim`` and ``mbcbf eval``: the simulation's command line (registered in mbcbf.cli.AREAS)."""
import argparse
import json
import sys
from pathlib import Path

from .config import SIM_YAML
from .learned_flags import (
    check_predictor,
    defer_below_arg,
    intention_predictor,
    learned_options,
    predictor_flags_unused,
    register_learned,
)
from .settings import DEFAULT_FILTER_YAML, eval_settings, filter_config_of, overlay_arg, rerun_settings, with_walls


def cmd_sim(args) -> int:
    from .config import load_blocked, load_buildings, load_driver_metrics, load_sim_yaml
    from .episode import run_episode
    from .plots import write_report
    from .run_record import file_sha256, started
    from .scenarios import scenario_path
    from .selectors import parse_spec

    start = started()
    register_learned()
    check_predictor(args, learned_options(args))
    spec = parse_spec(args.selector)
    predictor_flags_unused(args, [spec])
    sim, drv, labels, ev = load_sim_yaml(args.sim_config)
    sim = with_walls(sim, args)
    buildings = load_buildings(args.sim_config, args.overlay)
    scenario, seed, source = _sim_scenario(args, ev, buildings)
    filter_config = filter_config_of(args.config, args.overlay)
    options = learned_options(args) if spec == "learned" else None
    ep = run_episode(scenario, selector=spec, seed=seed,
                     filter_config=filter_config, sim=sim, driver_params=drv,
                     hindsight=labels if args.hindsight else None, duration=args.duration,
                     selector_options=options)
    name = scenario.name if source is None else args.scenario.replace("/", "-")
    out = Path(args.out) if args.out else Path("out") / f"sim-{name}-{ep.selector}"
    blocked = load_blocked(args.sim_config)
    paths = write_report(ep, out, blocked_rule=blocked)
    if source is None:
        scenario_file = scenario_path(args.scenario)
        source = {"scenario_file": str(scenario_file.resolve()), "scenario_sha256": file_sha256(scenario_file)}
    run = {"scenario": args.scenario, **source, "selector": spec, "seed": seed,
           "duration": args.duration if args.duration is not None else scenario.duration,
           "hindsight": bool(args.hindsight)}
    paths["run"] = _write_run_yaml(args, out, run, filter_config,
                                   (sim, drv, labels, ev, load_driver_metrics(args.sim_config), buildings, blocked),
                                   [spec], options or {}, start)
    m = ep.metrics(blocked)
    print(json.dumps({k: m[k] for k in ("scenario", "selector", "reached_goal", "time_to_goal", "min_h",
                                        "mean_intervention", "fallbacks", "switches")}))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def _sim_scenario(args, ev, buildings):
    """(scenario, episode seed, run.yaml's source fields or None) of ``mbcbf sim``'s positional argument: a
    scenario YAML or bundled name (seed ``--seed``), or FAMILY/INDEX -- the episode ``mbcbf eval --families FAMILY
    --seed SEED`` ran as row INDEX (mbcbf.sim.families.family_episode: that scenario, seed SEED + INDEX, the eval's
    duration and the building margin of ``--overlay``).  A bad name exits 2 with the reason."""
    from .families import family_episode, parse_family_episode
    from .scenarios import load_scenario, scenario_path

    try:
        parsed = None if scenario_path(args.scenario).exists() else parse_family_episode(args.scenario)
        if parsed is not None:
            duration = args.duration if args.duration is not None else ev.duration
            scenario, seed = family_episode(args.scenario, args.seed, duration, buildings)
            return scenario, seed, {"family": parsed[0], "index": parsed[1], "family_seed": args.seed}
        return load_scenario(args.scenario), args.seed, None
    except ValueError as err:
        print(f"mbcbf sim: error: argument scenario: {err}", file=sys.stderr)
        raise SystemExit(2) from None


def _write_run_yaml(args, out, run, filter_config, sim_used, selectors, options, start) -> str:
    """OUT/run.yaml (mbcbf.sim.run_record): the command line, commit, date, versions and every setting as used;
    ``sim_used`` is (sim, driver, labels, eval, driver_metrics, buildings, blocked) as the run used them, ``start``
    the date and git state at its start (run_record.started)."""
    from . import run_record
    from .selectors import LEARNED, describe_options

    sim, drv, labels, ev, dmc, buildings, blocked = sim_used
    learned = describe_options(LEARNED, **options) if LEARNED in selectors else None
    given = getattr(args, "intention_config", None)
    paths = {"config": args.config, "sim_config": str(args.sim_config), "overlay": getattr(args, "overlay", None),
             "model": getattr(args, "model", None),
             "intention_config": getattr(given, "path", None) if given is not None else None,
             "defer_below": getattr(args, "defer_below", None), "rerun": getattr(args, "rerun", None)}
    doc = run_record.record(getattr(args, "command", "eval"), run, filter_config,
                            run_record.sim_sections(sim, drv, labels, ev, dmc, buildings, blocked),
                            learned=learned, paths=paths, start=start)
    return run_record.write(out, doc)


def cmd_eval(args) -> int:
    from .config import load_driver_metrics
    from .evaluation import markdown_table, run_eval, summarise, write_tables

    if args.from_episodes and not getattr(args, "rerun", None):
        from .evaluation import read_episodes, write_driver_tables

        # runs nothing, so it writes no run.yaml (the folder's run.yaml, if any, stays the run's)
        dmc = load_driver_metrics(args.sim_config)
        paths = write_driver_tables(read_episodes(args.from_episodes), Path(args.out), dmc)
        print(f"wrote {', '.join(str(p) for p in paths.values())}")
        return 0
    from .run_record import started

    start = started()
    register_learned()
    settings = rerun_settings(args) if getattr(args, "rerun", None) else eval_settings(args)
    kwargs = {k: v for k, v in settings.items() if k not in ("labels", "eval")}
    rows = run_eval(progress=not args.no_progress, **kwargs)
    paths = write_tables(rows, args.out, settings["metrics_config"])
    run = {k: settings[k] for k in ("selectors", "families", "n", "seed", "duration")}
    paths["run"] = _write_run_yaml(args, args.out, run, settings["filter_config"],
                                   (settings["sim"], settings["driver_params"], settings["labels"], settings["eval"],
                                    settings["metrics_config"], settings["buildings"], settings["blocked"]),
                                   settings["selectors"], settings["selector_options"], start)
    sys.stdout.write(markdown_table(summarise(rows)))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def register(subparsers) -> None:
    """Add ``sim`` and ``eval`` to the mbcbf command."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--config", default=DEFAULT_FILTER_YAML,
                        help="filter YAML (section 'filter'; a run.yaml's filter section too)")
    common.add_argument("--sim-config", default=str(SIM_YAML), help="simulation YAML (config/sim.yaml)")
    common.add_argument("--overlay", type=overlay_arg, default=None, metavar="PATH",
                        help="a node-keyed YAML as the launch files load it, e.g. config/scene_building.yaml (the "
                             "building profile): its safety_filter.filter section over --config's filter, key by key, "
                             "and its static_obstacles.margin as the building families' margin")
    common.add_argument("--walls-as-discs", type=float, default=None, metavar="M",
                        help="the filter sees walls and box edges as discs every M metres (the discs-only baseline; "
                             "default: config/sim.yaml sim.walls_as_discs)")
    common.add_argument("--model", default=None, metavar="PATH",
                        help="intention model for the 'learned' selector (default models/intent-lstm.pt)")
    common.add_argument("--intention-config", type=intention_predictor, default=None, metavar="PATH",
                        help="intention YAML whose 'predictor' section (defer_below, warmup, hysteresis, ...) the "
                             "'learned' selector runs with (default config/intention.yaml; the model's features "
                             "come from the model file)")
    common.add_argument("--defer-below", type=defer_below_arg, default=None, metavar="P",
                        help="the 'learned' selector requests least intervention while the model's top softmax "
                             "probability is below P, in [0, 1] (0: never defer; default: the intention YAML's "
                             "predictor.defer_below)")
    p = subparsers.add_parser("sim", parents=[common], help="simulate one scenario and plot it",
                              description="Run one scenario and write metrics.json, steps.csv (the run step by "
                                          "step), trajectory.png, safety.png, backup.png and run.yaml (what the run "
                                          "ran with).")
    p.add_argument("scenario", help="scenario YAML, a name under config/scenarios/ (e.g. pass-left), or FAMILY/INDEX "
                                    "(e.g. lab/12): row INDEX of an `mbcbf eval --families FAMILY` run's episodes.csv")
    p.add_argument("--selector", default="0", help="0|1|2|least-intervention|oracle|learned (default 0)")
    p.add_argument("--seed", type=int, default=0,
                   help="episode seed (driver and odometry noise); for FAMILY/INDEX the eval's --seed (the episode "
                        "runs with seed + INDEX, as that eval ran it)")
    p.add_argument("--duration", type=float, default=None, help="override the scenario's duration [s]")
    p.add_argument("--hindsight", action="store_true", help="also compute hindsight labels (slow)")
    p.add_argument("--out", default=None, help="output folder (default out/sim-<scenario>-<selector>)")
    p.set_defaults(func=cmd_sim)
    p = subparsers.add_parser("eval", parents=[common], help="compare selectors on seeded scenarios",
                              description="Run N seeded random scenarios (or N per named family) for each selector; "
                                          "write summary.md, summary.csv, episodes.csv, reach.png (random), "
                                          "families.png, the driver metrics driver.md, driver.csv, driver.png, "
                                          "and run.yaml: what the run ran with (mbcbf.sim.run_record).")
    p.add_argument("--n", type=int, default=None,
                   help="number of random scenarios, or of scenarios per family (default: config/sim.yaml)")
    p.add_argument("--families", default=None,
                   help="'all' (open space), 'buildings' (corridor, doorway, doorway-narrow, room, lab) or a "
                        "comma-separated list of the named families of mbcbf.sim.families instead of random scenarios")
    p.add_argument("--seed", type=int, default=None, help="base seed (default: config/sim.yaml)")
    p.add_argument("--selectors", default=None, help="comma-separated, e.g. 0,1,2,least-intervention,oracle")
    p.add_argument("--duration", type=float, default=None, help="episode length [s]")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--from-episodes", default=None, metavar="CSV",
                   help="run nothing: write the driver tables (driver.md, driver.csv, driver.png) of an "
                        "episodes.csv an earlier eval wrote")
    p.add_argument("--rerun", default=None, metavar="RUN_YAML",
                   help="run the evaluation an earlier run's run.yaml records, with every setting from it (the "
                        "configs as used, the model checked by its sha256); only --out and --no-progress may be "
                        "given with it")
    p.add_argument("--out", default="out/eval", help="output folder (default out/eval)")
    p.set_defaults(func=cmd_eval)

"""``mbcbf sim`` and ``mbcbf eval``: the simulation's command line (registered in mbcbf.cli.AREAS)."""
import argparse
import json
import sys
from pathlib import Path

from .config import CONFIG_DIR, SIM_YAML


def register_learned() -> bool:
    """The composition root: import the intention estimator, which registers the "learned" selector.

    False (and nothing registered) when the intention package is not there.
    """
    from .selectors import LEARNED_MODULE

    try:
        __import__(LEARNED_MODULE)
    except ModuleNotFoundError as err:
        if err.name is not None and LEARNED_MODULE.startswith(err.name):
            return False
        raise
    return True


def _selector_list(text: str):
    from .selectors import parse_spec

    return [parse_spec(s) for s in text.split(",") if s.strip()]


def _filter_config(path):
    from .. import FilterConfig

    return FilterConfig.from_yaml(path) if path else FilterConfig()


def _with_walls(sim, args):
    """SimConfig with ``--walls-as-discs`` applied (when given)."""
    import dataclasses

    spacing = getattr(args, "walls_as_discs", None)
    return sim if spacing is None else dataclasses.replace(sim, walls_as_discs=spacing)


def cmd_sim(args) -> int:
    from .config import load_sim_yaml
    from .episode import run_episode
    from .plots import write_report
    from .scenarios import load_scenario
    from .selectors import parse_spec

    register_learned()
    sim, drv, labels, _ = load_sim_yaml(args.sim_config)
    sim = _with_walls(sim, args)
    scenario = load_scenario(args.scenario)
    ep = run_episode(scenario, selector=parse_spec(args.selector), seed=args.seed,
                     filter_config=_filter_config(args.config), sim=sim, driver_params=drv,
                     hindsight=labels if args.hindsight else None, duration=args.duration,
                     selector_options=_learned_options(args) if parse_spec(args.selector) == "learned" else None)
    out = Path(args.out) if args.out else Path("out") / f"sim-{scenario.name}-{ep.selector}"
    paths = write_report(ep, out)
    m = ep.metrics()
    print(json.dumps({k: m[k] for k in ("scenario", "selector", "reached_goal", "time_to_goal", "min_h",
                                        "mean_intervention", "fallbacks", "switches")}))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def _learned_options(args):
    """Options for the "learned" selector from the command line (``--model PATH``)."""
    return {"model": args.model} if getattr(args, "model", None) else {}


def _learned_ready(config_path, options=None) -> bool:
    """Whether the "learned" selector can be built now; says why not on stderr."""
    from .. import BackupFilter
    from .selectors import LEARNED, SelectorContext, make_selector

    try:
        make_selector(LEARNED, SelectorContext(BackupFilter(_filter_config(config_path))), **(options or {}))
    except ValueError as err:  # no intention module, or no usable model file
        print(f"mbcbf eval: leaving out selector 'learned': {err}", file=sys.stderr)
        return False
    return True


def cmd_eval(args) -> int:
    from .config import load_driver_metrics, load_sim_yaml
    from .evaluation import markdown_table, run_eval, summarise, write_tables
    from .selectors import LEARNED

    dmc = load_driver_metrics(args.sim_config)
    if args.from_episodes:
        from .evaluation import read_episodes, write_driver_tables

        paths = write_driver_tables(read_episodes(args.from_episodes), Path(args.out), dmc)
        print(f"wrote {', '.join(str(p) for p in paths.values())}")
        return 0
    register_learned()
    sim, drv, _, ev = load_sim_yaml(args.sim_config)
    sim = _with_walls(sim, args)
    if args.selectors:
        selectors = _selector_list(args.selectors)
    else:
        selectors = list(ev.selectors)
        if LEARNED not in selectors and _learned_ready(args.config, _learned_options(args)):
            selectors.append(LEARNED)
    n = args.n if args.n is not None else ev.n
    seed = args.seed if args.seed is not None else ev.seed
    families = None
    if args.families:
        from .families import family_names

        families = family_names(args.families)
    from .config import load_buildings

    rows = run_eval(n, selectors, seed=seed, duration=args.duration if args.duration is not None else ev.duration,
                    filter_config=_filter_config(args.config), sim=sim, driver_params=drv,
                    progress=not args.no_progress, selector_options=_learned_options(args), families=families,
                    metrics_config=dmc, buildings=load_buildings(args.sim_config))
    paths = write_tables(rows, args.out, dmc)
    sys.stdout.write(markdown_table(summarise(rows)))
    print(f"wrote {', '.join(paths.values())}")
    return 0


def register(subparsers) -> None:
    """Add ``sim`` and ``eval`` to the mbcbf command."""
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--config", default=str(CONFIG_DIR / "default.yaml"), help="filter YAML (section 'filter')")
    common.add_argument("--sim-config", default=str(SIM_YAML), help="simulation YAML (config/sim.yaml)")
    common.add_argument("--walls-as-discs", type=float, default=None, metavar="M",
                        help="the filter sees walls and box edges as discs every M metres (the discs-only baseline; "
                             "default: config/sim.yaml sim.walls_as_discs)")
    common.add_argument("--model", default=None, metavar="PATH",
                        help="intention model for the 'learned' selector (default models/intent-lstm.pt)")
    p = subparsers.add_parser("sim", parents=[common], help="simulate one scenario and plot it",
                              description="Run one scenario and write metrics.json, trajectory.png, safety.png "
                                          "and backup.png.")
    p.add_argument("scenario", help="scenario YAML, or a name under config/scenarios/ (e.g. pass-left)")
    p.add_argument("--selector", default="0", help="0|1|2|least-intervention|oracle|learned (default 0)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (driver and odometry noise)")
    p.add_argument("--duration", type=float, default=None, help="override the scenario's duration [s]")
    p.add_argument("--hindsight", action="store_true", help="also compute hindsight labels (slow)")
    p.add_argument("--out", default=None, help="output folder (default out/sim-<scenario>-<selector>)")
    p.set_defaults(func=cmd_sim)
    p = subparsers.add_parser("eval", parents=[common], help="compare selectors on seeded scenarios",
                              description="Run N seeded random scenarios (or N per named family) for each selector; "
                                          "write summary.md, summary.csv, episodes.csv, reach.png (random), "
                                          "families.png and the driver metrics driver.md, driver.csv, driver.png.")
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
    p.add_argument("--out", default="out/eval", help="output folder (default out/eval)")
    p.set_defaults(func=cmd_eval)

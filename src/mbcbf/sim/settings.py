"""What ``mbcbf sim`` and ``mbcbf eval`` run with: the filter config (with ``--overlay``), the selector list, the
walls-as-discs override, and ``mbcbf eval``'s settings from the command line or from an earlier run's run.yaml
(``--rerun``)."""
import argparse
import sys

from .config import CONFIG_DIR, SIM_YAML
from .learned_flags import check_predictor, learned_options, learned_ready, predictor_flags_unused

DEFAULT_FILTER_YAML = str(CONFIG_DIR / "default.yaml")


def selector_list(text: str):
    from .selectors import parse_spec

    return [parse_spec(s) for s in text.split(",") if s.strip()]


def filter_config_of(path, overlay=None):
    """FilterConfig of the filter YAML ``path`` (None: the defaults), with a node-keyed ``overlay``'s
    safety_filter.filter section over it (``--overlay``: the building profile of config/scene_building.yaml)."""
    from .. import FilterConfig
    from ..config import DEFAULT_FILTER_CONFIG

    if not path and not overlay:
        return FilterConfig()
    return FilterConfig.from_yaml(path or DEFAULT_FILTER_CONFIG, overlay=overlay)


def overlay_arg(text: str) -> str:
    """``--overlay``: a readable YAML mapping that sets the filter or the building margin (a typo'd file or one
    with neither is refused, so the run does not silently ignore it)."""
    from ..config import OVERLAY_FILTER_KEYS, overlay_section

    try:
        found = overlay_section(text, *OVERLAY_FILTER_KEYS) or overlay_section(text, "static_obstacles").get("margin")
    except (OSError, ValueError) as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    if not found:
        raise argparse.ArgumentTypeError(f"{text}: sets neither safety_filter.filter nor static_obstacles.margin")
    return text


def with_walls(sim, args):
    """SimConfig with ``--walls-as-discs`` applied (when given)."""
    import dataclasses

    spacing = getattr(args, "walls_as_discs", None)
    return sim if spacing is None else dataclasses.replace(sim, walls_as_discs=spacing)


def eval_settings(args):
    """What ``mbcbf eval`` runs with, from the command line: a mapping of run_eval's keyword arguments
    (selectors, n, seed, duration, families, filter_config, sim, driver_params, selector_options, metrics_config,
    buildings, blocked) and ``labels``, ``eval``."""
    from .config import load_blocked, load_buildings, load_driver_metrics, load_sim_yaml
    from .selectors import LEARNED

    check_predictor(args, learned_options(args))
    sim, drv, labels, ev = load_sim_yaml(args.sim_config)
    sim = with_walls(sim, args)
    if args.selectors:
        selectors = selector_list(args.selectors)
    else:
        selectors = list(ev.selectors)
        if LEARNED not in selectors and learned_ready(args.config, learned_options(args), args.overlay):
            selectors.append(LEARNED)
    predictor_flags_unused(args, selectors)
    families = None
    if args.families:
        from .families import family_names

        families = family_names(args.families)
    return {"selectors": selectors, "n": args.n if args.n is not None else ev.n,
            "seed": args.seed if args.seed is not None else ev.seed,
            "duration": args.duration if args.duration is not None else ev.duration, "families": families,
            "filter_config": filter_config_of(args.config, args.overlay), "sim": sim, "driver_params": drv,
            "selector_options": learned_options(args), "metrics_config": load_driver_metrics(args.sim_config),
            "buildings": load_buildings(args.sim_config, args.overlay), "blocked": load_blocked(args.sim_config),
            "labels": labels, "eval": ev}


# flags --rerun takes from run.yaml (and --from-episodes)
RERUN_EXCLUSIVE = ("n", "seed", "families", "selectors", "duration", "model", "intention_config", "defer_below",
                   "walls_as_discs", "from_episodes", "overlay")


def rerun_error(message: str):
    print(f"mbcbf eval: error: argument --rerun: {message}", file=sys.stderr)
    raise SystemExit(2)


def rerun_settings(args):
    """``eval_settings`` from an earlier run's run.yaml (``--rerun PATH``): every setting is the record's; a flag
    that would change one is refused, and so is a model whose sha256 differs; another commit or a dirty tree is
    warned about."""
    from . import run_record
    from .selectors import parse_spec

    clash = ["--" + name.replace("_", "-") for name in RERUN_EXCLUSIVE if getattr(args, name, None) is not None]
    clash += [flag for flag, dest, default in (("--config", "config", DEFAULT_FILTER_YAML),
                                               ("--sim-config", "sim_config", str(SIM_YAML)))
              if str(getattr(args, dest)) != default]
    if clash:
        rerun_error(f"takes every setting from the run.yaml; cannot be combined with {', '.join(clash)}")
    try:
        doc = run_record.read(args.rerun)
        if doc["command"] != "eval":
            raise ValueError(f"{args.rerun} records an 'mbcbf {doc['command']}' run, not an eval")
        c = run_record.configs(doc)
        options = run_record.selector_options(doc)
    except (OSError, ValueError, TypeError, KeyError) as err:
        rerun_error(str(err))
    for note in run_record.differences(doc):
        print(f"mbcbf eval: --rerun: note: {note}; the numbers may differ", file=sys.stderr)
    run = doc["run"]
    return {"selectors": [parse_spec(str(s)) for s in run["selectors"]], "n": int(run["n"]),
            "seed": int(run["seed"]), "duration": float(run["duration"]), "families": run["families"],
            "filter_config": c["filter"], "sim": c["sim"], "driver_params": c["driver"],
            "selector_options": options or {}, "metrics_config": c["driver_metrics"], "buildings": c["buildings"],
            "blocked": c["blocked"], "labels": c["labels"], "eval": c["eval"]}

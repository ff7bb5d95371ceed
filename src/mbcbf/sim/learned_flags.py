"""The "learned" selector's command-line flags of ``mbcbf sim`` / ``mbcbf eval`` (``--model``, ``--intention-config``,
``--defer-below``): their argparse types, the selector options they make, their checks, and the composition root
that registers the selector (mbcbf.sim.selectors)."""
import argparse
import sys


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


INTENTION_YAML = ("config", "intention.yaml")  # repo_path of the intention YAML the "learned" selector reads


class PredictorSection(dict):
    """The predictor section of an intention YAML, and ``path``, the file it came from."""

    path = ""


def intention_predictor(path: str) -> PredictorSection:
    """argparse type of ``--intention-config``: the ``predictor`` section of that intention YAML, as a mapping (its
    keys and values are checked by the learned selector's ``check_options`` before anything runs:
    ``check_predictor``); a missing file, invalid YAML or a missing section is an error naming the flag."""
    from ..config import yaml_section

    try:
        section = PredictorSection(yaml_section(path, "predictor"))
    except OSError as err:
        raise argparse.ArgumentTypeError(f"cannot read {path!r}: {err.strerror or err}") from None
    except ValueError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    section.path = path
    return section


def defer_below_arg(text: str) -> float:
    """argparse type of ``--defer-below``: a number in [0, 1] (PredictorConfig.defer_below's rule)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number in [0, 1]; got {text!r}") from None
    if not 0.0 <= value <= 1.0:  # NaN fails too
        raise argparse.ArgumentTypeError(f"must be in [0, 1] (0: never defer); got {text!r}")
    return value


def learned_options(args):
    """Options for the "learned" selector from the command line: ``--model PATH``, and ``predictor`` (a mapping)
    when ``--intention-config PATH`` or ``--defer-below P`` is given: that file's predictor section (default
    config/intention.yaml's) with defer_below replaced by P.  Without them the selector reads config/intention.yaml
    itself."""
    from ..config import repo_path, yaml_section

    options = {"model": args.model} if getattr(args, "model", None) else {}
    predictor = getattr(args, "intention_config", None)
    defer = getattr(args, "defer_below", None)
    if defer is not None:
        predictor = dict(yaml_section(repo_path(*INTENTION_YAML), "predictor") if predictor is None else predictor,
                         defer_below=defer)
    if predictor is not None:
        options["predictor"] = predictor
    return options


def check_predictor(args, options) -> None:
    """Refuse a bad predictor (from --intention-config / --defer-below) before anything runs, naming the flag:
    the registered "learned" factory's ``check_options`` (mbcbf.sim.selectors.check_options) validates it."""
    from .selectors import LEARNED, check_options

    if "predictor" not in options:
        return
    try:
        check_options(LEARNED, predictor=options["predictor"])
    except (TypeError, ValueError) as err:
        given = getattr(args, "intention_config", None)
        if given is not None:
            flag = "--intention-config"
            path = getattr(given, "path", "")
            err = f"{path}: {err}" if path else err
        else:
            flag = f"--defer-below (with {'/'.join(INTENTION_YAML)}'s predictor)"
        print(f"mbcbf {getattr(args, 'command', 'eval')}: error: argument {flag}: {err}", file=sys.stderr)
        raise SystemExit(2) from None


def predictor_flags_unused(args, selectors) -> None:
    """Say on stderr when --intention-config / --defer-below are given but no 'learned' selector runs."""
    from .selectors import LEARNED

    given = [flag for flag, dest in (("--intention-config", "intention_config"), ("--defer-below", "defer_below"))
             if getattr(args, dest, None) is not None]
    if given and LEARNED not in selectors:
        print(f"mbcbf {getattr(args, 'command', 'eval')}: {' and '.join(given)} only set the 'learned' selector, "
              "which this run does not include", file=sys.stderr)


def learned_ready(config_path, options=None, overlay=None) -> bool:
    """Whether the "learned" selector can be built now (on the filter of ``config_path`` with ``overlay``); says why
    not on stderr."""
    from .. import BackupFilter
    from .selectors import LEARNED, SelectorContext, make_selector
    from .settings import filter_config_of

    try:
        make_selector(LEARNED, SelectorContext(BackupFilter(filter_config_of(config_path, overlay))),
                      **(options or {}))
    except ValueError as err:  # no intention module, or no usable model file
        print(f"mbcbf eval: leaving out selector 'learned': {err}", file=sys.stderr)
        return False
    return True

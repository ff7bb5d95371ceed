"""``mbcbf intent dataset | train | eval``: simulated or rosbag data, training, evaluation.

    mbcbf intent dataset --source sim --out out/intent/sim.npz                      (training family "base")
    mbcbf intent dataset --source families --out out/intent/families.npz            (the held-out families)
    mbcbf intent dataset --source bags --bags run1.bag run2.bag --out out/intent/robot.npz
    mbcbf intent train --data out/intent/sim.npz --out models/intent-lstm.pt --plot models/intent-lstm-training.png \\
        --card models/intent-lstm.md
    mbcbf intent eval --model models/intent-lstm.pt --data out/intent/families.npz --card models/intent-lstm.md
"""
import json
import os
import shlex
import sys
import time

from ..config import DEFAULT_CONFIG
from ..model import DEFAULT_MODEL

ROBOT_CONFIG = os.path.join(os.path.dirname(DEFAULT_CONFIG), "robot.yaml")  # base_in_imu for --source bags


def _command() -> str:
    return "mbcbf " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def _cfg(args):
    from dataclasses import replace

    from ..config import load_config

    cfg = load_config(args.config)
    if getattr(args, "episodes", None):
        cfg = replace(cfg, simdata=replace(cfg.simdata, episodes=args.episodes),
                      families=replace(cfg.families, episodes=args.episodes))
    if getattr(args, "labels", None):
        cfg = replace(cfg, simdata=replace(cfg.simdata, labels=args.labels))
    if getattr(args, "seed", None) is not None:
        cfg = replace(cfg, simdata=replace(cfg.simdata, seed=args.seed), families=replace(cfg.families, seed=args.seed))
    if getattr(args, "families", None):
        cfg = replace(cfg, families=replace(cfg.families, names=args.families))
    if getattr(args, "epochs", None):
        cfg = replace(cfg, training=replace(cfg.training, epochs=args.epochs))
    return cfg


def _base_in_imu(args):
    """The base_in_imu of --robot-config (config/robot.yaml): the pose the filter used on the robot."""
    from ...config import load_yaml
    from ...ros.params import base_in_imu

    return base_in_imu(load_yaml(args.robot_config).get("base_in_imu"))


def cmd_dataset(args) -> int:
    import numpy as np

    from .pipeline import bag_windows, family_windows, sim_windows

    cfg = _cfg(args)
    t0 = time.perf_counter()
    if args.source == "sim":
        ws = sim_windows(cfg, progress=not args.quiet)
    elif args.source == "families":
        ws = family_windows(cfg, progress=not args.quiet)
    elif args.source == "validation":
        from ..model import ModelLoadError, load_model
        from .simdata import validation_windows

        try:
            ws = validation_windows(load_model(args.model), cfg)
        except (ModelLoadError, ValueError) as exc:
            print(f"mbcbf intent dataset: {exc}", file=sys.stderr)
            return 2
    else:
        if not args.bags:
            print("mbcbf intent dataset: --source bags needs --bags FILE [FILE ...]", file=sys.stderr)
            return 2
        from .bags import BagTopics

        topics = BagTopics(**{k: v for k, v in (("odom", args.odom_topic), ("cmd", args.cmd_topic),
                                                ("label", args.label_topic), ("obstacles", args.obstacles_topic),
                                                ("status", args.status_topic)) if v}, base=_base_in_imu(args))
        try:
            ws = bag_windows(args.bags, cfg, topics)
        except ValueError as exc:  # an unreadable bag (e.g. unindexed: the command that recovers it)
            print(f"mbcbf intent dataset: {exc}", file=sys.stderr)
            return 2
    ws.info["command"] = _command()
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    ws.save(args.out)
    late = ws.info.get("late_labels") or []
    for flag in late:
        print(f"late label: {flag}", file=sys.stderr)
    if late:
        print(f"mbcbf intent dataset: {len(late)} label press(es) came more than {cfg.label_check.max_lag:g} s after "
              "the motion they label began (config/intention.yaml, label_check): check the bag, or relabel",
              file=sys.stderr)
    counts = np.bincount(ws.y, minlength=cfg.model.n_backups).tolist()
    print(f"{len(ws)} windows from {len(ws.episodes)} episodes (labels per backup {counts}) "
          f"in {time.perf_counter() - t0:.1f} s -> {args.out}")
    return 0


def cmd_train(args) -> int:
    from ..calibration import calibration_report
    from ..model import save_model
    from .dataset import WindowSet
    from .pipeline import fit, model_card, report
    from .train import plot_history

    cfg = _cfg(args)
    parts = [WindowSet.load(p) for p in args.data]
    ws = WindowSet.concat(parts)
    val = WindowSet.load(args.val_data) if args.val_data else None
    command = _command() if args.record_command else None
    meta = {"name": os.path.basename(args.out), "data": ", ".join(os.path.basename(p) for p in args.data),
            "command": command, "data_info": ws.info,
            "val_data": os.path.basename(args.val_data) if args.val_data else None}
    try:
        model, hist, tr, va = fit(ws, cfg, progress=not args.quiet, meta=meta, val=val)
    except ValueError as exc:  # e.g. too few episodes to split
        print(f"mbcbf intent train: {exc}", file=sys.stderr)
        return 2
    save_model(model, args.out)
    print(f"trained on {len(tr)} windows ({len(set(tr.episode.tolist()))} episodes), validated on {len(va)} "
          f"({len(set(va.episode.tolist()))} episodes) in {hist.seconds:.1f} s; kept epoch {hist.best_epoch} of "
          f"{len(hist.val_loss)}{' (stopped early)' if hist.stopped_early else ''} -> {args.out}")
    print(report(model, va))
    calib = calibration_report(model, va, threshold=True)[0]
    print(calib)
    if args.plot:
        plot_history(hist, args.plot)
        print(f"learning curves -> {args.plot}")
    if args.history:
        with open(args.history, "w") as fh:
            json.dump(hist.to_dict(), fh, indent=1)
    if args.card:
        made = [p.info.get("command") for p in parts] + [val.info.get("command") if val is not None else None]
        cmds = [c for c in made if c]
        cmds.append(command or "mbcbf intent train ...")
        with open(args.card, "w") as fh:
            fh.write(model_card(model, va, hist, cmds, curve=args.plot, val_data=meta["val_data"], calibration=calib))
        print(f"model card -> {args.card}")
    return 0


def cmd_eval(args) -> int:
    from ..calibration import calibration_report
    from ..config import load_config
    from ..model import ModelLoadError, load_model
    from .dataset import WindowSet
    from .pipeline import check_compatible, check_latency, family_report, held_out, label_age_report, report
    from .train import predictions

    try:
        model = load_model(args.model, threads=args.threads)
    except ModelLoadError as exc:
        print(f"mbcbf intent eval: {exc}", file=sys.stderr)
        return 2
    ws = WindowSet.load(args.data)
    try:
        check_compatible(model, ws)
        differs = check_latency(model.dataset.latency, ws)
    except ValueError as exc:
        print(f"mbcbf intent eval: {args.data}: {exc}", file=sys.stderr)
        return 2
    if differs:  # allowed (e.g. to compare label conventions), but never silently
        print(f"mbcbf intent eval: warning: {args.data}: {differs}; the accuracy is under the data's labels",
              file=sys.stderr)
    if args.split == "val":
        ws = held_out(ws, model)
    print(f"{args.model} on {args.data} ({args.split})")
    families = ws.info.get("source") == "families"
    if families:
        text, accs = family_report(model, ws)
    else:
        text, accs = report(model, ws), None
    calib, table, _ = calibration_report(model, ws, threshold=ws.info.get("source") == "validation",
                                         defer_below=load_config(args.config).predictor.defer_below)
    ages = label_age_report(ws.y, predictions(model, ws), ws.episode, model.dataset.stride / model.dataset.rate)
    print(text + "\n\n" + calib + "\n\nAccuracy by the time since the label changed:\n\n" + ages)
    if args.reliability:
        from ..calibration import plot_reliability

        plot_reliability([(os.path.basename(args.data), table)], args.reliability,
                         f"{os.path.basename(args.model)} on {os.path.basename(args.data)}")
        print(f"reliability diagram -> {args.reliability}")
    if args.card:
        _card_section(args, model, ws, text, accs, calib, ages)
    return 0


def _card_section(args, model, ws, text: str, accs, calib: str, ages: str) -> None:
    """Write eval's result (accuracy, calibration, accuracy by the label's age) as a section of the model card (and
    store the accuracy)."""
    from ..model import save_model
    from .data_families import STYLE_FAMILIES
    from .pipeline import card_with_section

    src = ws.info.get("source")
    families = src == "families"
    styles = families and set(ws.info.get("families") or []) <= set(STYLE_FAMILIES)
    header = "## Accuracy by held-out driver style" if styles else "## Accuracy by held-out family" if families else \
        f"## Accuracy on `{os.path.basename(args.data)}`"
    what = f"({src}: {', '.join(ws.info.get('bags', []))})" if src == "bags" else f"({src})"
    cmds = "\n".join(c for c in (ws.info.get("command"), _command()) if c)
    body = f"Data {what}, made and evaluated by\n```\n{cmds}\n```\n\n" + (text if families else f"```\n{text}\n```")
    body += "\n\nCalibration (mbcbf.intention.calibration):\n\n" + calib
    if args.reliability:
        body += f"\n\nReliability diagram: `{os.path.basename(args.reliability)}`."
    body += ("\n\nAccuracy by the time since the window's label last changed (errors right after a press -- the "
             "label changed, the motion not yet -- against errors in steady driving):\n\n" + ages)
    with open(args.card) as fh:
        card = fh.read()
    with open(args.card, "w") as fh:
        fh.write(card_with_section(card, header, body))
    print(f"model card section '{header}' -> {args.card}")
    if families and args.store and not styles:
        model.meta["family_accuracy"] = accs
        save_model(model, args.model)
        print(f"per-family accuracy stored in {args.model}'s metadata")


def register(subparsers) -> None:
    p = subparsers.add_parser("intent", help="driver-intention estimator: dataset, train, eval")
    sub = p.add_subparsers(dest="intent_command", required=True)

    d = sub.add_parser("dataset", help="build labelled windows from the simulator or from rosbags")
    d.add_argument("--source", choices=("sim", "families", "bags", "validation"), default="sim",
                   help="sim: the training family; families: the evaluation families; bags: rosbags; validation: "
                        "the validation episodes of --model, regenerated (to choose predictor.defer_below)")
    d.add_argument("--model", default=DEFAULT_MODEL, help="with --source validation (default %(default)s)")
    d.add_argument("--bags", nargs="*", default=[], help="rosbag files (with --source bags)")
    d.add_argument("--out", required=True, help="output .npz")
    d.add_argument("--episodes", type=int, help="synthetic episodes (per family with --source families)")
    d.add_argument("--seed", type=int, help="seed of the first synthetic episode (default: config)")
    d.add_argument("--families", help="held-out | all | comma-separated names (default: config families.names)")
    d.add_argument("--labels", choices=("driver", "hindsight"),
                   help="synthetic labels (default: config simdata.labels)")
    for name in ("odom", "cmd", "label", "obstacles", "status"):
        d.add_argument(f"--{name}-topic", help=f"bag topic of the {name} messages")
    d.add_argument("--robot-config", default=ROBOT_CONFIG,
                   help="YAML whose base_in_imu is applied to the bags' odometry, as the filter did "
                        "(default: %(default)s)")
    d.set_defaults(func=cmd_dataset)

    t = sub.add_parser("train", help="train the LSTM-DNN on a dataset (split by episode, or --val-data)")
    t.add_argument("--data", required=True, nargs="+", help=".npz file(s) from `mbcbf intent dataset` (joined)")
    t.add_argument("--val-data", help="validate on this .npz instead of a split of --data (small data sets)")
    t.add_argument("--out", required=True, help="model file to write (.pt)")
    t.add_argument("--plot", help="learning-curve figure to write (.png)")
    t.add_argument("--history", help="per-epoch curves to write (.json)")
    t.add_argument("--card", help="model card to write (.md)")
    t.add_argument("--epochs", type=int, help="override training.epochs")
    t.add_argument("--no-record-command", dest="record_command", action="store_false",
                   help="do not store the command line in the model's metadata")
    t.set_defaults(func=cmd_train)

    e = sub.add_parser("eval", help="accuracy and confusion matrix of a model on a dataset (per family)")
    e.add_argument("--model", required=True)
    e.add_argument("--data", required=True)
    e.add_argument("--split", choices=("val", "all"), default="all",
                   help="val: only the episodes the model was validated on")
    e.add_argument("--card", help="write the result as a section of this model card")
    e.add_argument("--store", action="store_true", help="with --card and families: keep the per-family "
                   "accuracy in the model file's metadata (the intention node logs it)")
    e.add_argument("--reliability", help="reliability diagram to write (.png)")
    e.add_argument("--threads", type=int, default=1)
    e.set_defaults(func=cmd_eval)

    for q in (d, t, e):
        q.add_argument("--config", default=DEFAULT_CONFIG, help="intention YAML (default config/intention.yaml)")
        q.add_argument("--quiet", action="store_true", help="no progress bars")

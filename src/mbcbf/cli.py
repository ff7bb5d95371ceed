"""The ``mbcbf`` command line: one subcommand group per area.

Each area module exposes ``register(subparsers)``, which adds its subcommands and sets
``func`` on their parsers.
"""
import argparse
import sys
from typing import List, Optional

AREAS: List[str] = ["mbcbf.intention.training.cli", "mbcbf.sim.cli"]  # modules with register(subparsers)


def build_parser() -> argparse.ArgumentParser:
    import importlib

    parser = argparse.ArgumentParser(prog="mbcbf", description="multiple-backup CBF safety filter tools")
    sub = parser.add_subparsers(dest="command", required=True)
    for name in AREAS:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Optional[List[str]] = None) -> int:
    args = build_parser().parse_args(argv)
    rc = args.func(args)
    return 0 if rc is None else int(rc)


if __name__ == "__main__":
    sys.exit(main())

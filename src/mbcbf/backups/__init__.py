"""Backup controllers by name; index i of a backup set is k_bi.

The paper's three keep indices 0-2 in every set (the intention model's three outputs mean them):
k_b0 turn away and drive forward, k_b1 straight away, k_b2 turn toward and reverse.  k_b3 (stop and
hold, mbcbf.backups.stop) and "sidestep" (step out of an approaching person's lane, then stop,
mbcbf.backups.sidestep) are for confined space; the model never outputs them, the filter reaches them as
fallbacks and through the anti-blocking law (docs/backups.md).
"""
from typing import Sequence, Tuple

from .base import BackupController
from .sidestep import SIDESTEP
from .stop import STOP
from .straight_away import STRAIGHT_AWAY
from .turn_away import TURN_AWAY, TURN_TOWARD_REVERSE

BACKUPS = {  # name in FilterConfig.backups (config/default.yaml) -> controller
    "turn_away": TURN_AWAY,
    "straight_away": STRAIGHT_AWAY,
    "turn_toward_reverse": TURN_TOWARD_REVERSE,
    "stop": STOP,
    "sidestep": SIDESTEP,
}
PAPER_BACKUPS = ("turn_away", "straight_away", "turn_toward_reverse")  # k_b0..k_b2, the model's outputs
DEFAULT_BACKUP_NAMES = PAPER_BACKUPS + ("stop",)
DEFAULT_BACKUPS = tuple(BACKUPS[n] for n in DEFAULT_BACKUP_NAMES)
PAPER_SET = tuple(BACKUPS[n] for n in PAPER_BACKUPS)


def evasive(controller: BackupController) -> bool:
    """Whether a controller moves the robot away (the paper's three); a holding one (stop) is not."""
    return bool(getattr(controller, "evasive", True))


def backup_set(names: Sequence[str]) -> Tuple[BackupController, ...]:
    """The controllers named, in order; the paper's three must come first, in the paper's order."""
    names = tuple(names)
    unknown = [n for n in names if n not in BACKUPS]
    if unknown:
        raise ValueError(f"unknown backups {unknown}; known: {', '.join(BACKUPS)}")
    if len(set(names)) != len(names):
        raise ValueError(f"backups must not repeat; got {list(names)}")
    if names[:len(PAPER_BACKUPS)] != PAPER_BACKUPS:
        raise ValueError(f"backups must start with the paper's {list(PAPER_BACKUPS)} (k_b0-k_b2, the intention "
                         f"model's outputs) in that order; got {list(names)}")
    return tuple(BACKUPS[n] for n in names)


__all__ = ["BACKUPS", "BackupController", "DEFAULT_BACKUPS", "DEFAULT_BACKUP_NAMES", "PAPER_BACKUPS", "PAPER_SET",
           "SIDESTEP", "STOP", "STRAIGHT_AWAY", "TURN_AWAY", "TURN_TOWARD_REVERSE", "backup_set", "evasive"]

"""Backup controllers; index i in DEFAULT_BACKUPS is the paper's k_bi."""
from .base import BackupController
from .straight_away import STRAIGHT_AWAY
from .turn_away import TURN_AWAY, TURN_TOWARD_REVERSE

DEFAULT_BACKUPS = (TURN_AWAY, STRAIGHT_AWAY, TURN_TOWARD_REVERSE)

__all__ = ["BackupController", "DEFAULT_BACKUPS", "STRAIGHT_AWAY", "TURN_AWAY", "TURN_TOWARD_REVERSE"]

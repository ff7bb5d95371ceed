"""Pad buttons -> backup labels: a press (rising edge) of ``buttons[i]`` labels backup k_b{i}.

Used while collecting data (the driver says which backup matches what he or she intends) and, optionally,
as a manual override of the backup choice.  An optional ``least_intervention_button`` gives
mbcbf.LEAST_INTERVENTION, the request for the filter's least-intervention selector (on the wire it is
-1: mbcbf.ros.conversions.request_to_wire).
"""
from typing import List, Optional, Sequence, Union

from ..supervisor import LEAST_INTERVENTION


class LabelButtons:
    """buttons: pad button index per backup (length n_backups, distinct, >= 0);
    least_intervention_button: -1 for none."""

    def __init__(self, buttons: Sequence[int], least_intervention_button: int = -1):
        buttons = [int(b) for b in buttons]
        if not buttons or min(buttons) < 0 or len(set(buttons)) != len(buttons) \
                or least_intervention_button in buttons:
            raise ValueError(f"label buttons must be distinct indices >= 0, apart from least_intervention_button; "
                             f"got {buttons}, least_intervention_button {least_intervention_button}")
        self.buttons = buttons
        self.least_intervention_button = int(least_intervention_button)
        self._previous: List[int] = []

    def step(self, pressed: Sequence[int]) -> Optional[Union[int, str]]:
        """pressed: the Joy buttons.  Returns the backup index newly pressed (the lowest one if several),
        LEAST_INTERVENTION for least_intervention_button, or None."""
        previous = self._previous
        self._previous = list(pressed)

        def rising(index: int) -> bool:
            now = index < len(pressed) and bool(pressed[index])
            return now and not (index < len(previous) and bool(previous[index]))

        for backup, index in enumerate(self.buttons):
            if rising(index):
                return backup
        if self.least_intervention_button >= 0 and rising(self.least_intervention_button):
            return LEAST_INTERVENTION
        return None

"""Pad buttons -> backup labels: a press (rising edge) of ``buttons[i]`` labels backup k_b{i}.

Used while collecting data (the driver says which backup matches what he or she intends) and, optionally,
as a manual override of the backup choice.  An optional ``least_intervention_button`` gives
mbcbf.LEAST_INTERVENTION, the request for the filter's least-intervention selector (on the wire it is
-1: mbcbf.ros.conversions.request_to_wire).
"""
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple, Union

from ..config import FromDict
from ..supervisor import LEAST_INTERVENTION


@dataclass(frozen=True)
class LabelConfig(FromDict):
    """The label buttons' params (nodes/label_buttons; config/xbox.yaml, "label buttons")."""

    label_buttons: Tuple[int, ...] = (2, 3, 1)  # pad button that labels backup k_b0, k_b1, k_b2: X, Y, B
    label_source: str = "joy_button"  # BackupLabel.source of these labels
    manual_override: bool = False  # a label press also requests that backup on /mbcbf/requested_backup
    least_intervention_button: int = -1  # with manual_override: this button requests -1 (-1 = none)

    def __post_init__(self):
        buttons = self.label_buttons
        if isinstance(buttons, (str, bytes)) or not isinstance(buttons, (list, tuple)) \
                or not all(isinstance(b, int) and not isinstance(b, bool) for b in buttons):
            raise ValueError(f"label_buttons.label_buttons must be a list of button indices; got {buttons!r}")
        object.__setattr__(self, "label_buttons", tuple(buttons))
        if not isinstance(self.label_source, str) or not self.label_source:
            raise ValueError(f"label_buttons.label_source must be a non-empty string; got {self.label_source!r}")
        if not isinstance(self.manual_override, bool):
            raise TypeError(f"label_buttons.manual_override must be true or false; got {self.manual_override!r}")
        button = self.least_intervention_button
        if isinstance(button, bool) or not isinstance(button, int) or button < -1:
            raise ValueError(f"label_buttons.least_intervention_button must be a button index or -1; got {button!r}")
        LabelButtons(self.label_buttons, button)  # distinct indices >= 0, apart from least_intervention_button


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

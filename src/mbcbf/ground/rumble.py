"""sensor_msgs/JoyFeedback entries -> the pad's two rumble motors, as the joy node's joy/set_feedback does.

Only TYPE_RUMBLE entries count; id 0 drives the strong (low-frequency) motor and id 1 the weak
(high-frequency) one; intensity is clipped to [0, 1].  Other types and ids are ignored.  The values persist
until the next feedback, so a later message that sets only one motor keeps the other one's level.
"""
from typing import Iterable, Tuple

TYPE_RUMBLE = 1  # sensor_msgs/JoyFeedback.TYPE_RUMBLE
STRONG, WEAK = 0, 1


class RumbleState:
    """The (strong, weak) intensities in [0, 1] last asked for."""

    def __init__(self):
        self.strong = 0.0
        self.weak = 0.0

    def update(self, feedback: Iterable[Tuple[int, int, float]]) -> Tuple[float, float]:
        """feedback: (type, id, intensity) triples.  Returns the new (strong, weak)."""
        for kind, ident, intensity in feedback:
            if kind != TYPE_RUMBLE or ident not in (STRONG, WEAK):
                continue
            value = min(1.0, max(0.0, float(intensity)))
            if ident == STRONG:
                self.strong = value
            else:
                self.weak = value
        return self.strong, self.weak

    @property
    def off(self) -> bool:
        return self.strong == 0.0 and self.weak == 0.0

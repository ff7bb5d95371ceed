"""Parameters of the tracker (config/perception.yaml, section tracker); what they do: mbcbf.perception.tracker,
mbcbf.perception.motion (static versus moving) and mbcbf.perception.boxes."""
import math
from dataclasses import dataclass

from ..config import FromDict


@dataclass(frozen=True)
class TrackerConfig(FromDict):
    """Parameters of the tracker (config/perception.yaml, section tracker)."""

    meas_std: float = 0.03  # std of a detection's centre [m]
    accel_std: float = 0.5  # white-acceleration std of the constant-velocity model [m/s^2]
    init_vel_std: float = 1.0  # velocity std of a new track [m/s]
    gate: float = 9.21  # chi-square gate on d^2 (2 dof; 9.21 = 99 %)
    min_hits: int = 2  # detections before a track is published
    lost_time: float = 0.5  # a confirmed track with no detection for this long is dropped [s]
    radius_smoothing: float = 0.2  # weight of a new detection's radius in the track's average
    robot_buffer: float = 0.45  # added to every radius: half the robot's length [m]
    k_sigma: float = 2.0  # position-uncertainty margin, in standard deviations
    max_margin: float = 0.3  # cap of that margin [m]
    max_speed: float = 2.0  # published velocities are clipped to this [m/s]
    gate_distance: float = 0.0  # detections within this of a track's centre are always gated in [m] (0 = none)
    max_jump: float = 0.6  # ... and detections farther than this never are, whatever the covariance [m]
    tentative_time: float = 0.15  # a tentative track not seen for longer than this is dropped [s]
    ego_match: float = 0.25  # a flat face moving as the sensor's foot on it moves (within this) is still [m/s]
    flat_width: float = 0.1  # a box detection at most this deep is a flat face [m]
    normal_incidence: float = 0.25  # ... seen at normal incidence when |cos(ray, face)| is below this
    induced_min_range: float = 1.5  # ... and farther than this (a near wall returns at any incidence: a segment) [m]
    prove_frames: int = 8  # a track moving this many frames in a row unexplained by the sensor's motion
                           # is a proven mover: the sensor-motion test no longer stills it
    motion_model: str = "cv"  # "cv": one constant-velocity filter; "imm": still + CV models (mbcbf.perception.imm)
    still_std: float = 0.05  # IMM still model: random-walk std of a standing object's centre [m/sqrt(s)]
    switch_rate: float = 1.0  # IMM: rate of switching between still and moving [1/s]
    moving_probability: float = 0.5  # IMM: a track moves when its CV mode probability is above this (0.5: the
                                     # more likely mode)
    moving_speed: float = 0.15  # a track faster than this (and not on static structure) is moving [m/s]
    moving_gate: float = 4.0  # "cv": ... and its velocity significant: v^T P_v^-1 v above this (chi-square, 2 dof)
    moving_hits: int = 5  # ... and it has been detected this often
    moving_window: float = 0.0  # "cv": also evidence of motion, a significant least-squares velocity of its
                                # detected centres over the last this long (mbcbf.perception.motion.windowed):
                                # the filter's own P_v never lets a walker below ~2.4 sigma_v be (0 = off) [s]
    release_distance: float = 0.15  # a track moving significantly this far from where it stood, along its
                                    # velocity, is no longer held still by the static cells it made [m]
    dynamic_threshold: float = 0.5  # ... "not on static structure": average dynamic fraction above this
    dynamic_smoothing: float = 0.3  # weight of a new detection's dynamic fraction in that average
    box_memory: int = 40  # box extents remembered per track (detections); the remembered box never shrinks
    depth_prior: float = 0.5  # a box is taken at least this fraction of its length deep (its far faces are
                              # hidden from a 2D laser; a car is about half as wide as long)
    max_object_radius: float = 0.6  # published radius = min(r_track, this) + robot_buffer + margin [m]
    blind_radius: float = 1.0  # a published track last seen within this of the robot's base is not dropped at
                               # lost_time: the cameras cannot see a body that near (range_min, the rear wedge);
                               # it is kept still where last seen (0 = off) [m] ...
    blind_time: float = 3.0  # ... for at most this long after its last detection (a laser seeing through it
                             # still drops it at once) [s]
    hold_still: bool = False  # true: a still track that misses frames is published where it was last seen, not
                              # predicted with its unproven velocity (its radius still grows with P)
    blind_walk: bool = False  # a moving track kept beside the robot (blind) is published twice: standing where it
                              # was last seen and walking on from there with its velocity (a walker passing the
                              # robot's side was held standing and walked into it)
    held_jump: float = 0.0  # a track published where it was last seen (kept beside the robot, or still with
                            # hold_still) that missed frames takes only a detection within this of that place: its
                            # grown covariance gated in a neighbour's, and the standing person was erased [m] (0: off)

    def __post_init__(self):
        for name in ("hold_still", "blind_walk"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"TrackerConfig.{name} must be true or false; got {getattr(self, name)!r}")
        for name in ("meas_std", "accel_std", "init_vel_std", "gate", "lost_time", "max_speed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number > 0; got {value!r}")
        for name in ("robot_buffer", "k_sigma", "max_margin", "gate_distance", "moving_speed", "max_jump",
                     "induced_min_range",
                     "moving_gate", "tentative_time", "ego_match", "flat_width", "release_distance",
                     "blind_radius", "blind_time", "held_jump", "moving_window"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number >= 0; got {value!r}")
        if not 0 < self.radius_smoothing <= 1:
            raise ValueError(f"TrackerConfig.radius_smoothing must be in (0, 1]; got {self.radius_smoothing!r}")
        for name in ("dynamic_threshold", "dynamic_smoothing", "depth_prior"):
            if not 0 <= getattr(self, name) <= 1:
                raise ValueError(f"TrackerConfig.{name} must be in [0, 1]; got {getattr(self, name)!r}")
        if self.motion_model not in ("imm", "cv"):
            raise ValueError(f"TrackerConfig.motion_model must be 'imm' or 'cv'; got {self.motion_model!r}")
        for name in ("still_std", "switch_rate"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < math.inf:
                raise ValueError(f"TrackerConfig.{name} must be a finite number > 0; got {value!r}")
        if not 0 < self.moving_probability < 1:
            raise ValueError(f"TrackerConfig.moving_probability must be in (0, 1); got {self.moving_probability!r}")
        if not 0 <= self.normal_incidence <= 1:
            raise ValueError(f"TrackerConfig.normal_incidence must be in [0, 1]; got {self.normal_incidence!r}")
        if not 0 < self.max_object_radius < math.inf:
            raise ValueError(f"TrackerConfig.max_object_radius must be > 0; got {self.max_object_radius!r}")
        if isinstance(self.moving_hits, bool) or not isinstance(self.moving_hits, int) or self.moving_hits < 1:
            raise ValueError(f"TrackerConfig.moving_hits must be an integer >= 1; got {self.moving_hits!r}")
        if isinstance(self.prove_frames, bool) or not isinstance(self.prove_frames, int) or self.prove_frames < 1:
            raise ValueError(f"TrackerConfig.prove_frames must be an integer >= 1; got {self.prove_frames!r}")
        if isinstance(self.box_memory, bool) or not isinstance(self.box_memory, int) or self.box_memory < 1:
            raise ValueError(f"TrackerConfig.box_memory must be an integer >= 1; got {self.box_memory!r}")
        if isinstance(self.min_hits, bool) or not isinstance(self.min_hits, int) or self.min_hits < 1:
            raise ValueError(f"TrackerConfig.min_hits must be an integer >= 1; got {self.min_hits!r}")

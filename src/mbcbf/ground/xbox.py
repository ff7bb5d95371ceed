"""config/xbox.yaml: one file, loaded whole into the private namespace of each pad node.

launch/ground_station.launch loads it into joystick's, teleop_joy's and label_buttons' namespaces (launch/sim.launch
into scripted_joy's too), so each node reads its own section and ignores the other sections' keys, by name; a key
that is in no section (a typo such as ``deadzon``) raises ValueError naming it.  The sections and their dataclasses,
each beside the logic it configures:

- joystick driver: mbcbf.ground.joymap.PadConfig
- teleop: mbcbf.ground.teleop.TeleopConfig (teleop_twist_joy's names, plus joy_timeout)
- label buttons: mbcbf.ground.labels.LabelConfig
- size of the Joy layout: LAYOUT_KEYS (read by the scripted pad, mbcbf.sim.scripted_pad.layout_from)
"""
from dataclasses import fields
from typing import Any, Dict, Mapping, Sequence

from .joymap import PadConfig
from .labels import LabelConfig
from .teleop import TELEOP_KEYS, TeleopConfig

LAYOUT_KEYS = ("n_axes", "n_buttons")
SECTIONS: Dict[str, Sequence[str]] = {
    "joystick": tuple(f.name for f in fields(PadConfig)),
    "teleop_joy": TELEOP_KEYS,
    "label_buttons": tuple(f.name for f in fields(LabelConfig)),
    "layout": LAYOUT_KEYS,
}


def own_params(node: str, params: Mapping[str, Any]) -> Dict[str, Any]:
    """The keys of ``params`` (a pad node's private namespace) in section ``node``; ValueError naming the keys
    that are in no section of config/xbox.yaml."""
    known = {key for keys in SECTIONS.values() for key in keys}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(f"{node}: unknown params {unknown} (config/xbox.yaml's sections: "
                         f"{', '.join(f'{name} {list(keys)}' for name, keys in SECTIONS.items())})")
    return {k: v for k, v in params.items() if k in SECTIONS[node]}


def pad_config(params: Mapping[str, Any]) -> PadConfig:
    """nodes/joystick's PadConfig from its private namespace."""
    return PadConfig.from_dict(own_params("joystick", params))


def teleop_config(params: Mapping[str, Any]) -> TeleopConfig:
    """nodes/teleop_joy's TeleopConfig from its private namespace."""
    return TeleopConfig.from_params(own_params("teleop_joy", params))


def label_config(params: Mapping[str, Any]) -> LabelConfig:
    """nodes/label_buttons' LabelConfig from its private namespace."""
    return LabelConfig.from_dict(own_params("label_buttons", params))

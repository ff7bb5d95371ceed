"""Teleop: teleop_twist_joy's mapping (reference: its C++ logic written out), deadman, turbo, config."""
import os

import pytest
import yaml

from mbcbf.ground.teleop import ZERO, TeleopConfig, TeleopJoy

AXES = [0.3, -0.6, 1.0, 0.1, 0.9, 1.0, 0.0, 0.0]
RELEASED = [0] * 11
XBOX_YAML = os.path.join(os.path.dirname(__file__), "..", "config", "xbox.yaml")


def buttons(*pressed):
    b = [0] * 11
    for i in pressed:
        b[i] = 1
    return b


def reference(params, axes, btns):
    """teleop_twist_joy's joyCallback for linear.x and angular.z (what the GVR-Bot uses)."""
    turbo = params.get("enable_turbo_button", -1) >= 0 and btns[params["enable_turbo_button"]]
    if not turbo and not btns[params["enable_button"]]:
        return None
    sl = params["scale_linear_turbo" if turbo else "scale_linear"]["x"]
    sa = params["scale_angular_turbo" if turbo else "scale_angular"]["yaw"]
    return axes[params["axis_linear"]["x"]] * sl, axes[params["axis_angular"]["yaw"]] * sa


@pytest.fixture(scope="module")
def xbox():
    with open(XBOX_YAML) as f:
        return yaml.safe_load(f)


def test_xbox_yaml_maps_left_stick_with_lb_deadman(xbox):
    teleop = TeleopJoy(TeleopConfig.from_params(xbox))
    (vx, vy, vz), (wx, wy, wz) = teleop.step(AXES, buttons(xbox["enable_button"]))
    assert (vx, wz) == pytest.approx(reference(xbox, AXES, buttons(xbox["enable_button"])))
    assert xbox["enable_button"] == 4 and vx == pytest.approx(-0.6 * 1.0) and wz == pytest.approx(0.3 * 1.5)
    assert vy == vz == wx == wy == 0.0


def test_deadman_release_sends_one_zero_twist(xbox):
    teleop = TeleopJoy(TeleopConfig.from_params(xbox))
    assert teleop.step(AXES, buttons(4)) != ZERO
    assert teleop.step(AXES, RELEASED) == ZERO       # released: one no-motion command ...
    assert teleop.step(AXES, RELEASED) is None       # ... and then nothing
    assert teleop.step(AXES, buttons(0, 1)) is None  # other buttons are no deadman
    assert teleop.step(AXES, buttons(4)) != ZERO     # held again: drives
    assert teleop.stop() == ZERO and teleop.stop() is None  # the stale-input stop is sent once too


@pytest.mark.parametrize("pressed", [(), (4,), (5,), (4, 5)])
def test_turbo_scales_match_reference(pressed):
    params = {"axis_linear": {"x": 1}, "scale_linear": {"x": 0.5}, "scale_linear_turbo": {"x": 1.0},
              "axis_angular": {"yaw": 3}, "scale_angular": {"yaw": 0.4}, "scale_angular_turbo": {"yaw": 1.2},
              "enable_button": 4, "enable_turbo_button": 5}
    out = TeleopJoy(TeleopConfig.from_params(params)).step(AXES, buttons(*pressed))
    ref = reference(params, AXES, buttons(*pressed))
    if ref is None:
        assert out == ZERO
    else:
        assert (out[0][0], out[1][2]) == pytest.approx(ref)


def test_int_axes_out_of_range_axes_and_bad_keys():
    cfg = TeleopConfig.from_params({"axis_linear": 7, "scale_linear": 2.0, "axis_angular": 12, "enable_button": 0})
    out = TeleopJoy(cfg).step(AXES[:7] + [0.5], buttons(0))
    assert out[0][0] == pytest.approx(1.0) and out[1][2] == 0.0  # axis 12 does not exist: 0, as teleop_twist_joy
    with pytest.raises(ValueError, match="unknown keys"):
        TeleopConfig.from_params({"axis_linear": {"forward": 1}})
    with pytest.raises(ValueError, match="enable_button"):
        TeleopConfig.from_params({"enable_button": -1})


def test_every_xbox_key_is_commented():
    with open(XBOX_YAML) as f:
        for line in f:
            if line.strip() and not line.lstrip().startswith("#") and ":" in line and not line.startswith(" "):
                assert "#" in line, line


@pytest.mark.parametrize("typo, meant", [("enable_buton", "enable_button"), ("scale_angualr", "scale_angular"),
                                         ("require_enable_buttn", "require_enable_button")])
def test_a_near_miss_key_fails_naming_it(xbox, typo, meant):
    """Issue 11 item 12: enable_buton silently made button 0 (A) the deadman."""
    params = {k: v for k, v in xbox.items() if k != meant}
    params[typo] = xbox[meant]
    with pytest.raises(ValueError, match=f"{typo}.*{meant}"):
        TeleopConfig.from_params(params)

"""Haptics: strength against its piecewise-linear definition, thresholds, hysteresis, rate limit, stop."""
import math

import pytest

from mbcbf.ground.haptics import Haptics, HapticsConfig, strength

CFG = HapticsConfig(h_warn=0.5, h_critical=0.1, strength_min=0.2, strength_max=1.0, weak_ratio=0.5,
                    hysteresis=0.05, rate=10.0)


@pytest.mark.parametrize("h", [-0.3, 0.0, 0.1, 0.2, 0.3, 0.45, 0.4999, 0.5, 0.8, math.inf])
def test_strength_is_the_linear_ramp(h):
    if h >= 0.5:
        expected = 0.0
    elif h <= 0.1:
        expected = 1.0
    else:
        expected = 0.2 + 0.8 * (0.5 - h) / 0.4
    assert strength(CFG, h) == pytest.approx(expected)


def test_rumbles_near_boundary_and_stops_once_safe():
    hap = Haptics(CFG)
    assert hap.step(0.0, 1.0) is None                              # far away: nothing at all
    strong, weak = hap.step(0.1, 0.3)
    assert strong == pytest.approx(0.6) and weak == pytest.approx(0.3)
    assert hap.step(0.15, 0.2) is None                             # rate-limited to 10 Hz
    assert hap.step(0.2, 0.2)[0] == pytest.approx(0.8)
    assert hap.step(0.35, 0.52) == (CFG.strength_min, CFG.strength_min * CFG.weak_ratio)  # hysteresis band
    assert hap.step(0.36, 0.56) == (0.0, 0.0)                      # safe again: one stop, immediately ...
    assert hap.step(0.5, 0.6) is None and not hap.rumbling         # ... then silence


def test_stale_status_stops_and_nan_counts_as_boundary():
    hap = Haptics(CFG)
    assert hap.step(0.0, float("nan"))[0] == pytest.approx(1.0)
    assert hap.step(0.01, None) == (0.0, 0.0)
    assert hap.step(1.0, None) is None


@pytest.mark.parametrize("kw", [{"h_warn": 0.1, "h_critical": 0.2}, {"strength_max": 1.5},
                                {"strength_min": 0.9, "strength_max": 0.5}, {"rate": 0.0}])
def test_bad_config_is_rejected(kw):
    with pytest.raises(ValueError):
        HapticsConfig(**kw)


def test_from_params_rejects_unknown_keys_by_name():
    """Issue 11 item 12: a typo such as h_wran used to be dropped silently."""
    cfg = HapticsConfig.from_params({"h_warn": 1})
    assert cfg.h_warn == 1.0 and cfg.h_critical == HapticsConfig().h_critical
    with pytest.raises(ValueError, match="h_wran"):
        HapticsConfig.from_params({"h_wran": 1})

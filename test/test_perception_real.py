"""Perception on real laser bags (../shared/data/real, third-party, never copied here): figures printed
exactly, asserted loosely (regression guards around what the pipeline reaches; issue 19's targets in
brackets where the guard is looser than the target).  Skipped when the data are absent."""
import math

import pytest

from mbcbf.perception import load_config
from mbcbf.perception.real_bags import BAGS, DATA, available, measure

pytest.importorskip("rosbag", reason="the real bags are read with Debian's python3-rosbag")
FOUND = available()


@pytest.fixture(scope="module")
def figures():
    config = load_config("config/perception.yaml")
    out = {}
    for name in FOUND:
        out[name] = f = measure(BAGS[name], config)
        print("\n".join(f.lines()))
    return out


def need(name):
    if name not in FOUND:
        pytest.skip(f"{name} not found under {DATA} (real bags are read from ../shared, never committed)")


@pytest.mark.parametrize("name", ["datmo_overtakes", "datmo_parallel"])
def test_moving_car_against_motion_capture(figures, name):
    need(name)
    f = figures[name]
    assert f.car_tracked >= 0.9, f.lines()
    assert f.car_pos_rms <= 0.10, f.lines()
    assert f.car_vel_rms <= 0.15, f.lines()  # the target (0.145 / 0.123 measured, see docs/perception-real.md)
    assert f.car_ids <= 3, f.lines()
    assert f.wall_fast_longest <= 0.5, f.lines()
    assert f.largest_disc <= f.disc_limit + 1e-9
    assert f.segments_per_frame >= 3  # the lab's walls come out as segments


@pytest.mark.parametrize("name", ["leg_tracker_demo_stationary_simple", "obstacle_detector_scans_demo"])
def test_standing_robot_reports_no_motion(figures, name):
    need(name)
    f = figures[name]
    assert f.moving_per_frame_still <= 0.2, f.lines()
    assert f.largest_disc <= f.disc_limit + 1e-9
    assert f.segments_per_frame >= 3
    assert f.moving_per_frame > 0.2  # the people who do walk past are reported moving
    assert not math.isnan(f.time_median_ms)

"""Maps (mbcbf.maps): the YAML schema, its refusals, the geometry against brute force, and the scenes."""
import math

import numpy as np
import pytest
import yaml

from mbcbf.maps import MAP_DIR, Box, clearance, load_map, parse_map, segment_distance, walls_as_discs
from mbcbf.obstacles import Obstacle, Segment


def brute_segment_distance(p, s: Segment, n: int = 20001) -> float:
    a = np.linspace(0.0, 1.0, n)[:, None]
    pts = np.array([s.x1, s.y1]) + a * np.array([s.x2 - s.x1, s.y2 - s.y1])
    return float(np.min(np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])))


def test_building_map_loads_with_every_element():
    m = load_map("building")
    assert m.frame_id == "global"
    # corridor polyline of 4 points (3 segments), room polyline of 6 points (5), 5 boxes (4 edges each), 1 disc
    assert len(m.walls) == 8 and len(m.boxes) == 5 and len(m.discs) == 1
    obs = m.obstacles()
    assert sum(isinstance(o, Segment) for o in obs) == 8 + 20 and sum(isinstance(o, Obstacle) for o in obs) == 1
    assert all(o.margin == 0.45 for o in obs if isinstance(o, Segment))
    assert obs[-1].radius == pytest.approx(0.2 + 0.45)  # physical radius + margin
    m.check_free((0.0, 0.0, 0.0))
    # the door: the gap in the wall x = 10 is 0.9 m wide
    at_door = sorted(abs(o.y1 if abs(o.x1 - 10) < 1e-9 and abs(o.x2 - 10) < 1e-9 and abs(o.y1) < 1 else o.y2)
                     for o in obs if isinstance(o, Segment) and abs(o.x1 - 10) < 1e-9 and abs(o.x2 - 10) < 1e-9)
    assert at_door[0] == pytest.approx(0.45)
    assert load_map("building", margin=0.05).obstacles()[0].margin == 0.05


def test_every_bundled_map_loads():
    for path in MAP_DIR.glob("*.yaml"):
        load_map(path)


def test_box_edges_and_inside_against_brute_force():
    rng = np.random.default_rng(3)
    for _ in range(20):
        b = Box(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(0.2, 2), rng.uniform(0.2, 2),
                rng.uniform(-math.pi, math.pi), 0.1, 1.0, "box")
        k = b.corners()
        assert np.linalg.norm(k[0] - k[1]) == pytest.approx(b.length)
        assert np.linalg.norm(k[1] - k[2]) == pytest.approx(b.width)
        for p in rng.uniform(-4, 4, (50, 2)):  # inside <=> left of every counter-clockwise edge
            cross = [(k[(i + 1) % 4] - k[i])[0] * (p - k[i])[1] - (k[(i + 1) % 4] - k[i])[1] * (p - k[i])[0]
                     for i in range(4)]
            assert b.contains(p) == all(c >= 0 for c in cross)


def test_segment_distance_and_clearance_against_brute_force():
    rng = np.random.default_rng(4)
    for _ in range(30):
        s = Segment(*rng.uniform(-2, 2, 4), margin=rng.uniform(0, 0.5))
        p = rng.uniform(-3, 3, 2)
        assert segment_distance(p, s) == pytest.approx(brute_segment_distance(p, s), abs=1e-3)
    disc = Obstacle(1.0, 0.0, vx=0.5, radius=0.6)
    wall = Segment(-1.0, 1.0, 1.0, 1.0, margin=0.45)
    p = np.array([0.2, 0.1, 0.0])
    assert clearance(p, [disc, wall], t=2.0) == pytest.approx(min(math.hypot(0.2 - 2.0, 0.1) - 0.6, 0.9 - 0.45))
    assert clearance(p, []) == math.inf


def test_walls_as_discs_keep_outside_the_segments_margin():
    wall = Segment(0.0, 0.0, 3.0, 1.0, margin=0.45)
    rng = np.random.default_rng(5)
    for spacing in (0.1, 0.3):
        discs = walls_as_discs([wall, Obstacle(5.0, 5.0)], spacing)
        assert discs[-1] == Obstacle(5.0, 5.0)
        gaps = [math.hypot(a.x - b.x, a.y - b.y) for a, b in zip(discs[:-2], discs[1:-1])]
        assert max(gaps) <= spacing + 1e-12
        pts = rng.uniform(-1.5, 4.5, (4000, 2))
        outside = [p for p in pts if clearance(p, discs[:-1]) >= 0]
        assert len(outside) > 1000
        assert min(clearance(p, [wall]) for p in outside) >= 0.0


def _doc(**extra):
    doc = {"margin": 0.45, "walls": [{"points": [[0, 1], [5, 1]]}], "boxes": [{"centre": [3, -1], "size": [1, 0.5]}],
           "discs": [{"x": 6, "y": 0, "radius": 0.1}]}
    doc.update(extra)
    return doc


@pytest.mark.parametrize("doc, message", [
    (_doc(walls=[{"points": [[0, 1], [0, 1], [5, 1]]}]), "zero-length segment"),
    (_doc(walls=[{"points": [[0, 1], [float("nan"), 1]]}]), "must be finite"),
    (_doc(discs=[{"x": 1, "y": float("inf"), "radius": 0.1}]), "must be finite"),
    (_doc(doors=[]), "unknown keys ['doors']"),
    (_doc(walls=[{"points": [[0, 1], [5, 1]], "thickness": 0.1}]), "walls[0]: unknown keys ['thickness']"),
    (_doc(boxes=[{"centre": [3, -1], "size": [1, 0.0]}]), "size width must be > 0"),
    (_doc(boxes=[{"centre": [3, -1], "size": [-1, 1]}]), "size length must be > 0"),
    (_doc(boxes=[{"size": [1, 1]}]), "'centre' is missing"),
    (_doc(walls=[{"points": [[0, 1]]}]), ">= 2 points"),
    (_doc(margin=-0.1), "margin must be >= 0"),
    (_doc(discs=[{"x": 1, "y": 1, "radius": 0}]), "radius must be > 0"),
    (_doc(walls=[{"points": [[0, 1], ["a", 1]]}]), "must be a number"),
])
def test_bad_maps_are_refused_by_name(doc, message):
    with pytest.raises(ValueError) as err:
        parse_map(doc, "bad")
    assert message in str(err.value)


def test_start_inside_a_wall_or_a_box_is_refused(tmp_path):
    m = parse_map(_doc(), "m")
    m.check_free((1.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"inside walls\[0\] point 0-1"):
        m.check_free((1.0, 0.7, 0.0))  # 0.3 m from the wall, margin 0.45
    with pytest.raises(ValueError, match=r"inside boxes\[0\]"):
        m.check_free((3.1, -1.0, 0.0))  # in the box itself
    with pytest.raises(ValueError, match=r"inside boxes\[0\] edge"):
        m.check_free((3.0, -0.75 + 0.2, 0.0))  # 0.2 m outside the box's edge, within its margin
    with pytest.raises(ValueError, match=r"inside discs\[0\]"):
        m.check_free((6.3, 0.0, 0.0))


def test_missing_map_file_and_bad_yaml(tmp_path):
    with pytest.raises(ValueError, match="no map file .*bundled maps: .*building"):
        load_map("no-such-map")
    bad = tmp_path / "bad.yaml"
    bad.write_text("walls: [{points: [[0, 0], [1, 0]]}\n")
    with pytest.raises(ValueError, match="not valid YAML"):
        load_map(bad)
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump(_doc()))
    assert len(load_map(good).obstacles()) == 1 + 4 + 1

"""A map's segments on the wire: a bag of ObstacleArray with segments, read back by Debian's rostopic and rosbag
(/usr/bin/rostopic runs the system python: genpy, no core) and drawn as the rviz walls (LINE_LIST)."""
import os
import shutil
import subprocess

import pytest
import rospy

from mbcbf.maps import load_map
from mbcbf.obstacles import Segment
from mbcbf.ros import conversions as conv

ROSTOPIC = "/usr/bin/rostopic"


def _bag(path, the_map):
    import rosbag

    msg = conv.obstacles_msg(the_map.obstacles(), rospy.Time(12, 5), "global")
    with rosbag.Bag(str(path), "w") as bag:
        bag.write("/mbcbf/obstacles", msg, rospy.Time(12, 5))
    return msg


def test_bag_with_segments_reads_back_in_rosbag(tmp_path):
    import rosbag

    m = load_map("building")
    sent = _bag(tmp_path / "map.bag", m)
    with rosbag.Bag(str(tmp_path / "map.bag")) as bag:
        (_, got, _), = list(bag.read_messages(topics=["/mbcbf/obstacles"]))
    decoded, stamp = conv.obstacles_from_msg(got)
    assert decoded == [o for o in m.obstacles() if not isinstance(o, Segment)] + \
        [o for o in m.obstacles() if isinstance(o, Segment)]
    assert len(got.segments) == len(sent.segments) == 28 and stamp == pytest.approx(12.000000005)


@pytest.mark.skipif(not (os.path.exists(ROSTOPIC) and shutil.which("rosbag")), reason="no Debian rostopic")
def test_debian_rostopic_echoes_the_segments_of_a_bag(tmp_path):
    m = load_map("building")
    _bag(tmp_path / "map.bag", m)
    run = subprocess.run([ROSTOPIC, "echo", "-b", str(tmp_path / "map.bag"), "-p", "/mbcbf/obstacles"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    header, row = run.stdout.strip().splitlines()[:2]
    cols = dict(zip(header.split(","), row.split(",")))
    first = m.obstacles()[0]  # the corridor's first wall segment
    assert float(cols["field.segments0.x1"]) == first.x1 and float(cols["field.segments0.y2"]) == first.y2
    assert float(cols["field.segments27.margin"]) == 0.45
    assert "field.segments28.x1" not in cols


def test_walls_marker_is_a_line_list_of_every_segment():
    from visualization_msgs.msg import Marker

    from mbcbf.ground import marker_msgs as mm

    m = load_map("building")
    segs = [(o.x1, o.y1, o.x2, o.y2, o.margin) for o in m.obstacles() if isinstance(o, Segment)]
    out = mm.walls("global", segs, 0.5)
    line = next(k for k in out if k.ns == "walls")
    assert line.type == Marker.LINE_LIST and len(line.points) == 2 * len(segs)
    assert (line.points[2].x, line.points[2].y, line.points[3].x, line.points[3].y) == segs[1][:4]
    band = next(k for k in out if k.ns == "wall_margin")
    assert band.type == Marker.TRIANGLE_LIST and len(band.points) == 6 * len(segs)
    assert mm.walls("global", [], 0.5) == []

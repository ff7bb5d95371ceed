"""SafetyStatus of the filter loop (issue 21, item 7): a stop names its StopReason in ``stop_reason`` (qp_status ""
and fallback false), a filtered step has stop_reason "" and its OSQP status or fallback rule in qp_status, and
``fallback`` means the requested backup could not be used as asked.  A bag of the new message is read back by
rosbag and by Debian's rostopic (/usr/bin/rostopic runs the system python: genpy, no core)."""
import math
import os
import shutil
import subprocess

import numpy as np
import pytest
import rospy

from mbcbf import Obstacle, Supervisor
from mbcbf.reasons import Fallback, StopReason
from mbcbf.ros import conversions as conv
from mbcbf.ros.safety import LoopConfig, SafetyLoop

ROSTOPIC = "/usr/bin/rostopic"
CONE = Obstacle(3.0, 0.0, radius=0.6)
TRACKER = "/obstacle_tracker"


def loop_with(filt, obstacles=(CONE,), **kw):
    return SafetyLoop(Supervisor(filt), LoopConfig(**kw), list(obstacles))


def drive(lp, t, state=(0.0, 0.0, 0.0)):
    lp.on_odom(list(state), t, t)
    lp.on_desired([0.5, 0.0], t)
    return lp.step(t)


def stops(filt):
    """One StepOutput per StopReason (NONE: a filtered step)."""
    out = {}
    lp = loop_with(filt, odom_timeout=0.2)
    lp.on_desired([0.5, 0.0], 0.0)
    out[StopReason.NO_ODOMETRY] = lp.step(0.0)
    out[StopReason.NONE] = drive(lp, 1.0)
    out[StopReason.STALE_ODOMETRY] = lp.step(1.5)
    lp = loop_with(filt, obstacles_timeout=0.5, obstacle_sources=[TRACKER])
    lp.on_obstacles([], 10.0, 10.0, TRACKER)
    out[StopReason.STALE_OBSTACLES] = drive(lp, 10.6)
    lp = loop_with(filt)
    lp.obstacles.update([Obstacle(0.0, 5.0, vx=1e308)], 0.0)  # past the input checks: moving it overflows
    out[StopReason.FILTER_ERROR] = drive(lp, 10.0)
    return out


def test_every_stop_reason_the_loop_emits_reaches_the_wire_and_parses(filt):
    outs = stops(filt)
    assert set(outs) == set(StopReason)
    for reason, out in outs.items():
        assert out.stop_reason is reason, (reason, out.stop_text)
        msg = conv.status_msg(out, "global", 0.001)
        assert type(msg.stop_reason) is str and StopReason.parse(msg.stop_reason)[0] is reason
        assert msg.stop_reason == out.stop_text
        if reason is StopReason.NONE:
            assert msg.stop_reason == "" and msg.qp_status and len(msg.in_backup_set) == filt.n_backups
            continue
        assert np.all(out.u == 0) and msg.u.linear.x == 0.0 and msg.u.angular.z == 0.0
        assert msg.qp_status == "" and not msg.fallback  # a stop is no fallback, and names no QP
        assert list(msg.in_backup_set) == [] and list(msg.min_h_flow) == [] and msg.n_active == 0
    stale = outs[StopReason.STALE_OBSTACLES]
    assert stale.stop_text == f"{StopReason.STALE_OBSTACLES.value}: {TRACKER} silent for more than 0.5 s"
    assert outs[StopReason.FILTER_ERROR].stop_text.startswith(f"{StopReason.FILTER_ERROR.value}: ")
    assert outs[StopReason.NO_ODOMETRY].stop_text == StopReason.NO_ODOMETRY.value and math.isnan(conv.status_msg(
        outs[StopReason.NO_ODOMETRY], "global", 0.0).h)


def test_a_filtered_step_names_its_rule_in_qp_status(filt):
    free = drive(loop_with(filt, obstacles=()), 1.0)  # no obstacle: u_des clipped, not a fallback
    assert free.result.fallback is Fallback.NO_OBSTACLES
    msg = conv.status_msg(free, "global", 0.0)
    assert msg.stop_reason == "" and not msg.fallback and Fallback.from_status(msg.qp_status) is Fallback.NO_OBSTACLES
    plain = drive(loop_with(filt, obstacles=(Obstacle(30.0, 30.0, radius=0.6),)), 1.0)  # out of every flow's reach
    assert plain.result.fallback is Fallback.NONE
    msg = conv.status_msg(plain, "global", 0.0)
    assert not msg.fallback and msg.qp_status == plain.result.qp_status and Fallback.from_status(msg.qp_status) \
        is Fallback.NONE
    other = drive(loop_with(filt), 1.0)  # facing the cone 2.4 m ahead: k_b0 (requested) is not safe, another is
    assert other.result.fallback is Fallback.OTHER_BACKUP and other.result.backup != other.result.requested
    msg = conv.status_msg(other, "global", 0.0)
    assert msg.fallback and msg.stop_reason == ""
    assert msg.qp_status == f"{Fallback.OTHER_BACKUP.value}: {other.result.qp_status}"
    assert Fallback.from_status(msg.qp_status) is Fallback.OTHER_BACKUP
    inside = drive(loop_with(filt, obstacles=(Obstacle(0.5, 0.0, radius=1.0),)), 1.0)  # a ghost around the robot
    assert inside.stop_reason is StopReason.NONE and inside.result.fallback is Fallback.BEST_FLOW
    msg = conv.status_msg(inside, "global", 0.0)
    assert msg.fallback and msg.stop_reason == "" and msg.qp_status == Fallback.BEST_FLOW.value
    assert Fallback.from_status(msg.qp_status) is Fallback.BEST_FLOW


def _bag(path, filt):
    import rosbag

    outs = stops(filt)
    msgs = [conv.status_msg(outs[r], "global", 0.001) for r in (StopReason.STALE_OBSTACLES, StopReason.NONE)]
    with rosbag.Bag(str(path), "w") as bag:
        for i, m in enumerate(msgs):
            bag.write("/mbcbf/safety_status", m, rospy.Time(20 + i))
    return msgs


def test_a_bag_of_the_status_reads_back_in_rosbag(filt, tmp_path):
    import rosbag

    sent = _bag(tmp_path / "status.bag", filt)
    with rosbag.Bag(str(tmp_path / "status.bag")) as bag:
        got = [m for _, m, _ in bag.read_messages(topics=["/mbcbf/safety_status"])]
    assert [(m.stop_reason, m.qp_status, m.fallback) for m in got] == \
        [(m.stop_reason, m.qp_status, m.fallback) for m in sent]
    assert StopReason.parse(got[0].stop_reason) == (StopReason.STALE_OBSTACLES, f"{TRACKER} silent for more than 0.5 s")


@pytest.mark.skipif(not (os.path.exists(ROSTOPIC) and shutil.which("rosbag")), reason="no Debian rostopic")
def test_debian_rostopic_echoes_the_stop_reason_of_a_bag(filt, tmp_path):
    """A stop and a filtered step, each in its own bag (``-p`` takes its columns from the first message, and the
    per-backup arrays of a stop are empty)."""
    import rosbag

    outs = stops(filt)
    for reason in (StopReason.STALE_OBSTACLES, StopReason.NONE):
        sent = conv.status_msg(outs[reason], "global", 0.001)
        path = tmp_path / f"{reason.name}.bag"
        with rosbag.Bag(str(path), "w") as bag:
            bag.write("/mbcbf/safety_status", sent, rospy.Time(20))
        run = subprocess.run([ROSTOPIC, "echo", "-b", str(path), "-p", "/mbcbf/safety_status"],
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stderr[-2000:]
        header, row = run.stdout.strip().splitlines()
        cols = dict(zip(header.split(","), row.split(",")))
        assert cols["field.stop_reason"] == sent.stop_reason and cols["field.qp_status"] == sent.qp_status
        assert cols["field.fallback"] in (str(int(sent.fallback)), str(sent.fallback))  # a bool is a uint8 on the wire
        assert sent.fallback is (reason is StopReason.NONE)  # the filtered step faces the cone: other_backup
        assert StopReason.parse(cols["field.stop_reason"])[0] is reason

"""A recorder killed with SIGKILL mid-run (issue 20): the bag it leaves has no index.

A child process writes a bag as `rosbag record` does (``<name>.bag.active``, unbuffered, in chunks),
closes one chunk, writes more into an open chunk and is killed with SIGKILL.  `mbcbf intent dataset`'s
reader refuses the bag with the exact command that recovers it; that command, run as printed, recovers
every message up to the last chunk, (rosbag reindex also reads what reached the disk of the open
one), and the episodes read then equal those of a bag holding exactly those messages, closed properly.
"""
import glob
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

rosbag = pytest.importorskip("rosbag")
genpy = pytest.importorskip("genpy")

T0 = 100.0


def _messages(t_end, t_start=0.0):
    """(topic, msg, t) of a short drive: odometry at 50 Hz, commands at 25 Hz, obstacles at 2 Hz."""
    from geometry_msgs.msg import Twist
    from mbcbf.msg import Obstacle as ObstacleMsg
    from mbcbf.msg import ObstacleArray
    from nav_msgs.msg import Odometry

    out = []
    for k in range(int(round(t_start * 50)), int(round(t_end * 50))):
        t = k / 50.0
        m = Odometry()
        m.header.stamp = genpy.Time.from_sec(T0 + t)
        m.pose.pose.position.x, m.pose.pose.orientation.w = 0.5 * t, 1.0
        m.twist.twist.linear.x = 0.5
        out.append(("/mbcbf/odom", m, t))
        if k % 2 == 1:
            c = Twist()
            c.linear.x = 0.5
            out.append(("/mbcbf/cmd_vel_desired", c, t))
        if k % 25 == 0:
            a = ObstacleArray(obstacles=[ObstacleMsg(x=3.0, y=0.2, vx=0.0, vy=0.0, radius=0.6)])
            a.header.stamp, a.header.frame_id = genpy.Time.from_sec(T0 + t), "global"
            out.append(("/mbcbf/obstacles", a, t))
    return out


def _write(bag, messages):
    for topic, msg, t in messages:
        bag.write(topic, msg, genpy.Time.from_sec(T0 + t))


def child(path):
    """Write 3 s in closed chunks, then 0.5 s into an open one; say so and wait for the SIGKILL."""
    f = open(path, "w+b", buffering=0)  # every write reaches the OS, as the C++ recorder's do
    bag = rosbag.Bag(f, "w", chunk_threshold=16 * 1024)
    _write(bag, _messages(3.0))
    bag.flush()  # the last chunk that reaches the disk
    _write(bag, _messages(3.5, 3.0))  # an open chunk: lost with the process
    print("ready", flush=True)
    signal.pause()


def test_killed_recorder_bag_is_refused_with_the_command_that_recovers_it(tmp_path):
    if shutil.which("rosbag") is None:
        pytest.skip("no rosbag command on PATH")
    from mbcbf.intention.training.bags import episodes_from_bag

    active = tmp_path / "run.bag.active"
    proc = subprocess.Popen([sys.executable, __file__, str(active)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
    assert proc.returncode == -signal.SIGKILL
    with pytest.raises(ValueError, match="has no index") as info:
        episodes_from_bag(str(active))
    command = re.search(r"with:\s+(.*?)\s+then pass (\S+)", str(info.value))
    assert command, str(info.value)
    run = subprocess.run(["bash", "-c", command.group(1)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    recovered = command.group(2)
    assert recovered == str(tmp_path / "run.bag") and os.path.exists(recovered)

    written = _messages(3.0) + _messages(3.5, 3.0)
    with rosbag.Bag(recovered) as bag:  # every message up to the last chunk, in order (and what reached the disk
        got = sorted((topic, round(t.to_sec() - T0, 6)) for topic, _, t in bag.read_messages())  # of the open one)
    assert len(_messages(3.0)) <= len(got) <= len(written)
    assert got == sorted((topic, round(t, 6)) for topic, _, t in written[:len(got)])
    reference = tmp_path / "reference.bag"
    with rosbag.Bag(str(reference), "w") as bag:
        _write(bag, written[:len(got)])
    (got,), (want,) = episodes_from_bag(recovered), episodes_from_bag(str(reference))
    assert len(got.t) > 20
    np.testing.assert_array_equal(got.t, want.t)
    np.testing.assert_array_equal(got.gamma, want.gamma)
    np.testing.assert_array_equal(got.label, want.label)


def test_the_dataset_command_says_what_to_run(tmp_path, capsys):
    """`mbcbf intent dataset --source bags` on an unindexed bag: exit 2 and the reindex command, no traceback."""
    from mbcbf.intention.training import cli

    path = tmp_path / "cut.bag"
    with rosbag.Bag(str(path), "w") as bag:
        _write(bag, _messages(1.0))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) * 2 // 3])  # the index (at the end) is gone
    import argparse

    parser = argparse.ArgumentParser()
    cli.register(parser.add_subparsers())
    args = parser.parse_args(["intent", "dataset", "--source", "bags", "--bags", str(path),
                              "--out", str(tmp_path / "out.npz")])
    assert args.func(args) == 2
    err = capsys.readouterr().err
    assert f"rosbag reindex {path}" in err and "Traceback" not in err


def publisher(seconds):
    """A driver's topics at 50 Hz for ``seconds`` (the child of the rosbag-record test); odometry x = k / 100."""
    import rospy
    from geometry_msgs.msg import Twist
    from mbcbf.msg import ObstacleArray
    from nav_msgs.msg import Odometry

    rospy.init_node("killed_recorder_pub")
    pubs = {t: rospy.Publisher(t, c, queue_size=50) for t, c in (
        ("/mbcbf/odom", Odometry), ("/mbcbf/cmd_vel_desired", Twist), ("/mbcbf/obstacles", ObstacleArray))}
    print("up", flush=True)
    rate, k = rospy.Rate(50), 0
    end = time.monotonic() + float(seconds)
    while time.monotonic() < end and not rospy.is_shutdown():
        for topic, msg, _ in _messages((k + 1) / 50.0, k / 50.0):
            if hasattr(msg, "header"):
                msg.header.stamp = rospy.Time.now()
            pubs[topic].publish(msg)
        k += 1
        rate.sleep()


def _group_alive(pgid: int) -> bool:
    """Whether a process of the process group ``pgid`` still runs (zombies, dead but not reaped, do not count)."""
    for stat in glob.glob("/proc/[0-9]*/stat"):
        try:
            with open(stat) as f:
                fields = f.read().rsplit(")", 1)[1].split()  # after "pid (comm)": state ppid pgrp ...
        except OSError:
            continue  # it ended meanwhile
        if int(fields[2]) == pgid and fields[0] != "Z":
            return True
    return False


def test_rosbag_record_killed_mid_run_is_recovered_as_printed(tmp_path):
    """The real recorder: roscore, `rosbag record` of the driver's topics, SIGKILL while they are published."""
    if not all(shutil.which(c) for c in ("roscore", "rosbag")):
        pytest.skip("no roscore / rosbag on PATH")
    import socket

    import rosgraph

    from mbcbf.intention.training.bags import episodes_from_bag, read_events

    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}", ROS_HOME=str(tmp_path / "ros"))
    procs = []

    def start(*cmd, **kw):
        procs.append(subprocess.Popen(list(cmd), env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      cwd=str(tmp_path), **kw))
        return procs[-1]

    try:
        start("roscore", "-p", str(port))
        master = rosgraph.Master("/killed_recorder_test", master_uri=env["ROS_MASTER_URI"])
        deadline = time.monotonic() + 60.0
        while not master.is_online():
            assert time.monotonic() < deadline, "roscore did not come up"
            time.sleep(0.2)
        # `rosbag record` is a wrapper that runs /usr/lib/rosbag/record: its own process group, so that the kill
        # below reaches the writer itself (killing the wrapper alone left the writer running, orphaned)
        recorder = start("rosbag", "record", "--chunksize=1", "-O", "rec.bag", "/mbcbf/odom",
                         "/mbcbf/cmd_vel_desired", "/mbcbf/obstacles", start_new_session=True)
        pub = subprocess.Popen([sys.executable, __file__, "--publish", "60"], env=env, stdout=subprocess.PIPE,
                               text=True)
        procs.append(pub)
        assert pub.stdout.readline().strip() == "up"
        active = tmp_path / "rec.bag.active"
        deadline = time.monotonic() + 60.0
        while not (active.exists() and active.stat().st_size > 64 * 1024):  # several 1 KB chunks written
            assert time.monotonic() < deadline and pub.poll() is None, "the recorder wrote nothing"
            time.sleep(0.1)
        os.killpg(recorder.pid, signal.SIGKILL)  # mid-run, the writer too: the publisher goes on
        recorder.wait(30)
        deadline = time.monotonic() + 30.0
        while _group_alive(recorder.pid):  # the writer is gone before the bag is read
            assert time.monotonic() < deadline, "the recorder's writer survived SIGKILL"
            time.sleep(0.1)
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(30)
            except subprocess.TimeoutExpired:
                p.kill()
    assert not (tmp_path / "rec.bag").exists() and active.exists()
    with pytest.raises(ValueError, match="has no index") as info:
        episodes_from_bag(str(active))
    command = re.search(r"with:\s+(.*?)\s+then pass (\S+)", str(info.value))
    run = subprocess.run(["bash", "-c", command.group(1)], capture_output=True, text=True, timeout=120,
                         cwd=str(tmp_path))
    assert run.returncode == 0, run.stdout + run.stderr
    events, rejected = read_events(command.group(2))
    xs = [v[0][0] for _, key, v in events if key == "odom"]
    assert rejected == 0 and len(xs) > 50
    k = np.round(np.array(xs) * 100).astype(int)  # the publisher's x = k / 100, in order; what the transport
    assert np.all(np.diff(k) >= 1) and (k[-1] - k[0] + 1) < 1.1 * len(k)  # delivered reached the bag
    assert episodes_from_bag(command.group(2))


if __name__ == "__main__":
    if sys.argv[1] == "--publish":
        publisher(sys.argv[2])
    else:
        child(sys.argv[1])

"""slam_replay on logs that are truncated, empty or of the wrong kind: exit 1 and one line naming
the file (and, for CARMEN logs, the line), never a traceback; a CARMEN log whose last line is cut
off (written until a crash) maps what it holds, with a warning; a good log of each kind replays.

The command is run as a user runs it (the node's executable, a process of its own), so a
traceback anywhere would show in its output.
"""
import subprocess
import sys
from pathlib import Path

import pytest
import rosbag
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import LaserScan
from std_msgs.msg import String

REPO = Path(__file__).resolve().parents[2]
REPLAY = REPO / "omni_slam" / "nodes" / "slam_replay"
CARMEN_GOOD = "".join(
    f"FLASER 5 2.0 2.1 2.2 2.1 2.0 {0.05 * i:.2f} 0.0 0.0 {0.05 * i:.2f} 0.0 0.0 "
    f"{1.0 + i:.1f} host {1.0 + i:.1f}\n" for i in range(6))


def write_bag(path, scans=20, chatter=False):
    with rosbag.Bag(str(path), "w") as bag:
        if chatter:
            bag.write("/chatter", String("hello"), rospy.Time(1))
        for i in range(scans):
            t = rospy.Time(1 + i * 0.2)
            s = LaserScan()
            s.header.stamp, s.header.frame_id = t, "laser"
            s.angle_min, s.angle_increment = -3.14, 0.0175
            s.angle_max = s.angle_min + 359 * s.angle_increment
            s.range_min, s.range_max = 0.1, 5.0
            s.ranges = [2.0] * 360
            o = Odometry()
            o.header.stamp, o.header.frame_id, o.child_frame_id = t, "odom", "base"
            o.pose.pose.position.x = 0.01 * i
            o.pose.pose.orientation.w = 1.0
            bag.write("/scan", s, t)
            bag.write("/odom", o, t)
    return path


def run_replay(log: Path, out: Path, *extra):
    return subprocess.run([sys.executable, str(REPLAY), str(log), "--out", str(out),
                           "--no-progress", *extra], capture_output=True, text=True, timeout=300)


def make(tmp_path, kind):
    """(log path, what the error must say) for each bad kind."""
    if kind == "carmen_empty":
        p = tmp_path / "empty.clf"
        p.write_text("")
        return p, "no FLASER or ROBOTLASER1 line"
    if kind == "carmen_malformed":
        p = tmp_path / "bad.clf"
        p.write_text(CARMEN_GOOD + "FLASER 5 2.0 2.1 2.2\n" + CARMEN_GOOD)  # a bad line inside
        return p, f"{p}:7: malformed FLASER line"
    if kind == "carmen_garbage":
        p = tmp_path / "garbage.clf"
        p.write_bytes(b"\x00\xff\x10 binary \x89PNG\r\n")
        return p, str(p)
    if kind == "bag_empty":
        p = write_bag(tmp_path / "empty.bag", scans=0)
        return p, "no sensor_msgs/LaserScan topic"
    if kind == "bag_wrong_kind":
        p = tmp_path / "strings.bag"
        with rosbag.Bag(str(p), "w") as bag:
            bag.write("/chatter", String("hi"), rospy.Time(1))
        return p, "no sensor_msgs/LaserScan topic"
    if kind == "bag_truncated":
        good = write_bag(tmp_path / "whole.bag")
        p = tmp_path / "cut.bag"
        raw = good.read_bytes()
        p.write_bytes(raw[: len(raw) // 2])
        return p, "cannot read bag"
    if kind == "not_a_bag":
        p = tmp_path / "picture.bag"
        p.write_bytes((REPO / "maps" / "maze.pgm").read_bytes()[:4000])
        return p, "cannot read bag"
    if kind == "missing":
        return tmp_path / "nowhere.clf", "cannot open"
    raise KeyError(kind)


@pytest.mark.parametrize("kind", ["carmen_empty", "carmen_malformed", "carmen_garbage",
                                  "bag_empty", "bag_wrong_kind", "bag_truncated", "not_a_bag",
                                  "missing"])
def test_bad_logs_exit_1_naming_the_file_without_a_traceback(tmp_path, kind):
    log, says = make(tmp_path, kind)
    res = run_replay(log, tmp_path / "out")
    text = res.stdout + res.stderr
    assert res.returncode == 1, text
    assert "Traceback" not in text, text
    assert str(log.name) in res.stderr and says in res.stderr, res.stderr


def test_a_cut_off_last_line_is_skipped_with_a_warning_and_the_map_made(tmp_path):
    """A log cut while it was written ends in half a line: the readings before it are mapped."""
    log = tmp_path / "cut.clf"
    log.write_text(CARMEN_GOOD + "FLASER 5 2.0 2.1 2.2\n")            # cut mid-line
    res = run_replay(log, tmp_path / "out")
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Traceback" not in res.stdout + res.stderr
    assert f"skipped the cut-off last line: {log}:7: malformed FLASER line" in res.stderr
    assert (tmp_path / "out" / "trajectory.txt").read_text().strip()
    assert (tmp_path / "out" / "map.yaml").is_file()


def test_good_logs_of_both_kinds_replay(tmp_path):
    (tmp_path / "good.clf").write_text(CARMEN_GOOD)
    for log in (tmp_path / "good.clf", write_bag(tmp_path / "good.bag", chatter=True)):
        out = tmp_path / f"out_{log.suffix[1:]}"
        res = run_replay(log, out)
        assert res.returncode == 0, res.stdout + res.stderr
        assert (out / "trajectory.txt").read_text().strip()
        assert (out / "map.yaml").is_file()


def test_since_and_until_replay_the_readings_between_two_stamps(tmp_path):
    """--until T: the readings stamped at or before T (a live map's stamp); --since T: from the
    first stamped at or after T; an error naming the log when there is none."""
    log = write_bag(tmp_path / "good.bag")                  # 20 scans at 1.0, 1.2, ... 4.8 s
    res = run_replay(log, tmp_path / "out", "--until", "2.0")
    assert res.returncode == 0, res.stdout + res.stderr
    stamps = [float(line.split()[0]) for line in
              (tmp_path / "out" / "trajectory.txt").read_text().splitlines()]
    assert stamps == pytest.approx([1.0, 1.2, 1.4, 1.6, 1.8, 2.0])
    res = run_replay(log, tmp_path / "mid", "--since", "1.9", "--until", "2.4")
    assert res.returncode == 0, res.stdout + res.stderr
    stamps = [float(line.split()[0]) for line in
              (tmp_path / "mid" / "trajectory.txt").read_text().splitlines()]
    assert stamps == pytest.approx([2.0, 2.2, 2.4])
    res = run_replay(log, tmp_path / "late", "--since", "9.0")
    assert res.returncode == 1 and "no reading stamped at or after --since 9.0" in res.stderr
    res = run_replay(log, tmp_path / "none", "--until", "0.5")
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
    assert log.name in res.stderr and "no reading stamped at or before --until 0.5" in res.stderr

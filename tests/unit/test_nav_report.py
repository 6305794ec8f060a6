"""nav_report: the core on synthetic streams against closed forms (a circle's length and speed,
the nearest return), the goals' ends and the recoveries from move_base's topics or its log, and
the whole tool on a synthetic bag written with rosbag's Python API."""
import math

import numpy as np
import pytest

from omni_navigation.nav_report.analysis import (
    Odometry,
    Recovery,
    Scans,
    analyse,
    format_report,
    goals_from_events,
    min_valid_range,
    recoveries_from_log,
    speeds,
)

R, W = 1.5, 0.2   # [m] radius, [rad/s] rate of a circular drive: speed R W = 0.3 m/s


def circle(n=2001, seconds=10 * math.pi, with_twist=True):
    t = np.linspace(0.0, seconds, n)
    xy = np.column_stack([R * np.cos(W * t), R * np.sin(W * t)])
    vel = np.column_stack([-R * W * np.sin(W * t), R * W * np.cos(W * t)])
    return Odometry(t, xy, vel if with_twist else None)


def test_path_and_speed_of_a_circle_against_the_closed_form():
    odom = circle()  # W * 10 pi = 2 pi: one full turn
    rep = analyse(odom, Scans(np.zeros(0), np.zeros(0)), [], [])
    assert rep.path_m == pytest.approx(2 * math.pi * R, rel=1e-5)
    assert rep.mean_speed == pytest.approx(R * W, rel=1e-12)
    assert rep.duration_s == pytest.approx(10 * math.pi)
    # without the twist, the finite difference of the positions gives the same speed
    v = speeds(circle(with_twist=False))
    np.testing.assert_allclose(v[1:-1], R * W, rtol=1e-4)


def test_nearest_obstacle_is_the_smallest_valid_range():
    assert min_valid_range([math.inf, 0.05, 2.0, 0.8, math.nan], 0.12, 5.0) == 0.8
    assert math.isnan(min_valid_range([math.inf, 0.01], 0.12, 5.0))
    scans = Scans(np.array([1.0, 2.0, 3.0]), np.array([0.9, 0.31, math.nan]))
    rep = analyse(circle(), scans, [], [])
    assert (rep.min_obstacle_m, rep.min_obstacle_t) == (0.31, 2.0)


def test_goals_end_with_their_result_and_open_ones_with_their_last_status():
    goals = goals_from_events(
        sent=[(1.0, "a", (1.0, 2.0)), (5.0, "b", (3.0, 0.0)), (9.0, "c", (0.0, 0.0))],
        results=[(4.0, "a", 3, ""), (8.0, "b", 4, "Failed to find a valid plan.")],
        statuses=[(3.0, "a", 1), (9.5, "c", 1)])
    assert [(g.goal_id, g.status, g.ended) for g in goals] == [
        ("a", "SUCCEEDED", 4.0), ("b", "ABORTED", 8.0), ("c", "ACTIVE", None)]
    rep = analyse(circle(), Scans(np.zeros(0), np.zeros(0)), goals, [])
    assert [a.goal_id for a in rep.aborts] == ["b"]
    text = format_report(rep)
    assert "goal b to (3.00, 0.00): 5.0-8.0 s ABORTED: Failed to find a valid plan." in text


def test_recoveries_from_the_log_lines_of_either_move_base():
    lines = [(1.0, "/move_base", "move_base: recovery behaviour 1 of 2: conservative_reset"),
             (2.0, "/move_base", "Clearing both costmaps to unstuck robot (1.84m)."),
             (3.0, "/move_base", "Rotate recovery behavior started."),
             (4.0, "/amcl", "Rotate recovery behavior started."),      # not move_base
             (5.0, "/move_base", "Got new plan")]
    assert [(r.t, r.name) for r in recoveries_from_log(lines)] == [
        (1.0, "conservative_reset"), (2.0, "clear_costmap_recovery"), (3.0, "rotate_recovery")]


def test_recovery_status_wins_over_the_log_so_nothing_counts_twice():
    status = [Recovery(2.0, "rotate_recovery", "recovery_status")]
    log = [Recovery(2.0, "rotate_recovery", "rosout")]
    empty = Scans(np.zeros(0), np.zeros(0))
    assert analyse(circle(), empty, [], status, log).recoveries == status
    assert analyse(circle(), empty, [], [], log).recoveries == log


def write_bag(path):
    """One goal reached, one aborted after a recovery, odometry on a circle, scans."""
    import rosbag
    import rospy
    from actionlib_msgs.msg import GoalStatus, GoalStatusArray
    from move_base_msgs.msg import (
        MoveBaseActionGoal,
        MoveBaseActionResult,
        RecoveryStatus,
    )
    from nav_msgs.msg import Odometry as OdometryMsg
    from rosgraph_msgs.msg import Log
    from sensor_msgs.msg import LaserScan
    odom = circle(n=201)
    with rosbag.Bag(str(path), "w") as bag:
        for t, (x, y), (vx, vy) in zip(odom.t, odom.xy, odom.velocity, strict=True):
            m = OdometryMsg()
            m.header.stamp = rospy.Time.from_sec(100.0 + t)
            m.pose.pose.position.x, m.pose.pose.position.y = x, y
            m.twist.twist.linear.x, m.twist.twist.linear.y = vx, vy
            bag.write("/odom", m, m.header.stamp)
        for k, near in enumerate([1.0, 0.4, 0.25, 0.6]):
            s = LaserScan(range_min=0.12, range_max=5.0, ranges=[math.inf, near + 0.3, near])
            s.header.stamp = rospy.Time.from_sec(100.0 + 5 * k)
            bag.write("/scan", s, s.header.stamp)
        for gid, t_sent, t_end, status, text in [("g1", 101, 110, GoalStatus.SUCCEEDED, ""),
                                                ("g2", 111, 125, GoalStatus.ABORTED,
                                                 "Failed to find a valid control.")]:
            g = MoveBaseActionGoal()
            g.header.stamp = rospy.Time.from_sec(t_sent)
            g.goal_id.id = gid
            g.goal.target_pose.pose.position.x = 2.0
            bag.write("/move_base/goal", g, g.header.stamp)
            r = MoveBaseActionResult()
            r.header.stamp = rospy.Time.from_sec(t_end)
            r.status.goal_id.id, r.status.status, r.status.text = gid, status, text
            bag.write("/move_base/result", r, r.header.stamp)
        st = GoalStatusArray()
        st.header.stamp = rospy.Time.from_sec(112)
        st.status_list = [GoalStatus(status=GoalStatus.ACTIVE)]
        st.status_list[0].goal_id.id = "g2"
        bag.write("/move_base/status", st, st.header.stamp)
        bag.write("/move_base/recovery_status",
                  RecoveryStatus(recovery_behavior_name="rotate_recovery"),
                  rospy.Time.from_sec(118))
        bag.write("/rosout", Log(name="/move_base", msg="Rotate recovery behavior started."),
                  rospy.Time.from_sec(118))


def test_the_tool_on_a_synthetic_bag(tmp_path, capsys):
    pytest.importorskip("rosbag")
    from omni_navigation.nav_report.cli import main
    bag = tmp_path / "run.bag"
    write_bag(bag)
    assert main([str(bag), "--png", str(tmp_path / "run.png")]) == 0
    out = capsys.readouterr().out
    assert f"path {2 * math.pi * R:.2f} m" in out
    assert "nearest obstacle (scan) 0.250 m at t = 110.0 s" in out
    assert "goals: 2 (1 succeeded, 1 aborted); recoveries: 1" in out
    assert "goal g2 to (2.00, 0.00): 111.0-125.0 s ABORTED: Failed to find a valid control." in out
    assert "recovery at 118.0 s: rotate_recovery (recovery_status)" in out
    assert (tmp_path / "run.png").stat().st_size > 10_000

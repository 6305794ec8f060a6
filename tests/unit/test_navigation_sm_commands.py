"""Unit tests of the mission's ROS-facing words (omni_navigation.navigation_sm's pieces): the
/state_control commands and their filter, actionlib's status names, set_goal_action's arguments
and goal, and navigation_sm_node's parameters. No ROS master."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from omni_navigation.mission.commands import CommandFilter, Mode, parse_command
from omni_navigation.mission.goal_status import GoalStatusCode, status_name

REPO = Path(__file__).resolve().parents[2]
S = GoalStatusCode


# ---- commands and status names ----------

def test_parse_command_accepts_the_two_words_only():
    assert parse_command('waypoint') is Mode.WAYPOINT
    assert parse_command('  IDLE\n') is Mode.IDLE
    for bad in ('go', '', 'waypoints'):
        with pytest.raises(ValueError, match="accepted words are 'idle', 'waypoint'"):
            parse_command(bad)


def test_command_filter_drops_only_a_latched_repeat_of_the_last_command():
    f = CommandFilter()
    first, second, third = {}, {}, {}  # three connections (a header dict each)
    assert f.command('waypoint', '/pub', first, latched=True) is Mode.WAYPOINT
    # the same latched publisher, on the subscription of the next state: its last message again
    assert f.command('waypoint', '/pub', second, latched=True) is None
    assert f.command('idle', '/pub', second, latched=True) is Mode.IDLE   # then a new one
    assert f.command('idle', '/pub', second, latched=True) is Mode.IDLE   # sent again: new
    assert f.command('waypoint', '/other', third, latched=True) is Mode.WAYPOINT  # a new sender
    assert f.command('idle', '/pub', {}, latched=False) is Mode.IDLE  # not latched: always new
    with pytest.raises(ValueError, match="unknown /state_control command 'patrol'"):
        f.command('patrol', '/pub', {}, latched=True)
    assert f.command('patrol', '/pub', {}, latched=True) is None  # its latched repeat: silent


def test_status_codes_match_actionlib():
    from actionlib_msgs.msg import GoalStatus
    for code in S:
        assert getattr(GoalStatus, code.name) == int(code)
    assert status_name(4) == 'ABORTED' and status_name(42) == 'UNKNOWN(42)'

# ---- set_goal_action arguments ----------

def test_set_goal_action_arguments():
    from omni_navigation.set_goal_action_node import parse_args
    args = parse_args(['7', '-3', '-30', '--timeout', '60'])
    assert (args.x, args.y, args.th_deg, args.timeout) == (7.0, -3.0, -30.0, 60.0)
    assert args.action == 'move_base' and args.frame == 'map'


@pytest.mark.parametrize('argv', [[], ['1', '2'], ['1', 'two', '3'], ['1', '2', 'nan'],
                                  ['1', '2', '3', '4'], ['1', '2', '3', '--timeout', '-1']])
def test_set_goal_action_usage_errors_exit_2(argv, capsys):
    from omni_navigation.set_goal_action_node import parse_args
    with pytest.raises(SystemExit) as exc:
        parse_args(argv)
    assert exc.value.code == 2
    assert 'usage: set_goal_action' in capsys.readouterr().err


def test_goal_action_builds_the_report_goal():
    import rospy

    from omni_navigation.goal_action import GoalAction
    rospy.rostime.set_rostime_initialized(True)  # rospy time without a node (wall clock)

    class NoClient:
        pass

    goal = GoalAction(client=NoClient()).createGoalAction(2.0, 3.0, 150.0)
    pose = goal.target_pose
    assert pose.header.frame_id == 'map'
    assert (pose.pose.position.x, pose.pose.position.y) == (2.0, 3.0)
    q = pose.pose.orientation
    assert math.isclose(math.degrees(2 * math.atan2(q.z, q.w)), 150.0, abs_tol=1e-9)
    assert math.isclose(q.x ** 2 + q.y ** 2 + q.z ** 2 + q.w ** 2, 1.0)
    assert GoalAction(client=NoClient()).getStatus() == S.LOST  # no goal sent yet


def test_node_parameters_defaults_and_validation():
    from omni_navigation.navigation_sm_node import NavigationSmParams
    params = NavigationSmParams()
    params.validate()
    assert Path(params.waypoints) == REPO / 'worlds' / 'maze.waypoints.yaml'
    assert (params.loop, params.max_retries, params.autostart) == (True, 2, False)
    for field_name, bad, pattern in (('max_retries', -1, 'max_retries'),
                                     ('loop', 'sometimes', 'loop'),
                                     ('autostart', 1, 'autostart'),
                                     ('server_timeout', 0.0, r'server_timeout .*\[0.1, 3600'),
                                     ('server_timeout', math.nan, 'server_timeout'),
                                     ('waypoints', '', 'waypoints'),
                                     ('action_name', '', 'action_name')):
        with pytest.raises(ValueError, match=pattern):
            NavigationSmParams(**{field_name: bad}).validate()

"""set_goal_action: send one goal to move_base and report how it ended (the report's
set_goal_action.py main, chapter 5.3.5).

Usage: ``rosrun omni_navigation set_goal_action X Y TH_DEG [--timeout S] [--server-timeout S]
[--action NAME] [--frame FRAME]``

- X, Y [m] and TH_DEG [deg]: the goal pose, in the map frame by default.
- Prints the goal, every status change, move_base's feedback (base_position, at most 2 lines/s)
  and the final status name with move_base's text.
- Exit code: 0 only on SUCCEEDED; 1 when the goal ended otherwise (ABORTED, REJECTED,
  PREEMPTED, RECALLED, LOST); 2 on a usage error; 3 when there is no ROS master, no /clock (on
  sim time) or no action server within --server-timeout, or the goal is not done within
  --timeout (then it is cancelled);
  130 on Ctrl-C (the goal is cancelled).
- Timeouts are in ROS time (simulated time when /use_sim_time is true).

Node ``set_goal_node`` (anonymous). ROS API: docs/navigation.md#ros-api-set_goal_action,
generated from ``API`` below.
"""
from __future__ import annotations

import argparse
import math
import sys

import rosgraph
import rospy

from omni_common.api import NodeApi, Topic
from omni_common.node import init
from omni_common.se2 import yaw_from_quaternion
from omni_navigation.goal_action import GoalAction, GoalActionError
from omni_navigation.navigation_sm import IN_PROGRESS, GoalStatusCode, status_name

API = NodeApi(
    name='set_goal_action', page='docs/navigation.md',
    summary='Sends one move_base goal given on the command line and reports how it ended '
    '(exit 0 only on SUCCEEDED); no parameters, its options are arguments.',
    action_clients=(Topic('<action>', 'move_base_msgs/MoveBaseAction',
                          'the goal, its status and feedback (base_position)',
                          computed='--action, move_base by default (GoalAction)'),))

EXIT_SUCCEEDED, EXIT_FAILED, EXIT_USAGE, EXIT_TIMEOUT, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
FEEDBACK_PERIOD = 0.5  # [s] at most one feedback line per period
POLL_PERIOD = 0.1  # [s] status polling, as the report's main


def _finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'{text!r} is not a number') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'{text!r} is not a finite number')
    return value


def _non_negative(text: str) -> float:
    value = _finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f'{text!r} must be >= 0')
    return value


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='set_goal_action',
        description='Send one goal to move_base; exit 0 only if it SUCCEEDED.')
    parser.add_argument('x', type=_finite, metavar='X', help='goal x [m]')
    parser.add_argument('y', type=_finite, metavar='Y', help='goal y [m]')
    parser.add_argument('th_deg', type=_finite, metavar='TH_DEG', help='goal heading [deg]')
    parser.add_argument('--timeout', type=_non_negative, default=0.0,
                        help='give up (cancel, exit 3) after this many seconds; 0 = never')
    parser.add_argument('--server-timeout', type=_non_negative, default=10.0,
                        help='wait this long for the action server [s] (default 10)')
    parser.add_argument('--action', default='move_base', help='action name (move_base)')
    parser.add_argument('--frame', default='map', help='goal frame (map)')
    return parser


def parse_args(argv: list[str]) -> argparse.Namespace:
    """Parse the arguments after the program name (exits 2 with the usage on error)."""
    return build_parser().parse_args(argv)


class _Printer:
    """Prints status changes and throttled feedback."""

    def __init__(self):
        self._last_feedback = -math.inf
        self._last_status = None

    def feedback(self, fb) -> None:
        now = rospy.get_time()
        if now - self._last_feedback < FEEDBACK_PERIOD:
            return
        self._last_feedback = now
        p = fb.base_position.pose
        yaw = math.degrees(yaw_from_quaternion(p.orientation.x, p.orientation.y,
                                               p.orientation.z, p.orientation.w))
        print(f'feedback: x={p.position.x:.3f} y={p.position.y:.3f} yaw={yaw:.1f} deg',
              flush=True)

    def status(self, code: int) -> None:
        if code != self._last_status:
            self._last_status = code
            print(f'status: {status_name(code)}', flush=True)


def run(args: argparse.Namespace) -> int:
    goals = GoalAction(args.action, args.frame, server_timeout=args.server_timeout)
    printer = _Printer()
    print(f'goal: x={args.x:g} y={args.y:g} th={args.th_deg:g} deg in frame {args.frame} '
          f'-> {args.action}', flush=True)
    try:
        goals.moveToGoal(args.x, args.y, args.th_deg, printer.feedback)
    except GoalActionError as exc:
        print(f'error: {exc}', file=sys.stderr, flush=True)
        return EXIT_TIMEOUT
    start = rospy.get_time()
    while not rospy.is_shutdown():
        code = goals.getStatus()
        printer.status(code)
        if code not in IN_PROGRESS:
            text = goals.getStatusText()
            print(f'result: {status_name(code)}' + (f' ({text})' if text else ''), flush=True)
            return EXIT_SUCCEEDED if code == GoalStatusCode.SUCCEEDED else EXIT_FAILED
        if args.timeout > 0 and rospy.get_time() - start > args.timeout:
            goals.cancel()
            print(f'result: TIMEOUT after {args.timeout:g} s (goal cancelled)', flush=True)
            return EXIT_TIMEOUT
        try:
            rospy.sleep(POLL_PERIOD)
        except rospy.ROSTimeMovedBackwardsException:  # a simulator reset: the timeout restarts
            start = rospy.get_time()
    goals.cancel()
    print('result: INTERRUPTED (goal cancelled)', flush=True)
    return EXIT_INTERRUPTED


def main(argv: list[str] | None = None) -> None:
    args = parse_args(rospy.myargv(argv=sys.argv if argv is None else argv)[1:])
    if not rosgraph.is_master_online():
        print(f'error: no ROS master at {rosgraph.get_master_uri()}', file=sys.stderr)
        sys.exit(EXIT_TIMEOUT)
    init('set_goal_node', anonymous=True)
    try:
        code = run(args)
    except rospy.ROSInterruptException:
        code = EXIT_INTERRUPTED
    sys.exit(code)

"""teleop_keyboard: drive the omni base from a terminal (holonomic keys, omni_kinematics.teleop).

/cmd_vel goes out at ~rate while moving (wall-clock paced, so it works before /clock exists);
one zero twist when the motion stops, so an idle teleop does not fight other /cmd_vel sources;
zeros on exit (Ctrl-C) so the robot stops. Needs a terminal on stdin; without one it exits with
status 1 and says so.

ROS API: docs/kinematics.md#ros-api-teleop_keyboard, generated from ``API`` below.
"""
from __future__ import annotations

import contextlib
import select
import signal
import sys
import termios
import time
import tty

import rospy
from geometry_msgs.msg import Twist

from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.conversions import twist_msg
from omni_common.node import read_params, stop
from omni_kinematics.teleop import LAYOUT, TeleopParams, TeleopState

API = NodeApi(
    name='teleop_keyboard', page='docs/kinematics.md',
    summary="Holonomic keyboard teleop (teleop_twist_keyboard's layout) on /cmd_vel.",
    params=(ParamSet(TeleopParams),),
    publishes=(Topic('cmd_vel', 'geometry_msgs/Twist',
                     'at ~rate while moving, one zero twist when the motion stops'),))


def speeds_line(state: TeleopState) -> str:
    return f'currently: speed {state.speed:.3f} m/s  turn {state.turn:.3f} rad/s'


class RawTerminal:
    """stdin in cbreak mode without echo (keys arrive one by one; Ctrl-C still interrupts)."""

    def __enter__(self):
        self.fd = sys.stdin.fileno()
        self.saved = termios.tcgetattr(self.fd)
        tty.setcbreak(self.fd)
        return self

    def __exit__(self, *exc):
        # TCSANOW: on the way out nothing waits for the terminal's output to drain; a terminal
        # already gone (EIO: the shell or pty closed first) is no error
        with contextlib.suppress(termios.error):
            termios.tcsetattr(self.fd, termios.TCSANOW, self.saved)

    def read_key(self, timeout: float) -> str | None:
        ready, _, _ = select.select([sys.stdin], [], [], max(timeout, 0.0))
        return sys.stdin.read(1) if ready else None


def run(state: TeleopState, pub: rospy.Publisher, term: RawTerminal) -> None:
    period = 1.0 / state.params.rate
    next_pub = time.monotonic()
    was_moving = False
    while not rospy.is_shutdown():
        key = term.read_key(next_pub - time.monotonic())
        now = time.monotonic()
        if key is not None and state.handle_key(key, now):
            print(speeds_line(state), flush=True)
        if now >= next_pub:
            twist = state.twist(now)
            moving = any(v != 0.0 for v in twist)
            if moving or was_moving:
                pub.publish(twist_msg(twist))
            was_moving = moving
            next_pub = max(next_pub + period, now)


def _interrupt(_signum, _frame):
    raise KeyboardInterrupt


def main() -> None:
    rospy.init_node('teleop_keyboard', disable_signals=True)
    # SIGTERM like Ctrl-C: stop the robot, then end. SIGINT set too: Python raises
    # KeyboardInterrupt on it only when SIGINT was not inherited as ignored
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _interrupt)
    params = read_params(TeleopParams)
    if not sys.stdin.isatty():
        rospy.logfatal('teleop_keyboard needs a terminal on stdin: run it in its own shell with '
                       '`rosrun omni_kinematics teleop_keyboard` (stdin is not a tty); exiting')
        sys.exit(1)
    pub = rospy.Publisher('cmd_vel', Twist, queue_size=1)
    state = TeleopState(params)
    print(LAYOUT + '\n\nCtrl-C to quit (the robot is stopped on exit).\n' + speeds_line(state),
          flush=True)
    try:
        with RawTerminal() as term:
            run(state, pub, term)
    except KeyboardInterrupt:
        pass
    finally:
        for _ in range(3):
            with contextlib.suppress(rospy.ROSException):
                pub.publish(Twist())
            time.sleep(0.05)
        stop('teleop_keyboard exit')  # the process ends within omni_common.node.EXIT_GRACE

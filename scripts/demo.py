#!/usr/bin/env python3
"""The main job of the workspace, headless: `make demo`.

Stage 1 (drive): starts launch/sim.launch on a private master, drives a short omni pattern
(forward, sideways, diagonal, rotation) through /cmd_vel and prints what the robot did,
measured on the simulator's ground truth.
"""
from __future__ import annotations

import argparse
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


class Launch:
    """A roslaunch process on its own master port, stopped (with its nodes) on exit."""

    def __init__(self, launch_file: Path, *args: str, port: int | None = None, log: Path):
        self.port = port or random.randint(20000, 40000)
        self.uri = f'http://localhost:{self.port}'
        self.log = log
        self.log.parent.mkdir(parents=True, exist_ok=True)
        env = dict(os.environ, ROS_MASTER_URI=self.uri)
        self.proc = subprocess.Popen(['roslaunch', '-p', str(self.port), '--screen',
                                      str(launch_file), *args],
                                     stdout=self.log.open('w'), stderr=subprocess.STDOUT,
                                     env=env, start_new_session=True)
        os.environ['ROS_MASTER_URI'] = self.uri

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)


def drive_pattern(out: Path) -> int:
    import rospy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    from omni_kinematics.se2 import wrap_angle, yaw_from_quaternion

    launch = Launch(ROOT / 'launch' / 'sim.launch', 'x:=2.0', 'y:=3.0', log=out / 'sim.log')
    try:
        rospy.init_node('demo_drive', anonymous=True)
        pub = rospy.Publisher('/cmd_vel', Twist, queue_size=1)
        first = rospy.wait_for_message('/ground_truth/odom', Odometry, timeout=120.0)
        print(f'demo: simulator up, robot at ({first.pose.pose.position.x:.2f}, '
              f'{first.pose.pose.position.y:.2f})')
        state = {}

        def on_gt(m):
            q = m.pose.pose.orientation
            state['pose'] = (m.pose.pose.position.x, m.pose.pose.position.y,
                             yaw_from_quaternion(q.x, q.y, q.z, q.w))

        rospy.Subscriber('/ground_truth/odom', Odometry, on_gt, queue_size=1)
        pattern = [('forward 0.3 m/s', 0.3, 0.0, 0.0), ('left 0.3 m/s', 0.0, 0.3, 0.0),
                   ('diagonal back-right', -0.212, -0.212, 0.0), ('rotate 1 rad/s', 0, 0, 1.0)]
        rate = rospy.Rate(20)
        for name, vx, vy, wz in pattern:
            rospy.sleep(0.5)
            x0, y0, th0 = state['pose']
            t_end = rospy.Time.now() + rospy.Duration(2.0)
            cmd = Twist()
            cmd.linear.x, cmd.linear.y, cmd.angular.z = vx, vy, wz
            while rospy.Time.now() < t_end and not rospy.is_shutdown():
                pub.publish(cmd)
                rate.sleep()
            pub.publish(Twist())
            rospy.sleep(0.5)
            x1, y1, th1 = state['pose']
            print(f'demo: {name:22s} for 2 s: moved dx {x1 - x0:+.3f} m, dy {y1 - y0:+.3f} m, '
                  f'turned {float(wrap_angle(th1 - th0)) * 57.2958:+.1f} deg')
        return 0
    finally:
        launch.stop()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--out', type=Path, default=ROOT / 'out' / 'demo',
                        help='folder for logs, maps and figures (default out/demo)')
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    rc = drive_pattern(args.out)
    print(f'demo: done in {time.time() - t0:.0f} s (logs in {args.out})')
    return rc


if __name__ == '__main__':
    sys.exit(main())

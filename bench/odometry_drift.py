"""Benchmark: odometry drift of each omni_odometry mode on a fixed ~20 m mixed route in the sim.

One simulator run (launch/sim.launch in the maze, spawn (1.8, 2.1), the room north of Wall_55)
with omni_odometry nodes fed by the same data: encoders_imu on /odom (the launch file's),
encoders on /odom_encoders, ground_truth on /odom_ground_truth, and, for comparison,
"encoders_gyro" (encoders_imu without the IMU orientation: gyro only). The route, three times:
forward 2 m, strafe left 2 m, diagonal back 2.83 m to the start, one revolution in place
(20.5 m and 3 revolutions in all, 0.3 m/s, 1 rad/s), driven closed loop on the ground truth so
that it does not depend on the load of the machine.

Prints one JSON line: per mode, the final position error as a percentage of the distance
travelled (ground truth path) and the heading error in degrees per revolution turned, both for
the motion from the start pose (each estimate relative to its own start), plus the route figures.
Usage: .venv/bin/python bench/odometry_drift.py [--rtf 2.0] [--loops 3]
(uses its own ROS master on a free port; needs scripts/setup done; about 1 min at --rtf 2)
"""
import argparse
import json
import math
import os
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from omni_eval.procs import ProcessGroup, free_port, wait_for_master

REPO = Path(__file__).resolve().parents[1]
MODES = ('encoders', 'encoders_imu', 'ground_truth', 'encoders_gyro')
TOPIC = {'encoders': '/odom_encoders', 'encoders_imu': '/odom',
         'ground_truth': '/odom_ground_truth', 'encoders_gyro': '/odom_encoders_gyro'}
# extra node args: encoders_gyro is encoders_imu without the IMU orientation (gyro only)
EXTRA = {'encoders': ['_mode:=encoders'], 'ground_truth': ['_mode:=ground_truth'],
         'encoders_gyro': ['_mode:=encoders_imu', '_use_imu_orientation:=false']}
SPEED, TURN = 0.3, 1.0


def route(loops):
    """Legs of the route: ('move', x, y) to a point of the start frame (heading held) and
    ('turn', angle [rad]) in place."""
    loop = [('move', 2.0, 0.0), ('move', 2.0, 2.0), ('move', 0.0, 0.0), ('turn', 2.0 * math.pi)]
    return loop * loops


def ros_env(port):
    env = dict(os.environ)
    env.update(ROS_MASTER_URI=f'http://localhost:{port}', ROS_HOSTNAME='localhost',
               ROS_HOME=tempfile.mkdtemp(prefix='odom_bench_'),
               ROS_PACKAGE_PATH=f'{REPO}:' + env.get('ROS_PACKAGE_PATH', ''),
               PATH=f'{REPO / ".venv" / "bin"}:' + env.get('PATH', ''))
    return env


def start_processes(group, port, rtf, env):
    log = open(Path(env['ROS_HOME']) / 'bench.log', 'w')
    launch = group.start(['roslaunch', '-p', str(port), str(REPO / 'launch' / 'sim.launch'),
                          'x:=1.8', 'y:=2.1', f'real_time_factor:={rtf}',
                          'odom_mode:=encoders_imu'], env=env, stdout=log, stderr=log)
    wait_for_master(env['ROS_MASTER_URI'], 60.0, launch, param='/use_sim_time')
    for mode, extra in EXTRA.items():
        group.start(['rosrun', 'omni_odometry', 'omni_odometry', f'__name:=odom_{mode}', *extra,
                     '_publish_tf:=false', f'/odom:={TOPIC[mode]}'], env=env, stdout=log,
                    stderr=log)


class Recorder:
    def __init__(self, rospy, Odometry, yaw_from_quaternion, wrap_angle):
        self.lock = threading.Lock()
        self.latest = {}
        self.path = 0.0
        self.turned = 0.0
        self._yaw = yaw_from_quaternion
        self._wrap = wrap_angle
        for mode in MODES:
            rospy.Subscriber(TOPIC[mode], Odometry, self.on_odom, callback_args=mode,
                             queue_size=20)
        rospy.Subscriber('/ground_truth/odom', Odometry, self.on_odom, callback_args='truth',
                         queue_size=20)

    def pose(self, msg):
        p, o = msg.pose.pose.position, msg.pose.pose.orientation
        return np.array([p.x, p.y, self._yaw(o.x, o.y, o.z, o.w)])

    def on_odom(self, msg, source):
        pose = self.pose(msg)
        with self.lock:
            last = self.latest.get(source)
            if source == 'truth' and last is not None:
                self.path += float(np.hypot(*(pose[:2] - last[:2])))
                self.turned += abs(float(self._wrap(pose[2] - last[2])))
            self.latest[source] = pose

    def snapshot(self):
        with self.lock:
            return dict(self.latest), self.path, self.turned


class Driver:
    """Drives the legs closed loop on the ground truth, so the route is the same whatever the
    load of the machine (late commands only make the robot pause: omni_ik's timeout)."""

    def __init__(self, rospy, Twist, pub, rec, wrap_angle):
        self.rospy, self.Twist, self.pub, self.rec, self.wrap = rospy, Twist, pub, rec, wrap_angle

    def truth(self):
        return self.rec.snapshot()[0]['truth']

    def send(self, vx=0.0, vy=0.0, wz=0.0):
        msg = self.Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        self.pub.publish(msg)

    def run(self, legs, timeout=60.0):
        start = self.truth()
        c, s = math.cos(start[2]), math.sin(start[2])
        for kind, *args in legs:
            if kind == 'move':
                goal = start[:2] + np.array([c * args[0] - s * args[1], s * args[0] + c * args[1]])
                self.move(goal, start[2], timeout)
            else:
                self.turn(args[0], timeout)
            for _ in range(10):
                self.send()
                self.rospy.sleep(0.05)

    def move(self, goal, heading, timeout):
        rate, end = self.rospy.Rate(20), self.rospy.get_time() + timeout
        while not self.rospy.is_shutdown() and self.rospy.get_time() < end:
            pose = self.truth()
            err = goal - pose[:2]
            dist = float(np.hypot(*err))
            if dist < 0.01:
                return
            v = err / dist * min(SPEED, dist + 0.02)
            c, s = math.cos(pose[2]), math.sin(pose[2])
            self.send(c * v[0] + s * v[1], -s * v[0] + c * v[1],
                      float(self.wrap(heading - pose[2])))
            rate.sleep()

    def turn(self, angle, timeout):
        rate, end = self.rospy.Rate(20), self.rospy.get_time() + timeout
        last, turned = self.truth()[2], 0.0
        while not self.rospy.is_shutdown() and self.rospy.get_time() < end:
            yaw = self.truth()[2]
            turned += float(self.wrap(yaw - last))
            last = yaw
            remaining = angle - turned
            if abs(remaining) < math.radians(0.5):
                return
            self.send(wz=math.copysign(min(TURN, abs(remaining) + 0.05), remaining))
            rate.sleep()


def measure(loops):
    import rospy
    from geometry_msgs.msg import Twist
    from nav_msgs.msg import Odometry

    from omni_common.se2 import relative, wrap_angle, yaw_from_quaternion

    rospy.init_node('odometry_drift_bench', disable_signals=True)
    rec = Recorder(rospy, Odometry, yaw_from_quaternion, wrap_angle)
    pub = rospy.Publisher('/cmd_vel', Twist, queue_size=1)
    deadline = time.monotonic() + 120.0
    while len(rec.snapshot()[0]) < len(MODES) + 1 or pub.get_num_connections() == 0:
        if time.monotonic() > deadline:
            raise RuntimeError(f'odometry topics missing: have {sorted(rec.snapshot()[0])}')
        time.sleep(0.2)
    rospy.sleep(1.0)
    start, path0, turned0 = rec.snapshot()
    wall0, sim0 = time.monotonic(), rospy.get_time()
    Driver(rospy, Twist, pub, rec, wrap_angle).run(route(loops))
    rospy.sleep(1.0)
    end, path1, turned1 = rec.snapshot()
    wall, sim = time.monotonic() - wall0, rospy.get_time() - sim0
    path, revs = path1 - path0, (turned1 - turned0) / (2.0 * math.pi)
    truth = relative(start['truth'], end['truth'])
    out = {}
    for mode in MODES:
        est = relative(start[mode], end[mode])
        pos_err = float(np.hypot(*(est[:2] - truth[:2])))
        yaw_err = abs(float(wrap_angle(est[2] - truth[2])))
        out[mode] = {'drift_pct': round(100.0 * pos_err / path, 4),
                     'yaw_deg_per_rev': round(math.degrees(yaw_err) / revs, 4),
                     'position_error_m': round(pos_err, 4)}
    out['route'] = {'path_m': round(path, 3), 'revolutions': round(revs, 3),
                    'sim_s': round(sim, 2), 'wall_s': round(wall, 2),
                    'achieved_rtf': round(sim / wall, 2)}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--rtf', type=float, default=2.0, help='simulator real_time_factor')
    ap.add_argument('--loops', type=int, default=3, help='repetitions of the route')
    args = ap.parse_args()
    port = free_port()
    env = ros_env(port)
    os.environ.update({k: env[k] for k in ('ROS_MASTER_URI', 'ROS_HOSTNAME', 'ROS_HOME')})
    with ProcessGroup() as group:
        start_processes(group, port, args.rtf, env)
        result = measure(args.loops)
    result['rtf_requested'] = args.rtf
    print(json.dumps(result))
    return 0


if __name__ == '__main__':
    sys.exit(main())

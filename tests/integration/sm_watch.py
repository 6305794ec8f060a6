"""Shared helpers of the navigation_sm integration tests: watch its topics and the log."""
import json
import os
import subprocess
import threading
import time

import rospy
from rosgraph_msgs.msg import Log
from smach_msgs.msg import SmachContainerStatus, SmachContainerStructure
from std_msgs.msg import String

ROOT = '/SM_ROOT'


class SmWatcher:
    """Collects navigation_sm's ~current_waypoint (JSON), its SMACH introspection
    (~smach/container_status of the root machine, ~smach/container_structure of every
    container) and the /rosout lines of one node; ``wait_for`` polls a predicate in wall
    time."""

    def __init__(self, node='/navigation_sm'):
        self.node = node
        self.lock = threading.Lock()
        self.progress, self.status, self.logs = [], [], []
        self.structures = {}
        self.control = rospy.Publisher('/state_control', String, queue_size=10, latch=True)
        rospy.Subscriber(f'{node}/current_waypoint', String, self._on_progress)
        rospy.Subscriber(f'{node}/smach/container_status', SmachContainerStatus,
                         self._on_status, queue_size=100)
        rospy.Subscriber(f'{node}/smach/container_structure', SmachContainerStructure,
                         self._on_structure, queue_size=100)
        rospy.Subscriber('/rosout', Log, self._log)

    def _on_progress(self, msg):
        with self.lock:
            self.progress.append(json.loads(msg.data))

    def _on_status(self, msg):
        if msg.path == ROOT:
            with self.lock:
                self.status.append(msg)

    def _on_structure(self, msg):
        with self.lock:
            self.structures[msg.path] = msg

    def _log(self, msg):
        if msg.name == self.node:
            with self.lock:
                self.logs.append((msg.level, msg.msg))

    def last_progress(self):
        with self.lock:
            return dict(self.progress[-1]) if self.progress else {}

    def events(self):
        """The 'event' fields of every ~current_waypoint message so far."""
        with self.lock:
            return [p.get('event') for p in self.progress]

    def progress_since(self, n):
        """~current_waypoint messages after the first n."""
        with self.lock:
            return list(self.progress[n:])

    def count(self):
        with self.lock:
            return len(self.progress)

    def active_state(self):
        """The root machine's active state in its last status ('None' when not running)."""
        with self.lock:
            return self.status[-1].active_states[0] if self.status else None

    def root_statuses(self):
        with self.lock:
            return list(self.status)

    def structure(self, path=ROOT):
        with self.lock:
            return self.structures.get(path)

    def log_lines(self, level=None):
        with self.lock:
            return [m for lv, m in self.logs if level is None or lv == level]

    def send(self, word):
        self.control.publish(String(data=word))

    def wait_for(self, predicate, timeout, what):
        t0 = time.monotonic()
        while not rospy.is_shutdown():
            if predicate():
                return time.monotonic() - t0
            if time.monotonic() - t0 > timeout:
                raise AssertionError(f'timed out after {timeout} s waiting for {what}; last '
                                     f'progress {self.last_progress()}, state '
                                     f'{self.active_state()}')
            time.sleep(0.02)
        raise AssertionError('ROS shut down')


def run_set_goal_action(args, timeout):
    """Run ``rosrun omni_navigation set_goal_action ARGS`` on the test's master; returns
    (exit code, stdout + stderr)."""
    proc = subprocess.run(['rosrun', 'omni_navigation', 'set_goal_action', *args],
                          capture_output=True, text=True, timeout=timeout, env=dict(os.environ))
    return proc.returncode, proc.stdout + proc.stderr

"""A user's own package, outside this workspace, whose scripts say ``#!/usr/bin/env python``.

rostest puts a directory holding ``python`` -> the interpreter rostest itself runs on
(Debian's /usr/bin/python3) first on PATH, so such a script runs there and not in the venv:
it must still import smach, smach_ros and the omni_* packages (scripts/env.sh gives every
python the workspace's packages). The scratch package here is a user's: a package.xml, a
smach_ros node and a rostest, on ROS_PACKAGE_PATH beside the workspace. About 10 s.
"""
from __future__ import annotations

import os
import subprocess
import textwrap
from pathlib import Path

PACKAGE_XML = """\
<?xml version="1.0"?>
<package format="2">
  <name>user_pkg</name>
  <version>0.0.1</version>
  <description>A user's scratch package</description>
  <maintainer email="user@example.com">user</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
"""

# A smach_ros machine: waits on /user_pkg/go (MonitorState), then answers with the interpreter
# it ran on and a number computed by an omni_* core (numpy, numba inside).
NODE = """\
#!/usr/bin/env python
import sys

import rospy
import smach
import smach_ros
from std_msgs.msg import String

from omni_common.se2 import wrap_angle
from omni_navigation.costmap.costs import LETHAL_OBSTACLE


class Answer(smach.State):
    def __init__(self, pub):
        smach.State.__init__(self, outcomes=['done'])
        self.pub = pub

    def execute(self, ud):
        self.pub.publish(String(data='%s %.3f %d' % (sys.executable, wrap_angle(7.0),
                                                     LETHAL_OBSTACLE)))
        return 'done'


rospy.init_node('user_node')
pub = rospy.Publisher('answer', String, queue_size=1, latch=True)
sm = smach.StateMachine(outcomes=['finished'])
with sm:
    smach.StateMachine.add('WAIT', smach_ros.MonitorState('go', String, lambda ud, msg: False),
                           transitions={'invalid': 'ANSWER', 'valid': 'WAIT',
                                        'preempted': 'finished'})
    smach.StateMachine.add('ANSWER', Answer(pub), transitions={'done': 'finished'})
sm.execute()
rospy.spin()
"""

TEST = """\
#!/usr/bin/env python
import sys
import unittest

import rospy
import rostest
from std_msgs.msg import String


class UserNode(unittest.TestCase):
    def test_machine_answers(self):
        rospy.init_node('user_test')
        answers = []
        rospy.Subscriber('answer', String, lambda m: answers.append(m.data))
        go = rospy.Publisher('go', String, queue_size=1, latch=True)
        deadline = rospy.Time.now() + rospy.Duration(30.0)
        while not answers and rospy.Time.now() < deadline:
            go.publish(String(data='go'))
            rospy.sleep(0.2)
        self.assertTrue(answers, 'no answer from the smach node in 30 s')
        exe, angle, lethal = answers[0].split()
        self.assertIn('rostest_bin_hook', exe, 'the node did not run on the python rostest '
                      'puts first on PATH: ' + exe)
        self.assertAlmostEqual(float(angle), 7.0 - 2 * 3.141592653589793, places=3)
        self.assertEqual(int(lethal), 254)
        print('test ran on', sys.executable)


if __name__ == '__main__':
    rostest.rosrun('user_pkg', 'user_test', UserNode)
"""

LAUNCH = """\
<launch>
  <node pkg="user_pkg" type="user_node.py" name="user_node" output="screen"/>
  <test test-name="user_test" pkg="user_pkg" type="user_test.py" time-limit="60.0"/>
</launch>
"""


def make_package(root: Path) -> Path:
    pkg = root / "user_pkg"
    (pkg / "scripts").mkdir(parents=True)
    (pkg / "test").mkdir()
    (pkg / "package.xml").write_text(PACKAGE_XML)
    for name, text in (("user_node.py", NODE), ("user_test.py", TEST)):
        path = pkg / "scripts" / name
        path.write_text(textwrap.dedent(text))
        path.chmod(0o755)
    (pkg / "test" / "user.test").write_text(LAUNCH)
    return pkg


def test_env_python_script_runs_under_rostest(tmp_path):
    pkg = make_package(tmp_path / "src")
    env = dict(os.environ)
    env["ROS_PACKAGE_PATH"] = f"{tmp_path / 'src'}:{env.get('ROS_PACKAGE_PATH', '')}"
    env["ROS_HOME"] = str(tmp_path / "home")
    proc = subprocess.run(["rostest", str(pkg / "test" / "user.test")], env=env, cwd=tmp_path,
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "RESULT: SUCCESS" in out, out[-4000:]

"""omni_common.publisher_ros: a subscriber that stops reading is dropped after the send timeout and
the publisher goes on; the others keep receiving.

On a master of its own: a publisher process sends 200 kB messages at 50 Hz through
``direct_publisher`` (send timeout 0.5 s) to two subscriber processes; one of them is stopped
(SIGSTOP) before the sending starts, so its socket buffers fill within about a second. Every
``publish()`` must return within the timeout plus 0.3 s, the stopped subscriber's connection
must be gone at the end, and the running one must have received at least 90 % of the messages.
(With rospy's plain ``queue_size=None`` the publisher would block for good.) About 15 s.

And move_base's action server (``SettledActionServer``) sends its status, result and feedback
that way: a client gets a goal's feedback and result, and the server's connections are not
rospy's queued ones. About 15 s.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap

from omni_eval import procs
from omni_eval.procs import ProcessGroup, free_port, ros_env

PUBLISHER = textwrap.dedent("""
    import json, sys, time
    import rospy
    from std_msgs.msg import String
    from omni_common.publisher_ros import direct_publisher
    rospy.init_node('direct_pub_test_publisher')
    pub = direct_publisher('/big', String, send_timeout=0.5)
    deadline = time.monotonic() + 30.0
    while pub.get_num_connections() < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    print('ready', pub.get_num_connections(), flush=True)
    time.sleep(1.5)                      # the test stops one subscriber meanwhile
    msg = String(data='x' * 200_000)
    durations = []
    for k in range(300):                 # 6 s at 50 Hz
        t = time.monotonic()
        pub.publish(msg)
        durations.append(time.monotonic() - t)
        time.sleep(max(0.0, 0.02 - durations[-1]))
    print(json.dumps({'sent': len(durations), 'max_s': max(durations),
                      'connections': pub.get_num_connections()}), flush=True)
""")

SUBSCRIBER = textwrap.dedent("""
    import sys, time
    import rospy
    from std_msgs.msg import String
    rospy.init_node(sys.argv[1])
    count = [0]
    rospy.Subscriber('/big', String, lambda m: count.__setitem__(0, count[0] + 1),
                     queue_size=1000, buff_size=2**24)
    end = time.monotonic() + float(sys.argv[2])
    while time.monotonic() < end and not rospy.is_shutdown():
        time.sleep(0.1)
    print(count[0], flush=True)
""")


def start_master(group: ProcessGroup, home) -> dict:
    """A master of the test's own on a free port; the environment to reach it."""
    port = free_port()
    env = ros_env(port, str(home))
    procs.start_master(group, port, env)
    return env


def test_a_stopped_subscriber_is_dropped_and_the_publisher_goes_on(tmp_path):
    with ProcessGroup(grace=3.0) as group:
        env = start_master(group, tmp_path)
        good = group.start([sys.executable, "-c", SUBSCRIBER, "good", "14"], env=env,
                           stdout=subprocess.PIPE, text=True)
        stalled = group.start([sys.executable, "-c", SUBSCRIBER, "stalled", "14"], env=env,
                              stdout=subprocess.DEVNULL)
        publisher = group.start([sys.executable, "-c", PUBLISHER], env=env,
                                stdout=subprocess.PIPE, text=True)
        ready = publisher.stdout.readline().split()
        assert ready == ["ready", "2"], f"the subscribers did not connect: {ready}"
        os.kill(stalled.pid, signal.SIGSTOP)
        try:
            out, _ = publisher.communicate(timeout=60.0)
        finally:
            os.kill(stalled.pid, signal.SIGCONT)
        result = json.loads(out.strip().splitlines()[-1])
        received = int(good.communicate(timeout=60.0)[0].split()[-1])
    assert result["sent"] == 300
    assert result["max_s"] < 0.5 + 0.3, f"a publish() waited {result['max_s']:.2f} s"
    assert result["connections"] == 1, "the stopped subscriber's connection was not dropped"
    assert received >= 0.9 * result["sent"], f"the running subscriber got {received} of 300"


SERVER = textwrap.dedent("""
    import json, os, time
    import rospy
    from move_base_msgs.msg import MoveBaseAction, MoveBaseFeedback
    from omni_navigation.move_base.action_ros import SettledActionServer
    rospy.init_node('direct_action_test_server')
    def execute(goal):
        for _ in range(20):
            server.publish_feedback(MoveBaseFeedback())
            time.sleep(0.05)
        server.set_succeeded(text='done')
    server = SettledActionServer('move_base', MoveBaseAction, execute)
    server.start()
    time.sleep(8.0)
    pubs = {name: getattr(server.action_server, name)
            for name in ('status_pub', 'result_pub', 'feedback_pub')}
    kinds = {name: sorted({type(c).__name__ for c in pub.impl.connections})
             for name, pub in pubs.items()}
    print(json.dumps(kinds), flush=True)
    rospy.signal_shutdown('done')
    os._exit(0)  # SimpleActionServer's execute thread does not end by itself
""")

CLIENT = textwrap.dedent("""
    import actionlib, rospy
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
    rospy.init_node('direct_action_test_client')
    client = actionlib.SimpleActionClient('move_base', MoveBaseAction)
    assert client.wait_for_server(rospy.Duration(20.0)), 'no server'
    feedback = [0]
    goal = MoveBaseGoal()
    goal.target_pose.header.frame_id = 'map'
    goal.target_pose.pose.orientation.w = 1.0
    client.send_goal(goal, feedback_cb=lambda fb: feedback.__setitem__(0, feedback[0] + 1))
    client.wait_for_result(rospy.Duration(20.0))
    print(client.get_state(), feedback[0], client.get_goal_status_text(), flush=True)
    rospy.sleep(10.0)  # connected while the server looks at its connections
""")


def test_move_base_action_server_sends_status_result_and_feedback_directly(tmp_path):
    """move_base's action server (SettledActionServer): its status, result and feedback
    publishers write from the calling thread (no rospy QueuedConnection, whose hand-over gives
    up the GIL once per subscriber each control cycle), and a client still gets the feedback,
    the status and the result of a goal."""
    with ProcessGroup(grace=3.0) as group:
        env = start_master(group, tmp_path)
        server = group.start([sys.executable, "-c", SERVER], env=env, stdout=subprocess.PIPE,
                             text=True)
        client = group.start([sys.executable, "-c", CLIENT], env=env, stdout=subprocess.PIPE,
                             text=True)
        state, feedback, text = client.stdout.readline().split()
        kinds = json.loads(server.communicate(timeout=60.0)[0].strip().splitlines()[-1])
    assert (state, text) == ("3", "done"), f"the goal ended in state {state} ({text})"
    assert int(feedback) >= 10, f"the client got {feedback} of 20 feedback messages"
    for name, classes in kinds.items():
        assert classes and "QueuedConnection" not in classes, f"{name}: {classes}"

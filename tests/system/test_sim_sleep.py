"""omni_common.sim_sleep_ros under a node started by omni_common.node: on simulated time, a
``rospy.Timer``, a ``rospy.Rate`` loop and ``rospy.sleep`` keep rospy's behaviour while each
sleeping thread is woken at its own deadline.

On a master of its own with /use_sim_time: a clock process publishes /clock at 50 Hz of wall
time in 20 ms steps from 100 s, jumps back to 100 s after 4 s (a simulator reset) and goes on
for 4 s more. The node under test runs a 10 Hz Timer (reset=True), a 5 Hz Rate loop and a thread
doing ``rospy.sleep(0.5)`` over and over, then, at the end, a ``rospy.sleep(100)`` that its
shut-down must interrupt. Checked: the Timer's and the loop's periods in sim time, that both go on
after the jump, each ``rospy.sleep(0.5)`` lasting 0.5 s of sim time (to one clock step), the jump
raising ``ROSTimeMovedBackwardsException`` in the sleep it cut, the shut-down ending the long
sleep at once, and that the sleeps went through the deadlines (rospy's own sleep replaced).
About 15 s.
"""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

from omni_eval.procs import ProcessGroup, free_port, ros_env, start_master

CLOCK = textwrap.dedent("""
    import time
    import rospy
    from rosgraph_msgs.msg import Clock
    rospy.init_node('sim_sleep_test_clock')
    pub = rospy.Publisher('/clock', Clock, queue_size=10)
    deadline = time.monotonic() + 30.0
    while pub.get_num_connections() < 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(1.0)
    for part in range(2):                # 4 s each, the second after a jump back to 100 s
        ns = 100 * 10**9
        for _ in range(200):
            pub.publish(Clock(clock=rospy.Time(nsecs=ns)))
            ns += 20 * 10**6
            time.sleep(0.02)
    time.sleep(3.0)
""")

NODE = textwrap.dedent("""
    import json, threading, time
    import rospy
    from omni_common import node, sim_sleep_ros
    node.init('sim_sleep_test_node')
    out = {'timer': [], 'rate': [], 'sleeps': [], 'backwards': 0, 'waiting': 0}
    def on_timer(event):
        out['timer'].append(event.current_real.to_sec())
    timer = rospy.Timer(rospy.Duration(0.1), on_timer, reset=True)
    def rate_loop():
        rate = rospy.Rate(5.0, reset=True)
        while not rospy.is_shutdown():
            try:
                rate.sleep()
            except rospy.ROSInterruptException:
                return
            out['rate'].append(rospy.get_time())
    def sleeper():
        while rospy.get_time() == 0.0 and not rospy.is_shutdown():
            time.sleep(0.01)
        while not rospy.is_shutdown():
            start = rospy.get_time()
            try:
                rospy.sleep(0.5)
            except rospy.ROSTimeMovedBackwardsException:
                out['backwards'] += 1
                continue
            except rospy.ROSInterruptException:
                return
            out['sleeps'].append(rospy.get_time() - start)
    for target in (rate_loop, sleeper):
        threading.Thread(target=target, daemon=True).start()
    time.sleep(11.0)                     # the clock's 8 s and its start
    out['waiting'] = len(sim_sleep_ros._deadlines)
    out['replaced'] = rospy.sleep is sim_sleep_ros.sleep
    ended = {}
    def long_sleep():
        try:
            rospy.sleep(100.0)
            ended['how'] = 'returned'
        except rospy.ROSInterruptException:
            ended['how'] = 'interrupted'
        ended['after_shutdown_s'] = time.monotonic() - ended['shutdown']
    waiter = threading.Thread(target=long_sleep)
    waiter.start()
    time.sleep(0.5)
    ended['shutdown'] = time.monotonic()
    rospy.signal_shutdown('test over')
    waiter.join(5.0)
    out['long_sleep'] = ended
    print(json.dumps(out), flush=True)
""")


def periods(stamps: list[float]) -> list[float]:
    return [b - a for a, b in zip(stamps, stamps[1:], strict=False) if b > a]


def test_timers_rates_and_sleeps_on_sim_time(tmp_path):
    with ProcessGroup(grace=3.0) as group:
        port = free_port()
        env = ros_env(port, str(tmp_path))
        start_master(group, port, env)
        subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=env, check=True,
                       timeout=30)
        node = group.start([sys.executable, "-c", NODE], env=env, stdout=subprocess.PIPE,
                           text=True)
        group.start([sys.executable, "-c", CLOCK], env=env, stdout=subprocess.DEVNULL)
        out = json.loads(node.communicate(timeout=60.0)[0].strip().splitlines()[-1])
    assert out["replaced"], "rospy.sleep is not omni_common's after omni_common.node.init"
    timer, rate = out["timer"], out["rate"]
    # each part of the clock (4 s) gives about 40 timer events and 20 loop passes
    assert len(timer) >= 70 and len(rate) >= 35, (len(timer), len(rate))
    for name, stamps, period in (("timer", timer, 0.1), ("rate", rate, 0.2)):
        gaps = periods(stamps)
        assert all(abs(g - period) < 0.021 for g in gaps), (name, sorted(gaps)[:3],
                                                             sorted(gaps)[-3:])
        back = any(b < a for a, b in zip(stamps, stamps[1:], strict=False))
        assert back, f"{name}: no jump back seen"
        assert max(stamps) > 103.5 and stamps[-1] > 103.0, f"{name} stopped after the jump"
    sleeps = out["sleeps"]
    assert len(sleeps) >= 12, sleeps
    assert all(0.5 - 1e-6 <= s <= 0.52 + 1e-6 for s in sleeps), sorted(sleeps)[-3:]
    assert out["backwards"] >= 1, "the jump back raised no ROSTimeMovedBackwardsException"
    assert out["waiting"] >= 2, f"{out['waiting']} sleeps waited on the deadlines"
    ended = out["long_sleep"]
    # rospy's own sleep looks at the shut-down every 0.5 s
    assert ended.get("how") == "interrupted" and ended["after_shutdown_s"] < 0.3, ended

"""omni_common.sim_sleep_ros without a master: rospy's simulated time set as its /clock callback
sets it, a sleeping thread woken at its end, and the paths where the time was set another way
(tests/system/test_sim_sleep.py runs it under a real master and /clock)."""
import threading
import time

import pytest
import rospy
import rospy.impl.simtime
import rospy.rostime

from omni_common import sim_sleep_ros


@pytest.fixture
def sim_time():
    saved = (rospy.rostime._rostime_initialized, rospy.rostime._rostime_current)
    rospy.rostime.set_rostime_initialized(True)
    sim_sleep_ros.install()
    clock = rospy.impl.simtime._set_rostime          # what /clock's callback calls
    clock(rospy.Time(100, 0))
    yield clock
    sim_sleep_ros.uninstall()
    rospy.rostime._rostime_initialized, rospy.rostime._rostime_current = saved


def sleep_in_thread(duration, registers=True):
    out = {}

    def run():
        try:
            rospy.sleep(duration)
            out['how'] = 'returned'
        except rospy.ROSTimeMovedBackwardsException:
            out['how'] = 'backwards'
        out['at'] = rospy.get_time()

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 5.0
    while registers and len(sim_sleep_ros._deadlines) == 0 and time.monotonic() < deadline:
        time.sleep(0.001)
    return thread, out


def test_a_sleep_returns_when_the_clock_reaches_its_end(sim_time):
    thread, out = sleep_in_thread(0.5)
    for ns in range(100_100_000_000, 100_500_000_001, 100_000_000):
        assert not out, f'woke before its end: {out}'
        sim_time(rospy.Time(nsecs=ns))
        time.sleep(0.01)
    thread.join(2.0)
    assert out == {'how': 'returned', 'at': 100.5}
    assert len(sim_sleep_ros._deadlines) == 0


def test_a_jump_back_raises_in_the_sleep(sim_time):
    thread, out = sleep_in_thread(1.0)
    sim_time(rospy.Time(50, 0))
    thread.join(2.0)
    assert out.get('how') == 'backwards'


def test_time_set_around_the_clock_callback_falls_back_to_rospys_wait(sim_time):
    """The deadlines already past the end while rospy's time is not (the time set by another
    way than /clock): the sleep waits on rospy's condition, and returns once the time is there."""
    sim_sleep_ros._deadlines.advance(rospy.Time(200, 0).to_nsec())
    thread, out = sleep_in_thread(1.0, registers=False)
    time.sleep(0.05)
    assert not out
    sim_sleep_ros._original['set_rostime'](rospy.Time(101, 0))   # rospy's own, no deadlines
    thread.join(2.0)
    assert out == {'how': 'returned', 'at': 101.0}

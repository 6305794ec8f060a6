"""Sim time jumping back (a simulator reset) mid-wait: omni_common.tf_ros.Buffer ends a lookup
with a transform error (tf2_ros's own Buffer raises ROSTimeMovedBackwardsException from
rospy.sleep), and actionlib's status timer is replaced by one that restarts.
"""
import threading
import time

import pytest
import rospy
import rospy.rostime as rostime
import tf2_ros

from omni_common.actionlib_ros import keep_status_across_time_jumps
from omni_common.tf_ros import Buffer


@pytest.fixture
def sim_time():
    """rospy's clock in sim-time mode at 10 s, restored afterwards."""
    rostime.set_rostime_initialized(True)
    rostime._set_rostime(rospy.Time(10))
    yield
    rostime._rostime_current = None   # back to wall-clock mode


def jump_back_while_waiting(buffer_class):
    """Look up a missing transform with a 1 s timeout; send the clock back from 10 s to 2 s."""
    result = {}

    def lookup():
        try:
            buffer_class(debug=False).lookup_transform('map', 'base', rospy.Time(0),
                                                       rospy.Duration(1.0))
        except BaseException as err:  # noqa: BLE001 - the test reports what was raised
            result['raised'] = err

    thread = threading.Thread(target=lookup, daemon=True)
    thread.start()
    time.sleep(0.2)
    cond = rostime.get_rostime_cond()
    with cond:
        rostime._set_rostime(rospy.Time(2))
        cond.notify_all()
    thread.join(5.0)
    assert not thread.is_alive(), 'the lookup never returned'
    return result.get('raised')


def test_a_jump_back_ends_the_wait_with_a_transform_error(sim_time):
    err = jump_back_while_waiting(Buffer)
    assert isinstance(err, tf2_ros.TransformException), repr(err)


def test_tf2_ros_buffer_raises_on_the_same_jump(sim_time):
    """The case Buffer exists for (if tf2_ros stops raising, Buffer can go)."""
    err = jump_back_while_waiting(tf2_ros.Buffer)
    assert isinstance(err, rospy.ROSTimeMovedBackwardsException), repr(err)


class FakeActionServer:
    """What keep_status_across_time_jumps touches of actionlib's ActionServer."""

    def __init__(self):
        self.status_frequency = 50.0
        self.published = threading.Event()
        self.status_timer = rospy.Timer(rospy.Duration(1.0 / self.status_frequency),
                                        lambda _e: None)

    def publish_status_async(self, _event):
        self.published.set()


def test_the_status_timer_is_replaced_by_one_that_resets():
    server = FakeActionServer()
    old = server.status_timer
    keep_status_across_time_jumps(server)
    try:
        assert server.status_timer is not old and server.status_timer._reset
        assert server.published.wait(2.0), 'the new timer never published the status'
        old.join(2.0)
        assert not old.is_alive(), 'the old timer still runs'
    finally:
        server.status_timer.shutdown()

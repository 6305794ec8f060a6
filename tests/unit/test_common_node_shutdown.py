"""omni_common.node.quiet_at_shutdown: rospy's errors end a callback quietly only at shut-down."""
import pytest
import rospy

from omni_common import node


def waits(kind):
    @node.quiet_at_shutdown
    def callback(msg):
        """A callback."""
        if kind is not None:
            raise kind("ROS shutdown request")
        return msg * 2
    return callback


@pytest.mark.parametrize("kind", [rospy.ROSInterruptException, rospy.ROSException])
def test_rospy_errors_end_the_callback_quietly_at_shutdown(monkeypatch, kind):
    monkeypatch.setattr(node, "shutting_down", lambda: True)
    assert waits(kind)(3) is None
    assert waits(None)(3) == 6 and waits(None).__doc__ == "A callback."


@pytest.mark.parametrize("kind", [rospy.ROSInterruptException, rospy.ROSException])
def test_rospy_errors_are_raised_before_the_shutdown(monkeypatch, kind):
    monkeypatch.setattr(node, "shutting_down", lambda: False)
    with pytest.raises(kind):
        waits(kind)(3)


def test_other_errors_are_raised_at_shutdown_too(monkeypatch):
    monkeypatch.setattr(node, "shutting_down", lambda: True)
    with pytest.raises(ValueError):
        waits(ValueError)(3)

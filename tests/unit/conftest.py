"""pytest fixtures of the unit tests that run smach machines."""
import pytest
import smach
from smach import log as smach_log
from smach import util as smach_util


@pytest.fixture
def no_shutdown():
    """Machines run as if nothing shut down: importing smach_ros (another test module) points
    smach's shutdown check at rospy, which a test of a node's fatal exit shuts down. Modules
    that run machines use it for every test (``pytestmark``)."""
    saved = smach_util._ShutdownCheck.check
    smach.set_shutdown_check(lambda: False)
    yield
    smach_util._ShutdownCheck.check = saved


@pytest.fixture
def logs():
    """smach's log lines, per level, while the test runs (the previous loggers restored)."""
    saved = (smach_log._Loggers.info, smach_log._Loggers.warn, smach_log._Loggers.debug,
             smach_log._Loggers.error)
    lines = {'info': [], 'warn': [], 'debug': [], 'error': []}
    smach.set_loggers(lines['info'].append, lines['warn'].append, lines['debug'].append,
                      lines['error'].append)
    yield lines
    smach.set_loggers(*saved)

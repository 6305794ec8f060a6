"""smach (dropins/smach), smach's loggers: against smach's documented behaviour (the wiki tutorials
and the API documentation of executive_smach); where that and smach 2.5.2's code disagree,
against the code, each test's docstring saying which. No ROS: smach is pure Python."""
from __future__ import annotations

import subprocess
import sys

import pytest
import smach
from smach import log as smach_log
from smach_test_states import Bar, Foo, Recorder

pytestmark = pytest.mark.usefixtures('no_shutdown')


# ---- logging ------------------------------------------------------------------------------

@pytest.fixture
def loggers():
    """smach's default loggers for the test (smach_ros, imported by another test module, points
    them at rospy); the loggers in use before are given back afterwards."""
    saved = (smach.loginfo, smach.logwarn, smach.logdebug, smach.logerr)
    smach.set_loggers(smach_log.loginfo, smach_log.logwarn, smach_log.logdebug, smach_log.logerr)
    yield
    smach.set_loggers(*saved)


def two_state_machine():
    sm = smach.StateMachine(outcomes=['outcome4'])
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR',
                                                          'outcome2': 'outcome4'})
        smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
    return sm


def test_default_loggers_print_on_stdout_with_smachs_prefixes(loggers, capsys):
    """smach's log.py: without smach_ros, loginfo / logwarn / logdebug / logerr print the
    message on stdout after '[  INFO ] : ', '[  WARN ] : ', '[ DEBUG ] : ', '[ ERROR ] : ', so
    a plain-Python tutorial shows its transitions."""
    sm = two_state_machine()
    assert sm.execute() == 'outcome4'
    smach.logwarn('w')
    smach.logerr('e')
    out, err = capsys.readouterr()
    lines = out.splitlines()
    assert "[  INFO ] : State machine transitioning 'FOO':'outcome1'-->'BAR'" in lines
    assert "[  INFO ] : State machine terminating 'FOO':'outcome2':'outcome4'" in lines
    assert lines.count("[  INFO ] : State machine transitioning 'BAR':'outcome2'-->'FOO'") == 3
    assert "[ DEBUG ] : Adding state 'FOO' to the state machine with transitions " \
        "{'outcome1': 'BAR', 'outcome2': 'outcome4'}" in lines
    assert lines[-2:] == ['[  WARN ] : w', '[ ERROR ] : e'] and err == ''
    fresh = subprocess.run([sys.executable, '-c', 'import smach; smach.loginfo(1); '
                            'smach.logdebug(2)'], capture_output=True, text=True, check=True)
    assert fresh.stdout.splitlines() == ['[  INFO ] : 1', '[ DEBUG ] : 2']


def test_smach_logs_through_the_package_attributes_looked_up_at_each_message(loggers):
    """smach's log.py: set_loggers(info, warn, debug, error) assigns smach.loginfo, logwarn,
    logdebug and logerr, and smach's code calls those attributes; assigning one directly
    (``smach.loginfo = f``) redirects it the same way."""
    got = []
    smach.set_loggers(*(lambda m, k=k: got.append((k, m)) for k in ('i', 'w', 'd', 'e')))
    smach.loginfo('a')
    smach.logwarn('b')
    smach.logdebug('c')
    smach.logerr('d')
    assert got == [('i', 'a'), ('w', 'b'), ('d', 'c'), ('e', 'd')]
    infos = []

    def record(msg):
        infos.append(msg)

    smach.loginfo = record
    two_state_machine().execute()
    assert "State machine transitioning 'FOO':'outcome1'-->'BAR'" in infos
    assert smach_log._Loggers.info is record  # what the logs fixture saves


def test_set_loggers_with_smachs_own_loggers_does_not_recurse(loggers, capsys):
    """Two idioms of public smach code: set_loggers(smach.loginfo, smach.logwarn,
    smach.logdebug, smach.logerr) keeps the loggers as they are, and set_loggers(no_log, no_log,
    smach.logwarn, smach.logerr) silences info and prints debug messages as warnings; smach
    stores what it is given, so neither calls itself."""
    smach.set_loggers(smach.loginfo, smach.logwarn, smach.logdebug, smach.logerr)
    assert smach.loginfo is smach_log.loginfo and smach.logdebug is smach_log.logdebug

    def no_log(msg):
        pass

    smach.set_loggers(no_log, no_log, smach.logwarn, smach.logerr)
    assert two_state_machine().execute() == 'outcome4'
    out = capsys.readouterr().out
    assert '[  INFO ]' not in out and '[ DEBUG ]' not in out
    assert "[  WARN ] : Adding state 'FOO' to the state machine" in out


def test_set_loggers_accepts_none_and_logging_then_raises_where_smach_logs(loggers):
    """smach's set_loggers checks nothing: set_loggers(None, None, None, None) is accepted, and
    the next message calls None, a TypeError at the place that logs (here the machine's start
    message, so execute raises)."""
    smach.set_loggers(None, None, None, None)
    assert smach.loginfo is None and smach.logerr is None
    sm = smach.StateMachine(outcomes=['done'])
    with pytest.raises(TypeError, match="'NoneType' object is not callable"):
        with sm:
            smach.StateMachine.add('A', Recorder('A', ['done'], []))
    smach.set_loggers(smach_log.loginfo, None, smach_log.logdebug, smach_log.logerr)
    sm = two_state_machine()
    smach.set_loggers(None, None, None, None)
    with pytest.raises(TypeError, match="'NoneType' object is not callable"):
        sm.execute()

"""smach (dropins/smach): containers pickled, deep-copied and built one per thread, and the
package imports nothing of ROS; against smach's documented behaviour and its changelog, each
test's docstring saying which."""
from __future__ import annotations

import ast
import copy
import pickle
import subprocess
import sys
import threading
from pathlib import Path

import pytest
import smach
from smach_test_states import Bar, Foo, Recorder, quick

pytestmark = pytest.mark.usefixtures('no_shutdown')
SMACH_SRC = Path(__file__).resolve().parents[2] / 'dropins' / 'smach' / 'src' / 'smach'


# ---- construction in threads; no ROS inside --------------------------------------------------

# ---- copying --------------------------------------------------------------------------------

def copyable_machine():
    """SM (userdata x=1): FOO, BAR as in the tutorial, then CONC (A, B) -> 'done'."""
    conc = smach.Concurrence(outcomes=['done'], default_outcome='done',
                             outcome_map={'done': {'A': 'a', 'B': 'b'}})
    with conc:
        smach.Concurrence.add('A', quick('A', 'a'))
        smach.Concurrence.add('B', quick('B', 'b'))
    sm = smach.StateMachine(outcomes=['done'])
    sm.userdata.x = 1
    with sm:
        smach.StateMachine.add('FOO', Foo(), transitions={'outcome1': 'BAR',
                                                          'outcome2': 'CONC'})
        smach.StateMachine.add('BAR', Bar(), transitions={'outcome2': 'FOO'})
        smach.StateMachine.add('CONC', conc)
    return sm


@pytest.mark.parametrize('how', ['pickle', 'deepcopy'])
def test_machines_and_concurrences_can_be_pickled_and_deep_copied(how):
    """smach 2.5.1 ('Fix: state machines cannot be pickled'): pickle.dumps of a StateMachine
    works, its lock left out and made anew in the copy. Here the same holds for a Concurrence
    (its condition) and the userdata (its lock), and for copy.deepcopy; the copy is a machine of
    its own that runs like the original, before and after the original has run."""
    def clone(obj):
        return pickle.loads(pickle.dumps(obj)) if how == 'pickle' else copy.deepcopy(obj)

    sm = copyable_machine()
    for original in (sm, sm['CONC']):
        twin = clone(original)
        assert type(twin) is type(original) and sorted(twin.get_children()) == \
            sorted(original.get_children())
        assert twin.get_children()['CONC' if original is sm else 'A'] is not \
            original.get_children()['CONC' if original is sm else 'A']
    twin = clone(sm)
    assert twin._lock is not sm._lock and twin['CONC']._cond is not sm['CONC']._cond
    assert twin.userdata.x == 1 and twin.userdata._lock is not sm.userdata._lock
    assert twin.execute() == 'done' and twin['FOO'].counter == 3 and sm['FOO'].counter == 0
    assert sm.execute() == 'done'
    again = clone(sm)
    again['FOO'].counter = 0
    assert again.execute() == 'done' and again.get_active_states() == ['None']


def test_each_thread_builds_its_own_containers():
    barrier = threading.Barrier(2)
    built = {}

    def build(name):
        sm = smach.StateMachine(outcomes=['done'])
        with sm:
            barrier.wait()
            smach.StateMachine.add(name, Recorder(name, ['done'], []))
            barrier.wait()
        built[name] = sorted(sm.get_children())

    threads = [threading.Thread(target=build, args=(n,)) for n in ('A', 'B')]
    for t in threads:
        t.start()
    for t in threads:
        t.join(2.0)
    assert built == {'A': ['A'], 'B': ['B']}


def test_smach_imports_nothing_of_ros():
    allowed = set(sys.stdlib_module_names) | {'smach'}
    for path in sorted(SMACH_SRC.glob('*.py')):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ''] if isinstance(node, ast.ImportFrom) else []
            for name in names:
                assert name.split('.')[0] in allowed, f'{path.name} imports {name}'
    out = subprocess.run([sys.executable, '-c', 'import sys, smach; print(sorted(m for m in '
                          "sys.modules if m.split('.')[0] in ('rospy', 'genpy', 'roslib')))"],
                         capture_output=True, text=True, check=True)
    assert out.stdout.strip() == '[]'

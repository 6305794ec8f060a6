"""The smach states and helpers that the smach unit tests (tests/unit/test_smach_*.py) share:
a scripted state, the Getting Started tutorial's Foo and Bar, a state that waits for a
preempt, a quick Concurrence child, and a machine run in a thread."""
from __future__ import annotations

import threading
import time

import smach


class Recorder(smach.State):
    """Returns the outcomes of ``script`` in turn (the last one for ever); logs each visit."""

    def __init__(self, name, script, visits, outcomes=None, **keys):
        super().__init__(outcomes=outcomes or sorted(set(script)), **keys)
        self.name, self.script, self.visits = name, list(script), visits

    def execute(self, ud):
        self.visits.append(self.name)
        return self.script.pop(0) if len(self.script) > 1 else self.script[0]


class Foo(smach.State):
    def __init__(self):
        smach.State.__init__(self, outcomes=['outcome1', 'outcome2'])
        self.counter = 0

    def execute(self, userdata):
        if self.counter < 3:
            self.counter += 1
            return 'outcome1'
        return 'outcome2'


class Bar(smach.State):
    def __init__(self):
        smach.State.__init__(self, outcomes=['outcome2'])

    def execute(self, userdata):
        return 'outcome2'


class Waiter(smach.State):
    """Polls preempt_requested until preempted (services it) or ``limit`` seconds pass."""

    def __init__(self, started: threading.Event, service=True, limit=5.0):
        super().__init__(outcomes=['timeout', 'preempted'])
        self.started, self.service, self.limit = started, service, limit

    def execute(self, ud):
        self.started.set()
        t0 = time.monotonic()
        while time.monotonic() - t0 < self.limit:
            if self.preempt_requested():
                if self.service:
                    self.service_preempt()
                return 'preempted'
            time.sleep(0.001)
        return 'timeout'


def run_in_thread(container):
    result = {}
    thread = threading.Thread(target=lambda: result.setdefault('outcome', container.execute()))
    thread.start()
    return thread, result



CHILD_OUTCOMES = ['a', 'b', 'done', 'finished', 'outcome1', 'other']



def quick(name, outcome):
    """A child that returns ``outcome`` at once (it declares every outcome of these tests)."""
    return Recorder(name, [outcome], [], outcomes=CHILD_OUTCOMES)


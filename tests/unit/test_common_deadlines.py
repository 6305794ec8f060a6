"""omni_common.deadlines: waiters woken when the clock reaches their deadline, all of them when
it goes back, and none before."""
import threading
import time

from omni_common.deadlines import Deadlines


def test_advance_wakes_only_the_deadlines_it_reaches_in_order():
    d = Deadlines()
    d.advance(0)
    events = {t: d.add(t) for t in (300, 100, 200, 400)}
    assert len(d) == 4
    assert d.advance(99) == 0 and not any(e.is_set() for e in events.values())
    assert d.advance(200) == 2
    assert [t for t, e in sorted(events.items()) if e.is_set()] == [100, 200]
    assert d.advance(299) == 0 and len(d) == 2
    assert d.advance(10_000) == 2 and len(d) == 0
    assert all(e.is_set() for e in events.values())


def test_a_deadline_already_reached_needs_no_wait():
    d = Deadlines()
    assert d.add(5) is not None          # no time given yet: it waits for the first
    d.advance(50)
    assert d.add(50) is None and d.add(10) is None
    assert d.add(51) is not None


def test_time_going_back_wakes_every_waiter():
    d = Deadlines()
    d.advance(1_000)
    late = d.add(5_000)
    later = d.add(9_000)
    assert d.advance(400) == 2           # a simulator reset: the waiters must see it
    assert late.is_set() and later.is_set() and len(d) == 0
    assert d.add(500) is not None        # and the clock goes on from the new time
    assert d.advance(500) == 1


def test_wake_all_for_shutdown():
    d = Deadlines()
    waiters = [d.add(t) for t in (10, 20, 30)]
    assert d.wake_all() == 3 and all(w.is_set() for w in waiters) and len(d) == 0


def test_a_waiting_thread_returns_when_its_deadline_is_reached():
    d = Deadlines()
    d.advance(0)
    woke = []

    def wait(deadline):
        event = d.add(deadline)
        event.wait(5.0)
        woke.append((deadline, event.is_set()))

    threads = [threading.Thread(target=wait, args=(t,)) for t in (10, 20)]
    for t in threads:
        t.start()
    deadline = time.monotonic() + 5.0
    while len(d) < 2 and time.monotonic() < deadline:
        time.sleep(0.001)
    d.advance(15)
    threads[0].join(5.0)
    assert woke == [(10, True)]
    d.advance(20)
    threads[1].join(5.0)
    assert woke == [(10, True), (20, True)]

"""omni_common.timing: the figures of recorded steps against hand-computed numbers."""
import threading
import time

import pytest

from omni_common.timing import Timings


def test_summary_numbers():
    seen = []
    t = Timings(window=2, on_record=seen.append)
    for wall, cpu in ((0.010, 0.004), (0.030, 0.010), (0.020, 0.010)):
        t.record("plan", wall, cpu)
    s = t.summary()["plan"]
    assert s["n"] == 3
    assert s["last_ms"] == pytest.approx(20.0)
    assert s["mean_ms"] == pytest.approx(20.0)
    assert s["max_ms"] == pytest.approx(30.0)
    assert s["recent_ms"] == pytest.approx(25.0)      # the last 2: 30 and 20 ms
    assert s["cpu_mean_ms"] == pytest.approx(8.0)
    assert len(seen) == 3 and seen[-1] == t.summary()
    assert seen[0]["plan"]["n"] == 1


def test_measure_wall_and_thread_cpu():
    t = Timings()
    with t.measure("sleep"):
        time.sleep(0.05)
    with pytest.raises(KeyError), t.measure("failed"):
        raise KeyError("still timed")
    s = t.summary()
    assert 50.0 <= s["sleep"]["last_ms"] < 500.0
    assert s["sleep"]["cpu_mean_ms"] < 0.5 * s["sleep"]["last_ms"]  # sleeping uses no CPU
    assert s["failed"]["n"] == 1


def test_threads_share_one():
    t = Timings()

    def work():
        for _ in range(200):
            t.record("step", 0.001, 0.001)
    threads = [threading.Thread(target=work) for _ in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert t.summary()["step"]["n"] == 800
    assert t.summary()["step"]["mean_ms"] == pytest.approx(1.0)

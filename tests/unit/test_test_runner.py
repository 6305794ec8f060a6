"""scripts/test_runner.py: which job starts next, how a job is judged, what `what` collects."""
import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def runner():
    spec = importlib.util.spec_from_file_location("test_runner", ROOT / "scripts/test_runner.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def job(runner, name, expected_s, cores, kind="rostest"):
    return runner.Job(name=name, argv=[], kind=kind, expected_s=expected_s, cores=cores)


def test_pick_takes_the_longest_job_that_fits(runner):
    limit = 2.0 * runner.OVERSUBSCRIPTION
    heavy = job(runner, "heavy", 200, 0.6 * limit)
    light = job(runner, "light", 20, 0.2 * limit)
    other_heavy = job(runner, "other", 100, 0.5 * limit)
    pending = [heavy, other_heavy, light]
    assert runner.pick(pending, [], 2.0) is heavy
    # beside the heavy suite only the light one fits on 2 cores
    assert runner.pick([other_heavy, light], [heavy], 2.0) is light
    assert runner.pick([other_heavy], [heavy, light], 2.0) is None
    assert runner.pick([light], [heavy, light], 2.0) is light  # 1.0 of the limit exactly


def test_at_most_one_job_more_than_the_cores(runner):
    tiny = [job(runner, f"t{i}", 10, 0.01) for i in range(5)]
    assert runner.pick(tiny[3:], tiny[:2], 2.0) is tiny[3]
    assert runner.pick(tiny[3:], tiny[:3], 2.0) is None
    assert runner.pick(tiny[3:], tiny[:3], 4.0) is tiny[3]


def test_pick_starts_a_job_larger_than_the_machine_when_idle(runner):
    big = job(runner, "big", 10, 3.0)
    assert runner.pick([big], [], 2.0) is big
    assert runner.pick([big], [job(runner, "x", 5, 0.1)], 2.0) is None


def test_one_core_runs_one_job_at_a_time(runner):
    a, b = job(runner, "a", 10, 0.1), job(runner, "b", 5, 0.1)
    assert runner.pick([b], [], 1.0) is b
    assert runner.pick([b], [a], 1.0) is None
    assert runner.pick([b], [a], 2.0) is b


@pytest.mark.parametrize("kind, rc, text, passed", [
    ("rostest", 0, " * RESULT: SUCCESS\n", True),
    ("rostest", 0, " * RESULT: FAIL\n", False),     # rostest's summary decides too
    ("rostest", 1, " * RESULT: SUCCESS\n", False),
    ("pytest", 0, "3 passed", True),
    ("pytest", 5, "no tests ran", False),           # nothing collected is a failure
    ("pytest", 1, "1 failed", False),
    ("ruff", 0, "", True),
])
def test_judge(runner, kind, rc, text, passed):
    j = job(runner, "x", 1, 1, kind)
    j.rc = rc
    assert runner.judge(j, text) is passed


def test_collect(runner, monkeypatch):
    monkeypatch.chdir(ROOT)
    names = [j.name for j in runner.collect("all", [])]
    assert names[:2] == ["ruff", "unit tests"]
    assert "tests/system/test_shutdown.py" in names
    suites = sorted(str(p.relative_to(ROOT)) for p in ROOT.glob("tests/integration/*.test"))
    assert [n for n in names if n.endswith(".test")] == suites
    only = runner.collect("integration", ["tests/integration/map_io.test"])
    assert [j.argv for j in only] == [["rostest", "tests/integration/map_io.test"]]
    # every suite named in the cost table exists (a renamed suite must not keep a stale entry)
    for key in runner.COSTS:
        if key.endswith(".test"):
            assert (ROOT / "tests/integration" / key).is_file(), key
        elif key.startswith("system/"):
            assert (ROOT / "tests" / key).is_file(), key

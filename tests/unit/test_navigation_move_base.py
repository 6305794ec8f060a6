"""move_base's state machine with a fake planner, controller and recoveries."""
import math

import numpy as np
import pytest

from omni_navigation.move_base import (
    ClearCostmapRecovery,
    MoveBaseCore,
    MoveBaseParams,
    Outcome,
    Recovery,
    RotateRecovery,
    RotateRecoveryParams,
    State,
)
from omni_navigation.planner import PlanResult


class FakePlanner:
    def __init__(self, ok=True, reason=""):
        self.ok, self.reason, self.calls = ok, reason, []

    def __call__(self, pose, goal):
        self.calls.append(tuple(goal))
        if self.ok:
            return PlanResult(True, np.array([[0, 0, 0], list(goal)], dtype=float), 1.0)
        return PlanResult(False, np.zeros((0, 3)), reason=self.reason)


class FakeController:
    def __init__(self, ok=True, reach_after=None):
        self.ok, self.reach_after, self.calls, self.plans = ok, reach_after, 0, []

    def set_plan(self, plan):
        self.plans.append(plan)

    def compute(self):
        self.calls += 1
        return (self.ok, (0.2, 0.0, 0.0), "" if self.ok else "all trajectories collide")

    def goal_reached(self):
        return self.reach_after is not None and self.calls >= self.reach_after


class FakeRecovery(Recovery):
    def __init__(self, name, log, ticks=1, on_done=None):
        self.name, self.log, self.ticks, self.on_done = name, log, ticks, on_done

    def start(self, now, pose):
        self.left = self.ticks
        self.log.append((self.name, round(now, 2)))

    def step(self, now, pose):
        self.left -= 1
        if self.left <= 0 and self.on_done:
            self.on_done()
        return (0.0, 0.0, 0.5), self.left <= 0


def run(core, dt=0.1, t_end=200.0, pose=(0.0, 0.0, 0.0), moving=False):
    out = []
    for i in range(int(round(t_end / dt))):
        t = round(i * dt, 9)
        p = (pose[0] + (0.1 * t if moving else 0.0), pose[1], pose[2])
        r = core.step(t, p)
        out.append((t, core.state, r))
        if r.outcome is not Outcome.ACTIVE:
            return t, r, out
    return t_end, None, out


def recoveries(log, **kw):
    return [FakeRecovery(n, log, **kw) for n in ("conservative_reset", "rotate_recovery",
                                                   "aggressive_reset", "rotate_recovery2")]


def test_success_path():
    ctrl = FakeController(reach_after=5)
    core = MoveBaseCore(MoveBaseParams(controller_frequency=10), FakePlanner(), ctrl, [])
    assert core.set_goal((1.0, 2.0, 0.5), 0.0, (0, 0, 0)) is None
    t, r, out = run(core)
    assert r.outcome is Outcome.SUCCEEDED and r.twist == (0.0, 0.0, 0.0)
    assert out[0][2].new_plan is not None and len(ctrl.plans) == 1
    assert [s for _, s, _ in out[:2]] == [State.CONTROLLING, State.CONTROLLING]
    assert [res.twist for _, _, res in out[:5]] == [(0.2, 0.0, 0.0)] * 5


def test_planning_failure_runs_all_recoveries_then_aborts_with_reason():
    log = []
    core = MoveBaseCore(MoveBaseParams(planner_patience=5.0), FakePlanner(
        False, "no path (goal unreachable)"), FakeController(), recoveries(log))
    core.set_goal((5.0, 5.0, 0.0), 0.0, (0, 0, 0))
    t, r, _ = run(core)
    assert r.outcome is Outcome.ABORTED
    assert r.text.startswith("no path (goal unreachable)") and "4 recovery" in r.text
    assert [n for n, _ in log] == ["conservative_reset", "rotate_recovery", "aggressive_reset",
                                   "rotate_recovery2"]
    # each recovery comes after a fresh planner_patience of 5 s
    starts = [s for _, s in log]
    assert starts[0] == pytest.approx(5.1, abs=0.11)
    assert np.diff(starts) == pytest.approx([5.2] * 3, abs=0.21)
    assert t == pytest.approx(starts[-1] + 5.2, abs=0.3)


def test_max_planning_retries_limits_attempts():
    core = MoveBaseCore(MoveBaseParams(planner_patience=100.0, max_planning_retries=3,
                                       recovery_behavior_enabled=False),
                        FakePlanner(False, "goal in an obstacle"), FakeController(), [])
    core.set_goal((5.0, 5.0, 0.0), 0.0, (0, 0, 0))
    t, r, _ = run(core)
    assert r.outcome is Outcome.ABORTED and r.text.startswith("goal in an obstacle")
    assert t == pytest.approx(0.3)  # the 4th failure (t = 0.3 s) exceeds 3 retries


def test_controller_failure_after_patience():
    log = []
    planner = FakePlanner()
    core = MoveBaseCore(MoveBaseParams(controller_patience=2.0), planner,
                        FakeController(ok=False), recoveries(log))
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    t, r, out = run(core)
    assert r.outcome is Outcome.ABORTED and r.text.startswith("controller failure")
    assert "all trajectories collide" in r.text
    assert len(log) == 4 and log[0][1] == pytest.approx(2.0, abs=0.25)
    assert all(res.twist == (0.0, 0.0, 0.0) for _, s, res in out if s is not State.CLEARING)
    assert len(planner.calls) > 10  # a failed command sends the machine back to planning


def test_recovery_that_helps_resets_the_sequence():
    log = []
    ctrl = FakeController(ok=False, reach_after=None)

    def fix():
        ctrl.ok, ctrl.reach_after = True, ctrl.calls + 3

    recs = [FakeRecovery("conservative_reset", log, on_done=fix)] + recoveries(log)[1:]
    core = MoveBaseCore(MoveBaseParams(controller_patience=1.0), FakePlanner(), ctrl, recs)
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    t, r, _ = run(core)
    assert r.outcome is Outcome.SUCCEEDED and [n for n, _ in log] == ["conservative_reset"]


def test_oscillation_timeout_triggers_recovery():
    log = []
    core = MoveBaseCore(MoveBaseParams(oscillation_timeout=3.0, oscillation_distance=0.2),
                        FakePlanner(), FakeController(), recoveries(log))
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    t, r, _ = run(core)  # the robot never moves
    assert r.outcome is Outcome.ABORTED and r.text.startswith("oscillation")
    assert log[0][1] == pytest.approx(3.1, abs=0.11)
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    log.clear()
    t, r, _ = run(core, t_end=20.0, moving=True)  # moving 0.1 m/s: progress resets the timer
    assert r is None and log == []


def test_goal_refused_immediately():
    core = MoveBaseCore(MoveBaseParams(), FakePlanner(), FakeController(), [],
                        check_goal=lambda g: "goal off the map: (50.0, 0.0)" if g[0] > 10 else "")
    r = core.set_goal((50.0, 0.0, 0.0), 0.0, (0, 0, 0))
    assert r.outcome is Outcome.ABORTED and r.text.startswith("goal off the map")


def test_replanning_at_planner_frequency():
    planner = FakePlanner()
    core = MoveBaseCore(MoveBaseParams(controller_frequency=10, planner_frequency=2.0), planner,
                        FakeController(reach_after=40), [])
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    t, r, _ = run(core)
    assert r.outcome is Outcome.SUCCEEDED
    assert len(planner.calls) == pytest.approx(t * 2.0 + 1, abs=1)
    once = FakePlanner()
    core = MoveBaseCore(MoveBaseParams(planner_frequency=0.0), once,
                        FakeController(reach_after=40), [])
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    run(core)
    assert len(once.calls) == 1


def test_rotate_recovery_turns_a_full_circle():
    rot = RotateRecovery("rotate", RotateRecoveryParams(), lambda yaw: False)
    yaw, t, dt = 0.3, 0.0, 0.05
    rot.start(t, (0, 0, yaw))
    total = 0.0
    while True:
        twist, done = rot.step(t, (0, 0, yaw))
        if done:
            break
        assert 0.4 <= twist[2] <= 1.0
        yaw = (yaw + twist[2] * dt + math.pi) % (2 * math.pi) - math.pi
        total += twist[2] * dt
        t += dt
    assert total == pytest.approx(2 * math.pi, abs=0.11)
    blocked = RotateRecovery("rotate", RotateRecoveryParams(), lambda yaw: yaw > 1.0)
    blocked.start(0.0, (0, 0, 0.0))
    assert blocked.step(0.0, (0, 0, 0.0))[1] is False
    assert blocked.step(0.1, (0, 0, 0.7))[1] is True


def test_clear_costmap_recovery_calls_clear():
    calls = []
    rec = ClearCostmapRecovery("conservative_reset", 3.0, lambda d, pose: calls.append((d, pose)))
    rec.start(0.0, (1.0, 2.0, 0.0))
    assert rec.step(0.0, (1.0, 2.0, 0.0)) == ((0.0, 0.0, 0.0), True)
    assert calls == [(3.0, (1.0, 2.0, 0.0))]


def test_bad_move_base_params():
    with pytest.raises(ValueError, match="controller_frequency"):
        MoveBaseParams(controller_frequency=0).validate()
    with pytest.raises(ValueError, match="base_local_planner"):
        MoveBaseParams(base_local_planner="base_local_planner/TrajectoryPlannerROS").validate()

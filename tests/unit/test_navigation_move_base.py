"""move_base's state machine with a fake planner, controller and recoveries."""
import math
import threading
import time

import numpy as np
import pytest

from omni_navigation.move_base import (
    BackgroundPlanner,
    ClearCostmapRecovery,
    ClearCostmapRecoveryParams,
    MoveBaseCore,
    MoveBaseParams,
    Outcome,
    Recovery,
    RotateRecovery,
    RotateRecoveryParams,
    State,
    make_recoveries,
    recovery_specs,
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
    rot = RotateRecovery("rotate", RotateRecoveryParams(), lambda yaws: False)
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
    # as rotate_recovery: the rest of the turn is checked; a collision anywhere ahead ends it
    seen = []

    def collides(yaws):
        seen.append(np.asarray(yaws))
        return bool(np.any((yaws > 5.0) & (yaws < 5.1)))

    blocked = RotateRecovery("rotate", RotateRecoveryParams(sim_granularity=0.02), collides)
    blocked.start(0.0, (0, 0, 0.0))
    assert blocked.step(0.0, (0, 0, 0.0)) == ((0.0, 0.0, 0.0), True) and blocked.blocked
    assert seen[0][0] == 0.0 and np.diff(seen[0]).max() == pytest.approx(0.02)
    assert seen[0][-1] == pytest.approx(2 * math.pi, abs=0.021)


def test_clear_costmap_recovery_calls_clear():
    calls = []
    params = ClearCostmapRecoveryParams(reset_distance=2.5, layer_names=("obstacle_layer",))
    rec = ClearCostmapRecovery("conservative_reset", params,
                               lambda name, p: calls.append((name, p)))
    rec.start(0.0, (1.0, 2.0, 0.0))
    assert rec.step(0.0, (1.0, 2.0, 0.0)) == ((0.0, 0.0, 0.0), True)
    assert calls == [("conservative_reset", params)]


def test_default_recovery_list_is_ross():
    """No recovery_behaviors: move_base's four, the rotations only when clearing rotation is
    allowed; the resets' distances forced to conservative_reset_dist and 4 x the
    circumscribed radius; rotate_recovery's limits from ~TrajectoryPlannerROS/ (whatever the
    local planner), defaults 1.0 / 0.4 rad/s, 3.2 rad/s^2."""
    mb = MoveBaseParams(conservative_reset_dist=2.0)
    private = {"conservative_reset": {"reset_distance": 9.0}, "DWAPlannerROS": {
        "max_vel_theta": 3.0}}
    specs = recovery_specs(private, mb, 0.2)
    assert [(s.name, s.type) for s in specs] == [
        ("conservative_reset", "clear_costmap_recovery/ClearCostmapRecovery"),
        ("rotate_recovery", "rotate_recovery/RotateRecovery"),
        ("aggressive_reset", "clear_costmap_recovery/ClearCostmapRecovery"),
        ("rotate_recovery", "rotate_recovery/RotateRecovery")]
    assert specs[0].params.reset_distance == 2.0 and specs[2].params.reset_distance == 0.8
    assert specs[0].params.layer_names == ("obstacles",)
    rot = specs[1].params
    assert (rot.max_rotational_vel, rot.min_rotational_vel, rot.acc_lim_th, rot.tolerance,
            rot.sim_granularity, rot.frequency) == (1.0, 0.4, 3.2, 0.1, 0.017, 20.0)
    no_turn = recovery_specs({}, MoveBaseParams(clearing_rotation_allowed=False), 0.2)
    assert [s.name for s in no_turn] == ["conservative_reset", "aggressive_reset"]
    recs = make_recoveries(specs, lambda n, p: None, lambda y: False)
    assert recs[1] is recs[3]  # one rotate_recovery object, run twice (as move_base)


def test_custom_recovery_list_reads_each_namespace():
    private = {
        "recovery_behaviors": [{"name": "spin", "type": "rotate_recovery/RotateRecovery"},
                               {"name": "wipe", "type": "ClearCostmapRecovery"}],
        "spin": {"sim_granularity": 0.05, "frequency": 10.0},
        "wipe": {"reset_distance": 1.5, "layer_names": ["obstacle_layer"],
                 "affected_maps": "local", "invert_area_to_clear": True},
        "TrajectoryPlannerROS": {"max_vel_theta": 0.8, "min_in_place_rotational_vel": 0.3,
                                 "acc_lim_th": 2.0, "yaw_goal_tolerance": 0.2},
        "conservative_reset_dist": 7.0}
    warnings = []
    specs = recovery_specs(private, MoveBaseParams(), 0.2, warn=warnings.append)
    assert [(s.name, s.type) for s in specs] == [
        ("spin", "rotate_recovery/RotateRecovery"),
        ("wipe", "clear_costmap_recovery/ClearCostmapRecovery")]
    spin, wipe = specs[0].params, specs[1].params
    assert (spin.max_rotational_vel, spin.min_rotational_vel, spin.acc_lim_th, spin.tolerance,
            spin.sim_granularity, spin.frequency) == (0.8, 0.3, 2.0, 0.2, 0.05, 10.0)
    assert (wipe.reset_distance, wipe.layer_names, wipe.affected_maps,
            wipe.invert_area_to_clear) == (1.5, ("obstacle_layer",), "local", True)
    assert len(warnings) == 1 and "ClearCostmapRecovery" in warnings[0] and \
        "clear_costmap_recovery/ClearCostmapRecovery" in warnings[0]


@pytest.mark.parametrize("value, message", [
    ([{"name": "x", "type": "my_recovery/Dance"}],
     "unknown recovery behaviour plugin 'my_recovery/Dance' \\(known: "
     "clear_costmap_recovery/ClearCostmapRecovery, rotate_recovery/RotateRecovery\\)"),
    ([{"name": "x"}], "needs a name and a type"),
    ("rotate_recovery", "must be a list"),
    ([{"name": "a", "type": "rotate_recovery/RotateRecovery"},
      {"name": "a", "type": "rotate_recovery/RotateRecovery"}], "'a' is used twice"),
])
def test_bad_recovery_list_is_a_clear_error(value, message):
    with pytest.raises(ValueError, match=message):
        recovery_specs({"recovery_behaviors": value}, MoveBaseParams(), 0.2)
    with pytest.raises(ValueError, match="recovery behaviour wipe: parameter ~affected_maps"):
        recovery_specs({"recovery_behaviors": [
            {"name": "wipe", "type": "clear_costmap_recovery/ClearCostmapRecovery"}],
            "wipe": {"affected_maps": "all"}}, MoveBaseParams(), 0.2)


def test_bad_move_base_params():
    with pytest.raises(ValueError, match="controller_frequency"):
        MoveBaseParams(controller_frequency=0).validate()
    assert MoveBaseParams().base_local_planner == "base_local_planner/TrajectoryPlannerROS"
    with pytest.raises(ValueError, match="base_local_planner = 'teb_local_planner/TebLocal"
                       "PlannerROS' is out of range: accepted a local planner plugin: "
                       "base_local_planner/TrajectoryPlannerROS, dwa_local_planner/DWA"):
        MoveBaseParams(base_local_planner="teb_local_planner/TebLocalPlannerROS").validate()


def test_background_planner_keeps_the_cycle_going_while_it_plans():
    """With the planner in its thread, a cycle never waits for a plan: the robot is driven on
    its last plan while the next one is made, and a plan for a goal since replaced is dropped."""
    release = threading.Event()
    asked = []

    def slow(pose, goal):
        asked.append(goal)
        assert release.wait(5.0)
        return PlanResult(True, np.array([[0, 0, 0], list(goal)], dtype=float), 1.0)

    planner = BackgroundPlanner(slow, lambda reason: PlanResult(False, np.zeros((0, 3)),
                                                                reason=reason))
    controller = FakeController()
    core = MoveBaseCore(MoveBaseParams(planner_frequency=1.0), planner, controller, [])
    core.set_goal((1.0, 0.0, 0.0), 0.0, (0, 0, 0))
    for i in range(5):   # no plan yet: the robot waits, each cycle returns at once
        r = core.step(0.1 * i, (0, 0, 0))
        assert core.state is State.PLANNING and r.twist == (0.0, 0.0, 0.0)
    release.set()
    deadline = time.monotonic() + 5.0
    while core.state is State.PLANNING and time.monotonic() < deadline:
        r = core.step(0.6, (0, 0, 0))
        time.sleep(0.01)
    assert core.state is State.CONTROLLING and r.new_plan is not None
    release.clear()
    r = core.step(2.0, (0, 0, 0))      # a replan is due: started, the old plan driven on
    assert r.twist == (0.2, 0.0, 0.0) and r.new_plan is None
    core.set_goal((3.0, 0.0, 0.0), 2.1, (0, 0, 0))  # the goal changes under the running plan
    release.set()
    deadline = time.monotonic() + 5.0
    while core.state is State.PLANNING and time.monotonic() < deadline:
        core.step(2.2, (0, 0, 0))
        time.sleep(0.01)
    assert asked == [(1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (3.0, 0.0, 0.0)]
    assert controller.plans[-1][-1].tolist() == [3.0, 0.0, 0.0]
    planner.stop()


def test_background_planner_reports_an_exception_as_a_failed_plan():
    def broken(pose, goal):
        raise RuntimeError("costmap has no cells")

    planner = BackgroundPlanner(broken, lambda reason: PlanResult(False, np.zeros((0, 3)),
                                                                  reason=reason))
    res, deadline = None, time.monotonic() + 5.0
    while res is None and time.monotonic() < deadline:
        res = planner((0, 0, 0), (1, 0, 0))
        time.sleep(0.01)
    planner.stop()
    assert not res.ok and res.reason == "planner error: RuntimeError: costmap has no cells"

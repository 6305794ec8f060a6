"""move_base's control cycle as a state machine: PLANNING, CONTROLLING, CLEARING.

No ROS here: the node calls ``step(now, pose)`` at controller_frequency and publishes the twist.
The planner, the controller and the recoveries are injected:
- ``plan(pose, goal) -> PlanResult`` (ok, poses, reason), or None while a plan is being made
  elsewhere (:class:`BackgroundPlanner`, move_base's planner thread): asked again next cycle;
- ``controller`` with ``set_plan(poses)``, ``compute() -> (ok, twist, reason)`` and
  ``goal_reached() -> bool``;
- ``check_goal(goal) -> str``: an immediate reason to refuse a goal ("goal off the map: ...")
  or "" (a goal in an obstacle is not refused: planning fails, patience and recoveries run).
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from enum import Enum

import numpy as np

from .params import MoveBaseParams

ZERO = (0.0, 0.0, 0.0)


class State(Enum):
    PLANNING = "PLANNING"
    CONTROLLING = "CONTROLLING"
    CLEARING = "CLEARING"


class Trigger(Enum):
    PLANNING = "planning"
    CONTROLLING = "controlling"
    OSCILLATION = "oscillation"


class Outcome(Enum):
    ACTIVE = "ACTIVE"
    SUCCEEDED = "SUCCEEDED"
    ABORTED = "ABORTED"


@dataclass
class StepResult:
    twist: tuple  # (vx [m/s], vy [m/s], vth [rad/s]) to publish on /cmd_vel
    outcome: Outcome
    text: str = ""
    new_plan: np.ndarray | None = None  # a plan found in this step (to publish)
    notice: str = ""  # something the node should log (time went back)
    recovery_started: int | None = None  # index of the recovery behaviour begun in this step
    rate: float | None = None  # [Hz] the running recovery's command rate (None: the cycle's)


class MoveBaseCore:
    def __init__(self, params: MoveBaseParams, plan, controller, recoveries, check_goal=None):
        self.params = params.validate()
        self.plan_fn, self.controller = plan, controller
        self.recoveries = list(recoveries) if params.recovery_behavior_enabled else []
        self.check_goal = check_goal or (lambda goal: "")
        self.state = State.PLANNING
        self.goal = None
        self.plan = None
        self.last_plan_reason = ""
        self.last_controller_reason = ""

    # --- goals --------------------------------------------------------------------------
    def set_goal(self, goal, now: float, pose) -> StepResult | None:
        """Accept a goal (x, y, yaw); an ABORTED result if it is refused at once."""
        reason = self.check_goal(goal)
        if reason:
            self.goal = None
            return StepResult(ZERO, Outcome.ABORTED, reason)
        self.goal = tuple(float(v) for v in goal)
        self.state = State.PLANNING
        self.plan = None
        self.recovery_index = 0
        self.recovery = None
        self.trigger = None
        self.planning_retries = 0
        self.last_valid_plan = self.last_valid_control = now
        self.last_plan_time = -math.inf
        self.last_oscillation_reset = now
        self.oscillation_pose = np.asarray(pose[:2], dtype=float)
        self.last_step = now
        return None

    # --- the cycle ----------------------------------------------------------------------
    def step(self, now: float, pose) -> StepResult:
        if self.goal is None:
            return StepResult(ZERO, Outcome.ABORTED, "no goal")
        if now < self.last_step:  # time went back (simulator reset, restarted bag)
            back = self.last_step - now
            refused = self.set_goal(self.goal, now, pose)
            if refused is not None:
                return refused
            return StepResult(ZERO, Outcome.ACTIVE, notice=(
                f"time went back by {back:.1f} s: the goal is planned again from the robot's "
                f"pose, with fresh patience timers"))
        self.last_step = now
        self._check_oscillation_progress(now, pose)
        new_plan = self._plan_if_due(now, pose)
        if self.state is State.PLANNING:
            result = StepResult(ZERO, Outcome.ACTIVE)
        elif self.state is State.CONTROLLING:
            result = self._control(now, pose)
        else:
            result = self._clear(now, pose)
        result.new_plan = new_plan
        if self.recovery is not None:
            result.rate = self.recovery.rate
        if result.outcome is not Outcome.ACTIVE:
            self.goal = None
        return result

    def _check_oscillation_progress(self, now, pose):
        if np.hypot(*(np.asarray(pose[:2]) - self.oscillation_pose)) >= \
                self.params.oscillation_distance:
            self.last_oscillation_reset = now
            self.oscillation_pose = np.asarray(pose[:2], dtype=float)
            if self.trigger is Trigger.OSCILLATION:
                self.recovery_index = 0

    def _plan_if_due(self, now, pose):
        p = self.params
        if self.state is State.CLEARING:
            return None
        if self.state is State.CONTROLLING:
            if p.planner_frequency <= 0.0 or now - self.last_plan_time < 1.0 / p.planner_frequency:
                return None
        res = self.plan_fn(pose, self.goal)
        if res is None:  # still planning: the robot keeps its plan, asked again next cycle
            return None
        self.last_plan_time = now
        if res.ok and len(res.poses):
            self.plan = res.poses
            self.last_valid_plan = now
            self.planning_retries = 0
            self.controller.set_plan(res.poses)
            if self.state is State.PLANNING:
                self.state = State.CONTROLLING
            return res.poses
        self.last_plan_reason = res.reason
        if self.state is State.PLANNING:
            self.planning_retries += 1
            out_of_retries = 0 <= p.max_planning_retries < self.planning_retries
            if now > self.last_valid_plan + p.planner_patience or out_of_retries:
                self._start_clearing(Trigger.PLANNING, now, pose)
        return None

    def _control(self, now, pose) -> StepResult:
        p = self.params
        if self.controller.goal_reached():
            return StepResult(ZERO, Outcome.SUCCEEDED, "Goal reached.")
        if p.oscillation_timeout > 0.0 and now > self.last_oscillation_reset + \
                p.oscillation_timeout:
            self._start_clearing(Trigger.OSCILLATION, now, pose)
            return StepResult(ZERO, Outcome.ACTIVE)
        ok, twist, reason = self.controller.compute()
        if ok:
            self.last_valid_control = now
            if self.trigger is Trigger.CONTROLLING:
                self.recovery_index = 0
            return StepResult(tuple(twist), Outcome.ACTIVE)
        self.last_controller_reason = reason
        if now > self.last_valid_control + p.controller_patience:
            self._start_clearing(Trigger.CONTROLLING, now, pose)
        else:
            self.state = State.PLANNING  # try a fresh plan
        return StepResult(ZERO, Outcome.ACTIVE)

    def _start_clearing(self, trigger: Trigger, now, pose):
        self.state = State.CLEARING
        self.trigger = trigger
        self.recovery = None

    def _clear(self, now, pose) -> StepResult:
        if self.recovery is None:
            if self.recovery_index >= len(self.recoveries):
                return StepResult(ZERO, Outcome.ABORTED, self._abort_text())
            self.recovery = self.recoveries[self.recovery_index]
            self.recovery.start(now, pose)
            started = self.recovery_index
        else:
            started = None
        twist, done = self.recovery.step(now, pose)
        if not done:
            return StepResult(tuple(twist), Outcome.ACTIVE, recovery_started=started)
        self.recovery = None
        self.recovery_index += 1
        self.state = State.PLANNING
        self.last_oscillation_reset = now
        self.last_valid_plan = now  # a fresh planner_patience after each recovery
        self.planning_retries = 0
        return StepResult(ZERO, Outcome.ACTIVE, recovery_started=started)

    def _abort_text(self) -> str:
        done = f"after {len(self.recoveries)} recovery behaviours"
        if self.trigger is Trigger.PLANNING:
            reason = self.last_plan_reason or "no path (goal unreachable)"
            return f"{reason}: failed to find a valid plan {done}"
        if self.trigger is Trigger.CONTROLLING:
            why = f" ({self.last_controller_reason})" if self.last_controller_reason else ""
            return f"controller failure{why}: no valid velocity command {done}"
        return f"oscillation: the robot kept oscillating {done}"


class BackgroundPlanner:
    """``plan(pose, goal)`` for the core made in a thread of its own, as move_base's planner
    thread: the control cycle keeps its rate while a plan is searched.

    A call starts a plan from ``pose`` to ``goal`` and returns None; calls while it runs return
    None; the first call after it is done returns its result, or, when the goal has changed in
    between, drops it and starts a plan to the new goal. An exception in ``plan`` becomes a
    failed plan with its text as the reason.
    """

    def __init__(self, plan, failed):
        self.plan_fn = plan
        self.failed = failed  # reason -> a failed plan result
        self.cv = threading.Condition()
        self.job = None       # (pose, goal) waiting for the thread
        self.busy = False
        self.result = None    # (goal, result) of the last plan made
        self.stopped = False
        self.thread = threading.Thread(target=self._run, name="planner", daemon=True)
        self.thread.start()

    def __call__(self, pose, goal):
        goal = tuple(goal)
        with self.cv:
            if self.result is not None:
                done_for, res = self.result
                self.result = None
                if done_for == goal:
                    return res
            if not self.busy and self.job is None:
                self.job = (tuple(pose), goal)
                self.cv.notify()
            return None

    def stop(self):
        with self.cv:
            self.stopped = True
            self.cv.notify()
        self.thread.join(timeout=5.0)

    def _run(self):
        while True:
            with self.cv:
                while self.job is None and not self.stopped:
                    self.cv.wait()
                if self.stopped:
                    return
                (pose, goal), self.job = self.job, None
                self.busy = True
            try:
                res = self.plan_fn(pose, goal)
            except Exception as err:  # noqa: BLE001 - reported as the plan's failure
                res = self.failed(f"planner error: {type(err).__name__}: {err}")
            with self.cv:
                self.result = (goal, res)
                self.busy = False

"""DWA's approach to the goal with ROS's default parameters (forward_point_distance 0.325 m).

dwa_local_planner aims the goal-front critic's forward point at the goal moved
forward_point_distance further along the direction from the robot to it, and drops the path
alignment within forward_point_distance x sqrt(cheat_factor) of the goal; aiming the forward
point at the goal itself (as this stack once did) makes the two goal critics disagree in the
last 0.3 m, and the robot stops short there and spins. Checked here on the critics' numbers and
by driving the planner's commands in a kinematic loop on an empty costmap.
"""
import math

import numpy as np
import pytest

from omni_common.se2 import wrap_angle
from omni_navigation.costmap import LETHAL_OBSTACLE, Costmap2D
from omni_navigation.dwa import DWAParams, DWAPlanner
from omni_navigation.local_planner.critics import (
    CRITICS,
    PathDistanceCritic,
    ScoringContext,
)
from omni_navigation.local_planner.critics.distance import goal_front
from omni_navigation.local_planner.trajectories import Trajectories, rollout

SQUARE = np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]])
FPD = DWAParams().forward_point_distance


def line_plan(start, goal, step=0.05):
    n = max(2, int(math.hypot(goal[0] - start[0], goal[1] - start[1]) / step) + 1)
    return np.stack([np.linspace(start[0], goal[0], n), np.linspace(start[1], goal[1], n),
                     np.full(n, goal[2])], axis=1)


def context(cm, plan, robot):
    return ScoringContext(cm, SQUARE, 0, np.asarray(robot, dtype=float), plan, plan[-1, :2],
                          plan[-1], FPD)


def ending_at(*poses):
    poses = np.asarray(poses, dtype=float)[:, None, :]
    return Trajectories(np.zeros((len(poses), 3)), poses, poses)


def test_goal_front_target_is_beyond_the_goal_along_the_approach():
    cm = Costmap2D(60, 60, 0.05, -1.5, -1.5)
    robot, goal = np.array([-0.9, -0.6, 0.0]), np.array([0.3, 0.3, 2.0])
    ctx = context(cm, line_plan(robot, goal), robot)
    u = (goal[:2] - robot[:2]) / np.hypot(*(goal[:2] - robot[:2]))
    np.testing.assert_allclose(goal_front(ctx, FPD), goal[:2] + FPD * u, atol=1e-12)
    # moved off the costmap: the last point on it of the plan's final leg
    near_edge = np.array([1.3, 0.0, 0.0])
    ctx = context(cm, line_plan((0.0, 0.0), near_edge), (0.0, 0.0, 0.0))
    front = goal_front(ctx, FPD)
    assert cm.world_to_map(front[0], front[1])[2]
    assert front[1] == pytest.approx(0.0) and 1.5 - cm.resolution <= front[0] < 1.5


def test_both_goal_critics_agree_at_the_goal():
    """At the goal, heading the way it came, the robot scores 0 on GoalDist and GoalAlign;
    a pose forward_point_distance short of it, nose on the goal, no longer scores 0."""
    cm = Costmap2D(60, 60, 0.05, -1.5, -1.5)
    robot, goal = (-1.0, 0.0, 0.0), (0.5, 0.0, 1.0)
    ctx = context(cm, line_plan(robot, goal), robot)
    dist = CRITICS["GoalDist"](DWAParams())
    align = CRITICS["GoalAlign"](DWAParams())
    for critic in (dist, align):
        critic.prepare(ctx)
    t = ending_at((0.5, 0.0, 0.0), (0.5 - FPD, 0.0, 0.0))
    alive = np.ones(2, dtype=bool)
    assert dist.score(t, alive)[0] == 0.0 and align.score(t, alive)[0] == 0.0
    # short of the goal: its nose is 0.325 m short of the goal-front target, 6 or 7 cells
    assert align.score(t, alive)[1] == pytest.approx(FPD / cm.resolution, abs=1.0)
    assert dist.score(t, alive)[1] == pytest.approx(FPD / cm.resolution, abs=1.0)


def test_path_alignment_is_off_within_forward_point_distance_times_cheat_factor():
    cm = Costmap2D(60, 60, 0.05, -1.5, -1.5)
    plan = line_plan((0.0, 0.0), (0.5, 0.0, 0.0))
    ctx = context(cm, plan, (0.0, 0.0, 0.0))  # 0.5 m from the goal
    for cheat, on in ((1.0, True), (2.3, True), (2.4, False), (3.0, False)):
        p = DWAParams(forward_point_distance=0.325, cheat_factor=cheat)
        align = CRITICS["PathAlign"](p)
        # on while 0.5^2 > 0.325^2 x cheat_factor (2.37 at the edge)
        assert (align.weight(ctx) > 0.0) == on, cheat
        assert align.weight(ctx) in (0.0, pytest.approx(p.path_distance_bias * 0.05))


def test_forward_critics_price_unreachable_noses_as_mapgrid_and_reject_off_map():
    """A nose beyond a wall: MapGrid's unreachable cost (cells + 1); on the wall: its obstacle
    cost (cells); off the costmap: rejected. The plain path critic rejects the first two."""
    cm = Costmap2D(20, 20, 0.1, 0.0, 0.0)
    cm.data[:, 12] = LETHAL_OBSTACLE  # a wall at x 1.2..1.3 across the map
    plan = line_plan((0.2, 1.0), (1.0, 1.0, 0.0))
    ctx = context(cm, plan, (0.2, 1.0, 0.0))
    fwd, plain = PathDistanceCritic(1.0, forward=0.3), PathDistanceCritic(1.0)
    fwd.prepare(ctx)
    plain.prepare(ctx)
    # noses at x = 1.55 (beyond the wall), 1.25 (on it), 2.05 (off the map); ends 0.3 behind
    t = ending_at((1.25, 1.05, 0.0), (0.95, 1.05, 0.0), (1.75, 1.05, 0.0))
    alive = np.ones(3, dtype=bool)
    assert fwd.score(t, alive).tolist() == [cm.data.size + 1, cm.data.size, -1.0]
    noses = ending_at((1.55, 1.05, 0.0), (1.25, 1.05, 0.0), (2.05, 1.05, 0.0))
    assert plain.score(noses, alive).tolist() == [-1.0, -1.0, -1.0]


def rolling_window(pose, size=4.0, resolution=0.05) -> Costmap2D:
    """An empty local costmap centred on the robot, its origin on the cell grid (rolling)."""
    n = int(round(size / resolution))
    ox = math.floor(pose[0] / resolution) * resolution - size / 2.0
    oy = math.floor(pose[1] / resolution) * resolution - size / 2.0
    return Costmap2D(n, n, resolution, ox, oy)


def drive(params: DWAParams, goal, t_max: float):
    """The planner's commands followed exactly from (0, 0, 0), at rest, each for one control
    period: (reached, time [s], poses (n, 3), commands (n, 3))."""
    dwa = DWAPlanner(params)
    dwa.set_plan(line_plan((0.0, 0.0), goal))
    pose, vel = np.zeros(3), np.zeros(3)
    dt = params.sim_period
    poses, cmds = [pose], []
    for k in range(int(round(t_max / dt))):
        if dwa.goal_reached(pose, vel):
            return True, k * dt, np.array(poses), np.array(cmds)
        res = dwa.compute_velocity(rolling_window(pose), SQUARE, 0, pose, vel)
        assert res.ok, res.reason
        vel = res.twist
        pose = rollout(pose, vel[None], dt, 1)[0, 0]
        poses.append(pose)
        cmds.append(vel)
    return False, t_max, np.array(poses), np.array(cmds)


DIFF_DRIVE = dict(max_vel_y=0.0, min_vel_y=0.0)


@pytest.mark.parametrize("robot, goal", [
    (DIFF_DRIVE, (1.5, 1.2, math.pi)),
    (DIFF_DRIVE, (2.0, 0.0, math.pi / 2)),
    ({}, (1.5, 1.2, math.pi)),
    ({}, (-1.8, 0.5, 0.0)),
], ids=["diff-ahead-left", "diff-ahead-turn", "default-ahead-left", "default-behind"])
def test_default_parameters_reach_the_goal_without_oscillating(robot, goal):
    """ROS's DWAPlannerROS defaults, ~2 m to go: reached within both tolerances, in about the
    time of the drive and the turns, along a path barely longer than the straight line, turning
    barely more than the least turn (face the goal, then its yaw), never reversing."""
    p = DWAParams(**robot)
    reached, t, poses, cmds = drive(p, goal, t_max=20.0)
    end = poses[-1]
    dist = math.hypot(goal[0], goal[1])
    assert reached, f"not reached in {t} s: {math.hypot(end[0] - goal[0], end[1] - goal[1]):.3f}" \
                    f" m short, yaw {end[2]:.2f}"
    assert math.hypot(end[0] - goal[0], end[1] - goal[1]) <= p.xy_goal_tolerance
    assert abs(wrap_angle(end[2] - goal[2])) <= p.yaw_goal_tolerance
    bearing = math.atan2(goal[1], goal[0])
    least_turn = abs(wrap_angle(bearing)) + abs(wrap_angle(goal[2] - bearing))
    assert t < dist / p.max_vel_x + least_turn / (0.5 * p.max_vel_theta) + 4.0
    path = np.sum(np.hypot(*np.diff(poses[:, :2], axis=0).T))
    assert path < 1.25 * dist
    turned = np.sum(np.abs(wrap_angle(np.diff(poses[:, 2]))))
    assert turned < least_turn + 1.0
    assert np.all(cmds[:, 0] >= 0.0)  # min_vel_x 0: never backwards

"""TrajectoryPlannerROS: its velocity sets against the parameters, the choice rules, the
accelerating roll-out, and the critics it shares with DWA scoring alike."""
import math

import numpy as np
import pytest

from omni_navigation.costmap import LETHAL_OBSTACLE, Costmap2D, build_costmap
from omni_navigation.dwa import DWAParams, DWAPlanner
from omni_navigation.local_planner.critics import HeadingCritic, ScoringContext
from omni_navigation.local_planner.trajectories import (
    Trajectories,
    ramp_velocities,
    rollout_accelerating,
    simulate,
)
from omni_navigation.trajectory_planner import (
    TrajectoryPlanner,
    TrajectoryPlannerParams,
    trajectory_planner_params,
)
from omni_navigation.trajectory_planner.sampling import Samples, sample

REPORT = dict(max_vel_x=0.18, min_vel_x=0.08, max_vel_theta=1.0, min_vel_theta=-1.0,
              min_in_place_vel_theta=1.0, acc_lim_x=1.0, acc_lim_y=0.0, acc_lim_theta=0.6,
              holonomic_robot=False, sim_time=0.8, vx_samples=18, vtheta_samples=20,
              sim_granularity=0.05, controller_frequency=10.0)


def rows(s: Samples, group):
    return s.twists[s.rows(group)]


def test_trajectory_rollout_samples_the_reachable_range():
    """dwa false: vx over [min_vel_x, min(max_vel_x, v + acc_x sim_time)], vtheta over
    v_theta -+ acc_theta sim_time; each vx with vtheta 0 and vtheta_samples - 1 turning rates;
    vtheta_samples in-place turns no slower than min_in_place_vel_theta; then escape_vel."""
    p = TrajectoryPlannerParams(**REPORT)
    s = sample(p, (0.0, 0.0, 0.0), goal_dist=10.0, escaping=False)
    fwd = rows(s, "forward")
    np.testing.assert_allclose(np.unique(fwd[:, 0]), np.linspace(0.08, 0.18, 18))
    dvth = 2 * 0.48 / 19  # acc_lim_theta 0.6 x sim_time 0.8 either way, 20 samples
    want_th = np.concatenate([[0.0], -0.48 + dvth * np.arange(19)])
    for vx in np.unique(fwd[:, 0]):
        np.testing.assert_allclose(fwd[fwd[:, 0] == vx, 2], want_th)
    assert len(fwd) == 18 * 20 and np.all(fwd[:, 1] == 0.0)
    rot = rows(s, "rotate")
    np.testing.assert_allclose(rot[:, 2], np.where(-0.48 + dvth * np.arange(20) > 0, 1.0, -1.0))
    assert s.dvtheta == pytest.approx(dvth)
    assert rows(s, "strafe").size == 0  # holonomic_robot false
    assert rows(s, "escape").tolist() == [[-0.1, 0.0, 0.0]]


def test_dwa_window_goal_cap_holonomic_sets_and_escape_mode():
    p = TrajectoryPlannerParams(**dict(REPORT, dwa=True, vx_samples=3, vtheta_samples=5))
    s = sample(p, (0.12, 0.0, 0.2), goal_dist=10.0, escaping=False)
    # dwa: within one control period (0.1 s): vx 0.12 -+ 0.1 clipped to [0.08, 0.18]
    np.testing.assert_allclose(np.unique(rows(s, "forward")[:, 0]), [0.08, 0.13, 0.18])
    np.testing.assert_allclose(rows(s, "rotate")[:, 2], [1.0] * 5)  # all left, at least 1.0
    # the nominal rates: 0.2 -+ 0.06 in 5 steps (what the in-place rule compares to dvtheta)
    np.testing.assert_allclose(s.nominal_vtheta[s.rows("rotate")], np.linspace(0.14, 0.26, 5))
    near = sample(p, (0.18, 0.0, 0.0), goal_dist=0.08, escaping=False)
    # the local goal 0.08 m away: max_vel_x 0.08 / sim_time 0.8 = 0.1, not below min_vel_x
    assert rows(near, "forward")[:, 0].max() == pytest.approx(0.1)
    holo = TrajectoryPlannerParams(**dict(REPORT, holonomic_robot=True, y_vels="[-0.2, 0.25]"))
    h = sample(holo, (0.0, 0.0, 0.0), goal_dist=10.0, escaping=False)
    diag = rows(h, "forward")[-2:]
    assert diag.tolist() == [[0.1, 0.1, 0.0], [0.1, -0.1, 0.0]]
    assert rows(h, "strafe").tolist() == [[0.0, -0.2, 0.0], [0.0, 0.25, 0.0]]
    esc = sample(holo, (0.0, 0.0, 0.0), goal_dist=10.0, escaping=True)
    assert rows(esc, "forward").size == 0 and len(rows(esc, "rotate")) == 20


def test_parameters_as_ros_reads_them():
    p = trajectory_planner_params({"pdist_scale": 0.3, "gdist_scale": 0.4, "acc_lim_th": 1.5,
                                   "backup_vel": -0.2, "y_vels": [-0.1, 0.1]})
    assert (p.path_distance_bias, p.goal_distance_bias, p.acc_lim_theta, p.escape_vel) == \
        (0.3, 0.4, 1.5, -0.2)
    assert p.y_velocities == (-0.1, 0.1)
    d = TrajectoryPlannerParams()  # what ROS runs with (BaseLocalPlanner.cfg's defaults)
    assert (d.max_vel_x, d.min_vel_x, d.sim_time, d.vx_samples, d.dwa, d.holonomic_robot) == \
        (0.55, 0.0, 1.7, 20, False, True)
    with pytest.raises(ValueError, match="y_vels"):
        trajectory_planner_params({"y_vels": "fast"})
    with pytest.raises(ValueError, match=r"min_vel_theta = 0.5 is out of range: accepted a "
                                         r"finite number in \[-20, 0\]"):
        trajectory_planner_params({"min_vel_theta": 0.5})


def test_accelerating_rollout_ramps_then_holds():
    acc = np.array([1.0, 1.0, 2.0])
    v = ramp_velocities((0.0, 0.0, 0.0), np.array([[0.3, 0.0, 0.0], [-0.2, 0.0, -1.0]]), acc,
                        0.1, 8)
    np.testing.assert_allclose(v[0, :, 0], [0.1, 0.2, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3])
    np.testing.assert_allclose(v[1, :, 2], [-0.2, -0.4, -0.6, -0.8, -1.0, -1.0, -1.0, -1.0])
    poses = rollout_accelerating((1.0, 2.0, math.pi / 2), (0.0, 0.0, 0.0),
                                 np.array([[0.3, 0.0, 0.0]]), acc, 0.8, 8)
    # straight along the heading (+y): the distance is the sum of the step velocities x dt
    np.testing.assert_allclose(poses[0, :, 0], 1.0, atol=1e-12)
    np.testing.assert_allclose(poses[0, :, 1], 2.0 + 0.1 * np.cumsum(v[0, :, 0]))
    # a turn: the heading integrates the ramped rate
    turn = rollout_accelerating((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), np.array([[0.0, 0.0, -1.0]]),
                                acc, 0.8, 8)
    np.testing.assert_allclose(turn[0, :, 2], 0.1 * np.cumsum(v[1, :, 2]))


def open_costmap(size=80, res=0.05):
    return Costmap2D(size, size, res, -size * res / 2, -size * res / 2)


def context(cm, plan, pose=(0.0, 0.0, 0.0)):
    plan = np.asarray(plan, dtype=float)
    return ScoringContext(cm, np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]]),
                          0, np.asarray(pose, dtype=float), plan, plan[-1, :2], plan[-1])


def test_shared_critics_score_a_trajectory_alike_in_both_planners():
    """The same batch, the same costmap and plan: DWA's ObstacleFootprint + PathDist + GoalDist
    and TrajectoryPlannerROS's critics (meter_scoring, the same biases) give the same total;
    without meter_scoring the distance terms are priced per cell (1 / resolution more)."""
    cm = open_costmap()
    cm.data[30:50, 55] = LETHAL_OBSTACLE  # a wall at x = 0.775
    cm.data[30:50, 52:55] = 120
    plan = np.stack([np.linspace(0, 1.5, 31), 0.3 * np.sin(np.linspace(0, 3, 31)),
                     np.zeros(31)], axis=1)
    ctx = context(cm, plan)
    rng = np.random.default_rng(5)
    twists = rng.uniform([0.0, -0.3, -1.0], [0.5, 0.3, 1.0], size=(60, 3))
    bias = dict(path_distance_bias=0.6, goal_distance_bias=0.8, occdist_scale=0.01)
    dwa = DWAPlanner(DWAParams(critics=("ObstacleFootprint", "PathDist", "GoalDist"),
                               scaling_speed=10.0, **bias))
    tpr = TrajectoryPlanner(TrajectoryPlannerParams(meter_scoring=True, **bias))
    tpr_cells = TrajectoryPlanner(TrajectoryPlannerParams(meter_scoring=False, **bias))
    trajs = simulate(dwa.params, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), twists)
    a = dwa.score(context(cm, plan), trajs)
    b = tpr.score(context(cm, plan), trajs)
    assert [type(c) for c in dwa.critics] == [type(c) for c in tpr.critics]
    np.testing.assert_array_equal(a.alive, b.alive)
    assert 5 < a.alive.sum() < 60  # some trajectories reach the wall
    np.testing.assert_allclose(a.total[a.alive], b.total[b.alive])
    c = tpr_cells.score(ctx, trajs)
    occ = dwa.critics[0]
    occ.prepare(ctx)
    dist = (a.total - 0.01 * occ.score(trajs, a.alive))[a.alive]
    np.testing.assert_allclose((c.total - 0.01 * occ.score(trajs, a.alive))[a.alive],
                               dist / cm.resolution)


def fake_samples(groups, vy=None, vth=None, dvth=0.1):
    n = len(groups)
    twists = np.zeros((n, 3))
    twists[:, 1] = vy if vy is not None else 0.0
    twists[:, 2] = vth if vth is not None else 0.0
    return Samples(twists, np.asarray(groups), twists[:, 2].copy(), dvth)


def test_in_place_rule_prefers_the_turn_heading_nearest_the_goal():
    tp = TrajectoryPlanner(TrajectoryPlannerParams(**REPORT))
    s = fake_samples(["forward", "rotate", "rotate", "rotate", "rotate"],
                     vth=[0.3, -0.5, 0.05, 0.5, 0.8])
    cost = np.array([4.0, 3.0, 1.0, 2.5, 5.0])
    ahead = np.array([9.0, 6.0, 1.0, 4.0, 0.5])
    # the forward choice (cost 4) gives way to turns no dearer than the choice so far: -0.5
    # (ahead 6), then 0.5 (2.5 <= 3, ahead 4 < 6); 0.05 is within one vtheta step; 0.8 costs
    # more than the choice so far
    assert tp.prefer(s, cost, ahead, 0, np.inf, "rotate")[0] == 3
    tp.rotating.stuck_left = True  # turned left twice without moving: left is blocked
    assert tp.prefer(s, cost, ahead, 0, np.inf, "rotate")[0] == 1
    invalid = cost.copy()
    invalid[[1, 3]] = -1.0
    assert tp.prefer(s, invalid, ahead, 0, np.inf, "rotate")[0] == 0  # none valid: keep it


def test_strafes_and_escape_only_when_nothing_else_is_valid():
    holo = TrajectoryPlanner(TrajectoryPlannerParams(**dict(REPORT, holonomic_robot=True)))
    s = fake_samples(["forward", "rotate", "strafe", "strafe", "escape"],
                     vy=[0.0, 0.0, -0.1, 0.1, 0.0], vth=[0.0, 0.5, 0.0, 0.0, 0.0])
    ahead = np.array([1.0, 2.0, 3.0, 2.5, 9.0])
    cost = np.array([-1.0, -1.0, 2.0, 1.0, 0.5])
    assert holo.prefer(s, cost, ahead, None, np.inf, "strafe")[0] == 3
    trapped = TrajectoryPlanner(TrajectoryPlannerParams(**dict(REPORT, min_vel_x=0.1)))
    cm = open_costmap()
    # a box around the robot, open behind it: forward and turning collide, backing up not
    _, lc = build_costmap({"width": 4.0, "height": 4.0, "resolution": 0.05, "origin_x": -2.0,
                           "origin_y": -2.0, "footprint": "[[0.2, 0.1], [-0.1, 0.1], "
                           "[-0.1, -0.1], [0.2, -0.1]]", "footprint_padding": 0.0,
                           "inflation_radius": 0.0,
                           "plugins": [{"name": "o", "type": "costmap_2d::ObstacleLayer"}]})
    cm = lc.master
    cm.data[(36, 43), 36:45] = LETHAL_OBSTACLE  # walls at y = -0.175 and +0.175
    cm.data[37:44, 45] = LETHAL_OBSTACLE  # and at x = 0.275 in front
    plan = np.array([[0.0, 0.0, 0.0], [1.5, 0.0, 0.0]])
    trapped.set_plan(plan)
    res = trapped.compute_velocity(cm, lc.footprint, 0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    assert res.ok and res.twist.tolist() == [-0.1, 0.0, 0.0], (res.twist, res.reason)
    assert trapped.escape_pose is not None  # escape mode: no forward samples until moved
    res = trapped.compute_velocity(cm, lc.footprint, 0, (-0.05, 0.0, 0.0), (-0.1, 0.0, 0.0))
    assert trapped.escape_pose is not None
    trapped.compute_velocity(cm, lc.footprint, 0, (-0.15, 0.0, 0.0), (-0.1, 0.0, 0.0))
    assert trapped.escape_pose is None  # moved escape_reset_dist 0.1 m


def test_heading_critic_looks_at_the_farthest_plan_pose_in_sight():
    cm = open_costmap()
    plan = np.array([[0.5, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]])
    critic = HeadingCritic(0.3)
    critic.prepare(context(cm, plan))
    ends = np.array([[0.0, 0.0, math.pi / 4], [0.0, 0.0, 0.0]])
    trajs = Trajectories(np.zeros((2, 3)), ends[:, None], ends[:, None])
    # the last plan pose (1.0, 1.0) is in sight: 45 deg away from heading 0
    np.testing.assert_allclose(critic.score(trajs, np.ones(2, bool)), [0.0, math.pi / 4],
                               atol=0.03)
    cm.data[45:65, 58] = LETHAL_OBSTACLE  # a wall at x = 0.9 hides (1.0, 1.0)
    critic.prepare(context(cm, plan))
    np.testing.assert_allclose(critic.score(trajs, np.ones(2, bool)), [math.pi / 4, 0.0],
                               atol=0.03)


def test_goal_reached_without_stopping_and_turns_at_min_in_place_speed():
    tp = TrajectoryPlanner(TrajectoryPlannerParams(**REPORT))
    tp.set_plan(np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 1.0]]))
    assert tp.goal_reached((0.45, 0.0, 0.98), (0.05, 0.0, 0.3))  # moving: still reached
    res = tp.compute_velocity(open_costmap(), np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1],
                                                        [0.1, -0.1]]), 0, (0.45, 0.0, 0.5),
                              (0.0, 0.0, 0.0))
    # a 0.5 rad turn, at least min_in_place_vel_theta 1.0 but within 0.6 x 0.1 of rest, and
    # slow enough to stop: 0.06 rad/s
    assert res.ok and res.twist[:2].tolist() == [0.0, 0.0]
    assert res.twist[2] == pytest.approx(0.06)


def test_reconfigure_definition_is_base_local_planners_and_reaches_the_critics():
    from omni_common.reconfigure import RESTORE
    from omni_navigation.trajectory_planner.reconfigure import BASE_LOCAL_PLANNER
    assert BASE_LOCAL_PLANNER.module == "base_local_planner.cfg.BaseLocalPlannerConfig"
    assert len(BASE_LOCAL_PLANNER.names) == 28 and BASE_LOCAL_PLANNER.names[-1] == RESTORE
    p = {d["name"]: d for d in BASE_LOCAL_PLANNER.parameters()}
    assert (p["path_distance_bias"]["min"], p["path_distance_bias"]["max"]) == (0.0, 5.0)
    assert (p["min_vel_theta"]["min"], p["min_vel_theta"]["max"]) == (-20.0, 0.0)
    assert (p["vx_samples"]["min"], p["vx_samples"]["max"], p["y_vels"]["type"]) == \
        (1, 300, "str")
    tp = TrajectoryPlanner(TrajectoryPlannerParams(**REPORT))
    tp.set_plan(np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    new = BASE_LOCAL_PLANNER.apply(tp.params, {"occdist_scale": 0.5, "holonomic_robot": True})
    tp.reconfigure(new)
    assert tp.critics[0].scale == 0.5 and tp.params.holonomic_robot and len(tp.plan) == 2

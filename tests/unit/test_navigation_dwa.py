"""DWA: roll-outs vs closed-form arcs, the window, each critic, goal tolerance and latch."""
import math

import numpy as np
import pytest

from omni_navigation.costmap import LETHAL_OBSTACLE, Costmap2D, Observation, build_costmap
from omni_navigation.dwa import DWAParams, DWAPlanner
from omni_navigation.local_planner.critics import (
    GoalDistanceCritic,
    ObstacleFootprintCritic,
    OscillationCritic,
    PathDistanceCritic,
    ScoringContext,
    TwirlingCritic,
)
from omni_navigation.local_planner.trajectories import (
    Trajectories,
    dynamic_window,
    generate,
    kinematically_valid,
    rollout,
    sample_twists,
    velocity_samples,
)

SQUARE = np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]])


def test_rollout_matches_closed_form_arcs():
    rng = np.random.default_rng(0)
    tw = rng.uniform([-0.5, -0.5, -2.0], [0.5, 0.5, 2.0], size=(50, 3))
    tw[0] = [0.4, 0.0, 0.0]
    pose = np.array([1.0, -2.0, 0.7])
    poses = rollout(pose, tw, 1.5, 30)
    t = 1.5 * np.arange(1, 31) / 30
    for (vx, vy, w), traj in zip(tw, poses, strict=False):
        # closed form: the body point moves on a circle of radius |v|/w about a fixed centre
        if abs(w) < 1e-9:
            bx, by = vx * t, vy * t
        else:
            bx = (vx * np.sin(w * t) - vy * (1 - np.cos(w * t))) / w
            by = (vx * (1 - np.cos(w * t)) + vy * np.sin(w * t)) / w
        c, s = math.cos(pose[2]), math.sin(pose[2])
        np.testing.assert_allclose(traj[:, 0], pose[0] + c * bx - s * by, atol=1e-9)
        np.testing.assert_allclose(traj[:, 1], pose[1] + s * bx + c * by, atol=1e-9)
        if abs(w) > 1e-9:  # constant distance to the centre of rotation
            r = math.hypot(vx, vy) / abs(w)
            centre = np.array([pose[0], pose[1]]) + np.array([[c, -s], [s, c]]) @ \
                np.array([-vy / w, vx / w])
            np.testing.assert_allclose(np.hypot(traj[:, 0] - centre[0], traj[:, 1] - centre[1]),
                                       r, atol=1e-9)


def test_velocity_iterator_and_window():
    np.testing.assert_allclose(velocity_samples(-0.5, 0.5, 4), [-0.5, -1 / 6, 0, 1 / 6, 0.5])
    assert velocity_samples(0.0, 0.0, 0).tolist() == [0.0]
    p = DWAParams(max_vel_x=0.5, min_vel_x=-0.5, acc_lim_x=2.5, controller_frequency=10,
                  max_vel_y=0.0, min_vel_y=0.0, max_vel_theta=1.0, acc_lim_theta=3.2)
    lo, hi = dynamic_window(p, [0.4, 0.0, 0.0])
    np.testing.assert_allclose(lo, [0.15, 0.0, -0.32])
    np.testing.assert_allclose(hi, [0.5, 0.0, 0.32])
    tw = sample_twists(DWAParams(vx_samples=20, vy_samples=0, vth_samples=40, min_vel_x=-0.5,
                                 max_vel_x=0.5, max_vel_y=0, min_vel_y=0, use_dwa=False), [0, 0, 0])
    assert len(tw) == 21 * 1 * 41  # both axes straddle 0 and get a 0 sample added
    assert np.all(tw[:, 1] == 0.0)


def test_kinematic_limits_reject():
    p = DWAParams(max_vel_trans=0.5, min_vel_trans=0.13, min_vel_theta=0.2)
    tw = np.array([[0.4, 0.4, 0.0], [0.05, 0.0, 0.1], [0.05, 0.0, 0.5], [0.2, 0.0, 0.0]])
    assert kinematically_valid(p, tw).tolist() == [False, False, True, True]


def context(costmap, plan, pose=(0.0, 0.0, 0.0), footprint=SQUARE, circ_cost=0):
    return ScoringContext(costmap, footprint, circ_cost, np.array(pose), plan, plan[-1, :2],
                          plan[-1], 0.0)


def one_trajectory(poses):
    poses = np.asarray(poses, dtype=float)[None]
    return Trajectories(np.array([[0.1, 0.0, 0.0]]), poses, poses)


def test_obstacle_critic_rejects_footprint_on_lethal_cell():
    cm = Costmap2D(40, 40, 0.05, -1.0, -1.0)
    cm.data[20, 23] = LETHAL_OBSTACLE  # cell centre (0.175, 0.025)
    critic = ObstacleFootprintCritic(0.01, 0.5, 0.25, 0.2)
    plan = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    critic.prepare(context(cm, plan))
    alive = np.ones(1, dtype=bool)
    assert critic.score(one_trajectory([[0.0, 0.0, 0.0]]), alive)[0] >= 0  # edge at x=0.1
    assert critic.score(one_trajectory([[0.0, 0.0, 0.0], [0.08, 0.0, 0.0]]), alive)[0] == -1.0
    # speed scaling: at max speed the footprint grows by 20 %: x edge at 0.1 * 1.2 = 0.12
    fast = Trajectories(np.array([[0.5, 0.0, 0.0]]), np.array([[[0.05, 0.0, 0.0]]]),
                        np.array([[[0.05, 0.0, 0.0]]]))
    slow = Trajectories(np.array([[0.1, 0.0, 0.0]]), fast.poses, fast.check_poses)
    assert critic.score(slow, alive)[0] >= 0 and critic.score(fast, alive)[0] == -1.0


def test_path_and_goal_distance_critics():
    cm = Costmap2D(40, 40, 0.05, -1.0, -1.0)
    plan = np.stack([np.linspace(-0.5, 0.5, 21), np.zeros(21), np.zeros(21)], axis=1)
    ctx = context(cm, plan)
    path, goal = PathDistanceCritic(1.0), GoalDistanceCritic(1.0)
    path.prepare(ctx)
    goal.prepare(ctx)
    t = one_trajectory([[0.0, 0.0, 0.0], [0.21, 0.31, 0.0]])
    alive = np.ones(1, dtype=bool)
    assert path.score(t, alive)[0] == pytest.approx(6.0)  # 0.31 m = 6 cells above the path
    # end cell (24, 26), local goal (0.5, 0) in cell (30, 20): 6 diagonal steps
    assert goal.score(t, alive)[0] == pytest.approx(6 * math.sqrt(2))
    off = one_trajectory([[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]])
    assert path.score(off, alive)[0] < 0 and goal.score(off, alive)[0] < 0
    fwd = PathDistanceCritic(1.0, forward=0.3)
    fwd.prepare(ctx)
    # a pose 0.3 m above the path, heading down at it: its forward point is on the path
    assert fwd.score(one_trajectory([[0.0, 0.3, -np.pi / 2]]), alive)[0] == pytest.approx(0.0)


def test_distance_maps_go_around_walls():
    """The goal distance is the free-space (wavefront) distance, not the straight line: a
    wall between the robot and the local goal makes the way round count."""
    cm = Costmap2D(20, 20, 0.1, 0.0, 0.0)
    cm.data[10, 0:15] = LETHAL_OBSTACLE  # wall at y = 1.0 from x = 0 to 1.5
    plan = np.array([[0.55, 0.55, 0.0], [0.55, 1.55, 0.0]])
    ctx = context(cm, plan)
    goal = GoalDistanceCritic(1.0)
    goal.prepare(ctx)
    t = one_trajectory([[0.55, 0.55, 0.0], [0.55, 0.55, 0.0]])
    d = goal.score(t, np.ones(1, dtype=bool))[0]
    assert d > 15.0  # straight line: 10 cells; around the wall's end at x = 1.5: > 15
    from scipy.sparse import csgraph, lil_matrix
    blocked = cm.data >= 253
    n = blocked.size
    g = lil_matrix((n, n))
    for y in range(20):
        for x in range(20):
            for dx, dy in ((1, 0), (0, 1), (1, 1), (1, -1)):
                vx, vy = x + dx, y + dy
                if not (0 <= vx < 20 and 0 <= vy < 20) or blocked[y, x] or blocked[vy, vx]:
                    continue
                if dx and dy and (blocked[y, vx] or blocked[vy, x]):
                    continue
                g[y * 20 + x, vy * 20 + vx] = math.hypot(dx, dy)
    ref = csgraph.dijkstra(g.tocsr(), directed=False, indices=15 * 20 + 5)
    assert d == pytest.approx(ref[5 * 20 + 5])
    np.testing.assert_allclose(ctx.extras["goal_distance_map"].ravel(), ref)


def test_oscillation_critic_forbids_reversal_until_moved():
    osc = OscillationCritic(0.05, 0.2, 0.1)
    tw = Trajectories(np.array([[0.3, 0, 0], [-0.3, 0, 0]]), np.zeros((2, 1, 3)),
                      np.zeros((2, 1, 3)))
    alive = np.ones(2, dtype=bool)
    osc.debrief((0, 0, 0), (0.3, 0, 0))
    assert osc.score(tw, alive).tolist() == [0.0, 0.0]
    osc.debrief((0.01, 0, 0), (-0.3, 0, 0))  # reversal: now backwards only
    assert osc.score(tw, alive).tolist() == [-5.0, 0.0]
    osc.debrief((0.0, 0, 0), (-0.3, 0, 0))
    assert osc.score(tw, alive)[0] == -5.0
    osc.debrief((-0.1, 0, 0), (-0.3, 0, 0))  # moved 0.11 m from where the flag was set
    assert osc.score(tw, alive).tolist() == [0.0, 0.0]


def test_twirling_critic():
    t = Trajectories(np.array([[0, 0, -0.7], [0, 0, 0.2]]), np.zeros((2, 1, 3)),
                     np.zeros((2, 1, 3)))
    assert TwirlingCritic(1.0).score(t, np.ones(2, bool)).tolist() == [0.7, 0.2]


def omni_params(**kw):
    base = dict(max_vel_x=0.5, min_vel_x=-0.5, max_vel_y=0.5, min_vel_y=-0.5,
                max_vel_trans=0.5, min_vel_trans=0.05, max_vel_theta=1.0, min_vel_theta=0.2,
                acc_lim_x=2.0, acc_lim_y=2.0, acc_lim_theta=3.0, vx_samples=7, vy_samples=7,
                vth_samples=7, sim_time=1.0, controller_frequency=10.0, use_dwa=False,
                xy_goal_tolerance=0.1, yaw_goal_tolerance=0.1)
    base.update(kw)
    return DWAParams(**base)


def test_holonomic_planner_strafes_towards_a_sideways_path():
    _, lc = build_costmap({"rolling_window": True, "width": 3, "height": 3, "resolution": 0.05,
                           "robot_radius": 0.15, "inflation_radius": 0.3,
                           "observation_sources": "s", "s": {"data_type": "LaserScan"}})
    lc.update_map(0, 0, 0)
    dwa = DWAPlanner(omni_params())
    plan = np.stack([np.zeros(21), np.linspace(0, 1.0, 21), np.zeros(21)], axis=1)
    dwa.set_plan(plan)
    res = dwa.compute_velocity(lc.master, lc.footprint, 200, (0, 0, 0), (0, 0, 0))
    assert res.ok and res.twist[1] > 0.3 and abs(res.twist[0]) < 0.2, res.twist
    diff = DWAPlanner(omni_params(max_vel_y=0.0, min_vel_y=0.0, vy_samples=0))
    diff.set_plan(plan)
    res = diff.compute_velocity(lc.master, lc.footprint, 200, (0, 0, 0), (0, 0, 0))
    assert res.ok and res.twist[1] == 0.0 and res.twist[2] > 0.0  # must turn to go sideways


def test_planner_avoids_obstacle_on_straight_path():
    _, lc = build_costmap({"rolling_window": True, "width": 3, "height": 3, "resolution": 0.05,
                           "robot_radius": 0.1, "inflation_radius": 0.3,
                           "cost_scaling_factor": 5.0,
                           "observation_sources": "s", "s": {"data_type": "LaserScan"}})
    wall = np.stack([np.full(9, 0.45), np.linspace(-0.2, 0.2, 9)], axis=1)
    lc.layer("obstacle_layer").add_observation("s", Observation((0, 0), wall, obstacle_range=2))
    lc.update_map(0, 0, 0)
    dwa = DWAPlanner(omni_params())
    plan = np.stack([np.linspace(0, 1.2, 25), np.zeros(25), np.zeros(25)], axis=1)
    dwa.set_plan(plan)
    circ = int(lc.layers[-1].cost_for_distance(lc.circumscribed_radius))
    res = dwa.compute_velocity(lc.master, lc.footprint, circ, (0, 0, 0), (0, 0, 0))
    assert res.ok
    ends = res.trajectories.poses[:, -1]
    through = (ends[:, 0] > 0.45) & (np.abs(ends[:, 1]) < 0.1)
    assert through.any() and np.all(res.costs[through] < 0)  # through the wall: rejected
    mx, my, _ = lc.master.world_to_map(res.local_plan[:, 0], res.local_plan[:, 1])
    assert np.all(lc.master.data[my, mx] < 253)


def test_goal_tolerance_latch_and_rotate():
    cm = Costmap2D(60, 60, 0.05, -1.5, -1.5)
    plan = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 1.0]])
    for latch in (False, True):
        dwa = DWAPlanner(omni_params(latch_xy_goal_tolerance=latch))
        dwa.set_plan(plan)
        assert dwa.position_reached((0.45, 0.0, 0.0))
        assert not dwa.goal_reached((0.45, 0.0, 0.0), (0, 0, 0))  # yaw off by 1 rad
        moving = dwa.compute_velocity(cm, SQUARE, 0, (0.45, 0.0, 0.0), (0.3, 0.0, 0.0))
        assert moving.twist[0] == pytest.approx(0.1)  # decelerating at acc_lim_x
        res = dwa.compute_velocity(cm, SQUARE, 0, (0.45, 0.0, 0.0), (0.0, 0.0, 0.0))
        assert res.ok and res.twist[:2].tolist() == [0.0, 0.0] and res.twist[2] > 0.0
        # turning at 0.3 rad/s (above theta_stopped_vel): it keeps turning, 0.3 + acc dt,
        # instead of braking again (ROS's rotating_to_goal_)
        turning = dwa.compute_velocity(cm, SQUARE, 0, (0.45, 0.0, 0.2), (0.0, 0.0, 0.3))
        assert turning.twist.tolist() == pytest.approx([0.0, 0.0, 0.6])
        done = dwa.compute_velocity(cm, SQUARE, 0, (0.45, 0.0, 0.95), (0.0, 0.0, 0.5))
        assert done.ok and done.twist.tolist() == [0.0, 0.0, 0.0]  # yaw within tolerance
        assert dwa.position_reached((0.35, 0.0, 0.0)) == latch
        assert dwa.goal_reached((0.48, 0.0, 0.95), (0, 0, 0.05))


def test_generate_counts_and_check_horizon():
    p = omni_params(stop_time_buffer=0.5)
    trajs = generate(p, (0, 0, 0), (0, 0, 0))
    assert trajs.poses.shape[0] == trajs.twists.shape[0] <= 8 * 8 * 8
    fastest = np.argmax(np.hypot(trajs.twists[:, 0], trajs.twists[:, 1]))
    v = math.hypot(*trajs.twists[fastest, :2])
    assert math.hypot(*trajs.check_poses[fastest, -1, :2]) == pytest.approx(1.5 * v, rel=0.05) \
        or abs(trajs.twists[fastest, 2]) > 0


def test_bad_dwa_params():
    with pytest.raises(ValueError, match="min_vel_x"):
        DWAParams(min_vel_x=1.0, max_vel_x=0.5).validate()
    with pytest.raises(ValueError, match="sim_time"):
        DWAParams(sim_time=0.0).validate()


def test_local_goal_is_last_plan_pose_inside_the_window():
    from omni_navigation.local_planner.planner import plan_in_window
    cm = Costmap2D(60, 60, 0.05, -1.5, -1.5)
    plan = np.stack([np.linspace(0, 3.0, 61), np.zeros(61), np.zeros(61)], axis=1)
    local = plan_in_window(plan, cm, (0.0, 0.0, 0.0))
    assert local[-1, 0] < 1.5 and local[-1, 0] == pytest.approx(1.45)
    assert cm.world_to_map(local[:, 0], local[:, 1])[2].all()


def test_critics_are_chosen_and_weighted_from_the_parameters():
    from omni_navigation.local_planner.critics import DEFAULT_CRITICS, make_critics
    p = DWAParams(path_distance_bias=10.0, goal_distance_bias=5.0, occdist_scale=0.3,
                  twirling_scale=0.7, forward_point_distance=0.4)
    critics = make_critics(DEFAULT_CRITICS, p)
    assert [c.name for c in critics] == list(DEFAULT_CRITICS)
    cm = Costmap2D(40, 40, 0.05, -1.0, -1.0)
    ctx = context(cm, np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    weights = {c.name: c.weight(ctx) for c in critics}
    assert weights == pytest.approx({"Oscillation": 1.0, "ObstacleFootprint": 0.3,
                                     "PathDist": 0.5, "GoalDist": 0.25, "PathAlign": 0.5,
                                     "GoalAlign": 0.25, "Twirling": 0.7})
    near_goal = context(cm, np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]))
    align = critics[DEFAULT_CRITICS.index("PathAlign")]
    assert align.weight(near_goal) == 0.0  # within forward_point_distance of the goal: off
    planner = DWAPlanner(DWAParams(critics=("ObstacleFootprint", "Twirling")))
    assert [c.name for c in planner.critics] == ["ObstacleFootprint", "Twirling"]
    with pytest.raises(ValueError, match="critics"):
        DWAParams(critics=("ObstacleFootprint", "Sonar")).validate()


def test_cost_cloud_shows_the_critics_own_scores():
    _, lc = build_costmap({"rolling_window": True, "width": 2, "height": 2, "resolution": 0.1,
                           "robot_radius": 0.1, "inflation_radius": 0.3,
                           "observation_sources": "s", "s": {"data_type": "LaserScan"}})
    wall = np.stack([np.full(5, 0.55), np.linspace(-0.2, 0.2, 5)], axis=1)
    lc.layer("obstacle_layer").add_observation("s", Observation((0, 0), wall, obstacle_range=2))
    lc.update_map(0, 0, 0)
    dwa = DWAPlanner(omni_params())
    dwa.set_plan(np.stack([np.linspace(0, 0.9, 10), np.zeros(10), np.zeros(10)], axis=1))
    ctx = dwa.context(lc.master, lc.footprint, 50, np.zeros(3))
    xy, columns = dwa.cost_cloud(ctx)
    assert set(columns) == {"occ_cost", "path_cost", "goal_cost"}
    k = int(np.argmin(np.hypot(xy[:, 0] - 0.25, xy[:, 1] - 0.35)))  # a free cell
    cell = Trajectories(np.zeros((1, 3)), np.array([[[*xy[k], 0.0]]]),
                        np.array([[[*xy[k], 0.0]]]))
    for critic in dwa.critics:
        if critic.cloud_field is None:
            continue
        critic.prepare(ctx)
        expected = critic.weight(ctx) * critic.score(cell, np.ones(1, dtype=bool))[0]
        assert columns[critic.cloud_field][k] == pytest.approx(expected)
    lethal = lc.master.cost_at(xy[:, 0], xy[:, 1]) >= 253
    assert lethal.any() and np.all(np.isnan(columns["occ_cost"][lethal]))  # rejected: not shown

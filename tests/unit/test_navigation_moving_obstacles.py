"""The moving-obstacle tracker and the MovingObstacle critic: walkers are tracked with their
velocity, walls and standing things are not moving, and DWA keeps clear of where a walker will
be (stepping aside from one that walks at a standing robot)."""
import numpy as np

from omni_navigation.costmap import LETHAL_OBSTACLE, Costmap2D, Observation, ObstacleLayer
from omni_navigation.dwa import DWAParams, DWAPlanner
from omni_navigation.local_planner.tracking import (
    ObstacleTracker,
    clusters,
    small_bodies,
    static_test,
)

OCTAGON = np.array([[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11],
                    [-0.16, -0.11], [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]])


def arc(centre, radius, sensor=(0.0, 0.0), n=9):
    """The near half of a circle as a lidar at ``sensor`` sees it."""
    c = np.asarray(centre, dtype=float)
    facing = np.arctan2(sensor[1] - c[1], sensor[0] - c[0])
    a = facing + np.linspace(-np.pi / 2, np.pi / 2, n)
    return c + radius * np.column_stack([np.cos(a), np.sin(a)])


def wall(y, x0, x1, step=0.05):
    x = np.arange(x0, x1, step)
    return np.column_stack([x, np.full(len(x), y)])


def test_clusters_split_at_the_link_distance():
    pts = np.vstack([wall(0.0, 0.0, 1.0), wall(0.0, 1.3, 2.0)])
    parts = clusters(pts, 0.2)
    assert sorted(len(p) for p in parts) == [14, 20]
    assert clusters(np.zeros((0, 2)), 0.2) == []
    centres, widths = small_bodies(np.vstack([wall(1.0, -3, 3), arc((1.0, -1.0), 0.25)]),
                                   0.2, 0.8, 3)
    assert len(centres) == 1 and widths[0] < 0.8  # the wall is too long to be a body


def test_a_walker_is_tracked_with_its_velocity_and_a_wall_and_a_pillar_are_not():
    tracker = ObstacleTracker()
    v = np.array([-0.9, 0.3])
    for k in range(8):
        t = 10.0 + 0.2 * k
        walker = np.array([2.0, -0.5]) + v * (t - 10.0)
        pts = np.vstack([wall(2.0, -4, 4), arc(walker, 0.25), arc((3.0, 1.0), 0.1)])
        tracker.update(pts, t)
        if k < 2:
            assert tracker.moving() == []  # not before min_hits sightings
    moving = tracker.moving()
    assert len(moving) == 1
    body = moving[0]
    np.testing.assert_allclose(body.velocity, v, atol=0.05)
    assert 0.15 <= body.radius <= 0.3
    # its predicted centre 1 s on is where the walker's arc centre will be (the near-side bias
    # of an arc's box centre is a constant offset, so the velocity is unbiased)
    later = body.at(body.stamp + 1.0)
    assert np.hypot(*(later - (body.centre + v))) < 0.03
    # an old observation is ignored; time going back by more than forget_after resets
    tracker.update(np.zeros((0, 2)), 11.2)
    assert len(tracker.moving()) == 1
    tracker.update(np.zeros((0, 2)), 1.0)
    assert tracker.tracks == [] and tracker.moving() == []


def test_a_track_unseen_for_forget_after_is_dropped():
    tracker = ObstacleTracker(forget_after=1.0)
    for k in range(5):
        tracker.update(arc((1.0 + 0.2 * k, 0.0), 0.25), 0.2 * k)
    assert len(tracker.moving()) == 1
    tracker.update(np.zeros((0, 2)), 0.8 + 1.1)
    assert tracker.moving() == []


def room():
    return Costmap2D(120, 120, 0.05, -3.0, -3.0)


def plan(x0, x1, n=40):
    x = np.linspace(x0, x1, n)
    return np.column_stack([x, np.zeros(n), np.zeros(n)])


def omni_params(**kw):
    base = dict(max_vel_x=0.5, min_vel_x=-0.5, max_vel_y=0.5, min_vel_y=-0.5, max_vel_trans=0.5,
                min_vel_trans=0.05, max_vel_theta=1.5, min_vel_theta=0.3, acc_lim_x=2.0,
                acc_lim_y=2.0, acc_lim_theta=3.0, sim_time=1.2, vx_samples=9, vy_samples=9,
                vth_samples=11, path_distance_bias=32.0, goal_distance_bias=24.0,
                occdist_scale=0.08, forward_point_distance=0.0, twirling_scale=0.5,
                critics=("Oscillation", "ObstacleFootprint", "MovingObstacle", "PathDist",
                         "GoalDist", "PathAlign", "GoalAlign", "Twirling"))
    base.update(kw)
    return DWAParams(**base)


def walker_observations(start, velocity, t0, times):
    return [(t, arc(np.asarray(start) + np.asarray(velocity) * (t - t0), 0.25))
            for t in times]


def drive(planner, pose, vel, start, velocity, cycles, dt=0.1):
    """Closed loop on a perfect base: the planner's twist is applied for dt each cycle; the
    walker (an arc of points) walks on regardless. Returns the least gap robot-walker [m]."""
    least = np.inf
    obs_times = []
    for k in range(cycles):
        now = 5.0 + dt * k
        if k % 2 == 0:
            obs_times.append(now)
        obs = walker_observations(start, velocity, 5.0, obs_times[-1:])
        res = planner.compute_velocity(room(), OCTAGON, 1, pose, vel, obs, now)
        twist = res.twist if res.ok else np.zeros(3)
        c, s = np.cos(pose[2]), np.sin(pose[2])
        pose = pose + np.array([c * twist[0] - s * twist[1], s * twist[0] + c * twist[1],
                                twist[2]]) * dt
        vel = twist
        walker = np.asarray(start) + np.asarray(velocity) * (now + dt - 5.0)
        least = min(least, np.hypot(*(pose[:2] - walker)) - 0.25 - 0.194)
    return least, pose


def test_dwa_steps_aside_from_a_walker_that_walks_at_it():
    """A walker comes down the robot's path towards it at 1 m/s (the costmap is left empty, so
    only the critic sees it). Without the critic the robot drives on into it; with it, it gets
    out of the way."""
    for critics, expect_clear in ((("Oscillation", "ObstacleFootprint", "PathDist", "GoalDist"),
                                   False), (None, True)):
        params = omni_params() if critics is None else omni_params(critics=critics)
        planner = DWAPlanner(params)
        planner.set_plan(plan(0.0, 2.8))
        pose = np.array([0.0, 0.0, 0.0])
        least, _ = drive(planner, pose, np.zeros(3), (2.8, 0.02), (-1.0, 0.0), 40)
        assert (least > 0.0) == expect_clear, (critics, least)


def test_dwa_waits_or_goes_round_a_walker_crossing_its_path_and_reaches_the_goal():
    """The walker crosses the path at x = 1.2 m when the robot would get there: without the
    critic the robot meets it (the costmap is empty); with it, it is let through."""
    plain = DWAPlanner(omni_params(critics=("Oscillation", "ObstacleFootprint", "PathDist",
                                            "GoalDist", "PathAlign", "GoalAlign", "Twirling")))
    for planner, expect_clear in ((plain, False), (DWAPlanner(omni_params()), True)):
        planner.set_plan(plan(0.0, 2.4))
        least, pose = drive(planner, np.zeros(3), np.zeros(3), (1.2, 2.4), (0.0, -1.0), 80)
        assert (least > 0.0) == expect_clear, least
        assert np.hypot(pose[0] - 2.4, pose[1]) < 0.15


def test_without_moving_bodies_the_critic_costs_nothing():
    planner = DWAPlanner(omni_params())
    plain = DWAPlanner(omni_params(critics=("Oscillation", "ObstacleFootprint", "PathDist",
                                            "GoalDist", "PathAlign", "GoalAlign", "Twirling")))
    for p in (planner, plain):
        p.set_plan(plan(0.0, 2.0))
    still = [(5.0 + 0.2 * k, arc((1.0, 0.8), 0.1)) for k in range(5)]  # a pillar
    for obs in still:
        a = planner.compute_velocity(room(), OCTAGON, 1, [0, 0, 0], [0.2, 0, 0], [obs], obs[0])
    b = plain.compute_velocity(room(), OCTAGON, 1, [0, 0, 0], [0.2, 0, 0])
    np.testing.assert_allclose(a.twist, b.twist)


def test_clusters_on_the_static_map_are_walls_even_when_short():
    """A door jamb (a short piece of a mapped wall) whose visible part slides as the view
    changes seems to move; with the map's test it is not a body, and a walker beside it is."""
    grid = Costmap2D(100, 100, 0.05, -2.5, -2.5)
    jamb = np.array([[1.0, y] for y in np.arange(0.3, 0.7, 0.05)])
    mx, my, _ = grid.world_to_map(jamb[:, 0], jamb[:, 1])
    grid.data[my, mx] = LETHAL_OBSTACLE
    # the tracker's frame is the grid's shifted by (0.5, 0) and turned by 90 degrees
    pose = np.array([0.5, 0.0, np.pi / 2])
    to_tracker = np.array([[0.0, 1.0], [-1.0, 0.0]])  # rotate by -90 deg
    seen = lambda pts: (pts - pose[:2]) @ to_tracker.T  # noqa: E731 (grid -> tracker frame)
    on_static = static_test(grid, pose)
    assert on_static(seen(jamb)).all()
    assert not on_static(seen(np.array([[0.0, 0.0], [1.0, 1.2]]))).any()
    plain, mapped = ObstacleTracker(), ObstacleTracker()
    for k in range(6):
        t = 0.2 * k
        visible = jamb[: 3 + k]  # the visible part grows: its centre "moves" at 0.1 m/s ...
        walker = arc((-1.0 + 0.8 * t, -1.0), 0.25)
        pts = seen(np.vstack([visible + [0.0, 0.05 * k], walker]))  # ... or faster
        plain.update(pts, t)
        mapped.update(pts, t, on_static)
    assert len(plain.moving()) == 2  # the jamb is taken for a body without the map
    assert len(mapped.moving()) == 1
    np.testing.assert_allclose(np.hypot(*mapped.moving()[0].velocity), 0.8, atol=0.05)


def test_the_obstacle_layer_gives_the_tracker_hits_beyond_obstacle_range():
    layer = ObstacleLayer()
    far = np.array([[1.0, 0.0], [4.0, 0.0]])
    layer.add_observation("scan", Observation((0.0, 0.0), far, obstacle_range=2.5, stamp=3.0))
    layer.add_observation("bumper", Observation((0.0, 0.0), far, marking=False, clearing=True,
                                                stamp=3.0))
    (stamp, pts), = layer.sightings()  # the marking source only
    assert stamp == 3.0
    np.testing.assert_allclose(pts[:, :2], far)  # the 4 m hit too

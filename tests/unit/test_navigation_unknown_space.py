"""Unknown space in the costmaps and the local planner, as exploration needs it: the obstacle
layer's track_unknown_space follows the costmap's (costmap_2d), the static layer follows a
growing map, and the UnknownSpeed critic limits the speed near unknown cells."""
import numpy as np

from omni_navigation.costmap import NO_INFORMATION, Observation, build_costmap
from omni_navigation.dwa import DWAParams, DWAPlanner
from omni_navigation.local_planner.critics import ScoringContext, UnknownSpeedCritic
from omni_navigation.local_planner.trajectories import Trajectories, rollout

OCTAGON = np.array([[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11], [-0.16, -0.11],
                    [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]])
SCAN = {"data_type": "LaserScan", "marking": True, "clearing": True, "raytrace_range": 3.0,
        "obstacle_range": 2.5}


def global_costmap(**top):
    return build_costmap({"footprint": OCTAGON.tolist(), "footprint_padding": 0.0,
                          "plugins": [{"name": "static", "type": "costmap_2d::StaticLayer"},
                                      {"name": "obst", "type": "costmap_2d::ObstacleLayer"},
                                      {"name": "infl", "type": "costmap_2d::InflationLayer"}],
                          "obst": {"observation_sources": "s", "s": SCAN},
                          "infl": {"inflation_radius": 0.3}, **top})[1]


def test_obstacle_layer_tracks_unknown_space_as_its_costmap_does():
    for top, expect in (({}, False), ({"track_unknown_space": True}, True)):
        lc = global_costmap(**top)
        assert lc.layer("obst").params.track_unknown_space is expect
        lc.layer("static").set_map(np.full((40, 40), -1, dtype=np.int8), 0.05, 0.0, 0.0)
        lc.layer("obst").add_observation("s", Observation(
            (1.0, 1.0), np.zeros((0, 2)), clear_points=np.array([[1.5, 1.0]]),
            raytrace_range=3.0, marking=False, clearing=True))
        lc.update_map(1.0, 1.0, 0.0)
        unknown = lc.master.data == NO_INFORMATION
        # tracking: only the ray (and the footprint) became free; else the layer's default
        # free space covers the map's unknown cells, as costmap_2d's updateWithMax
        assert unknown.sum() == (40 * 40 - np.count_nonzero(~unknown) if expect else 0)
        if expect:
            assert not unknown[20, 20:30].any() and unknown[5, 5] and unknown[35, 35]
    lc = global_costmap(track_unknown_space=True,
                        obst={"observation_sources": "s", "s": SCAN,
                              "track_unknown_space": False})
    # costmap_2d's copyParentParameters copies the costmap's value over the layer's own
    assert lc.layer("obst").params.track_unknown_space is True


def test_static_layer_follows_a_growing_map():
    lc = global_costmap(track_unknown_space=True)
    first = np.full((20, 20), -1, dtype=np.int8)
    first[5:15, 5:15] = 0
    lc.layer("static").set_map(first, 0.05, 0.0, 0.0)
    lc.update_map(0.5, 0.5, 0.0)
    assert lc.master.data.shape == (20, 20)
    grown = np.full((40, 30), -1, dtype=np.int8)  # 10 cells more west and south, 10 north
    grown[15:25, 15:25] = 0
    grown[30, 20] = 100
    lc.layer("static").set_map(grown, 0.05, -0.5, -0.75)
    lc.update_map(0.5, 0.5, 0.0)
    m = lc.master
    assert (m.size_x, m.size_y, m.origin_x, m.origin_y) == (30, 40, -0.5, -0.75)
    assert m.data[20, 20] == 0 and m.data[30, 20] == 254 and m.data[2, 2] == NO_INFORMATION


def context(costmap, pose=(0.0, 0.0, 0.0)):
    pose = np.asarray(pose, dtype=float)
    return ScoringContext(costmap, OCTAGON, 212, pose, np.array([pose]), pose[:2], pose)


def local_with_unknown_east(x_unknown):
    """A 3 x 3 m local costmap around (0, 0), seen (free) up to x_unknown, unknown beyond."""
    _, lc = build_costmap({"rolling_window": True, "width": 3.0, "height": 3.0,
                           "resolution": 0.05, "footprint": OCTAGON.tolist(),
                           "footprint_padding": 0.0, "track_unknown_space": True,
                           "plugins": [{"name": "obst", "type": "costmap_2d::ObstacleLayer"}],
                           "obst": {"observation_sources": "s", "s": SCAN}})
    lc.update_map(0.0, 0.0, 0.0)
    m = lc.master
    wx, _ = m.map_to_world(np.arange(m.size_x), 0)
    m.data[:, wx < x_unknown] = 0
    return m


def test_unknown_speed_limit_by_gap():
    c = UnknownSpeedCritic(0.15, 0.5, 0.5)
    np.testing.assert_allclose(c.limit([0.0, 0.25, 0.5, 2.0]), [0.15, 0.325, 0.5, 0.5])
    cm = local_with_unknown_east(0.6)
    c.prepare(context(cm))
    speeds = np.array([0.1, 0.2, 0.3, 0.4, 0.5])
    ends = np.stack([speeds * 1.4, np.zeros(5), np.zeros(5)], axis=1)  # east, 1.4 s ahead
    trajs = Trajectories(np.stack([speeds, np.zeros(5), np.zeros(5)], axis=1),
                         ends[:, None, :], ends[:, None, :])
    s = c.score(trajs, np.ones(5, dtype=bool))
    end_centre = (np.floor((speeds * 1.4 + 1.5) / 0.05) + 0.5) * 0.05 - 1.5
    gap = np.maximum(0.625 - end_centre - np.hypot(0.16, 0.11), 0.0)  # to the first unknown
    allowed = speeds <= c.limit(gap) + 1e-6
    assert allowed.tolist() == [True, True, False, False, False]
    np.testing.assert_array_equal(s < 0, ~allowed)
    west = Trajectories(trajs.twists * [-1, 1, 1], -ends[:, None, :], -ends[:, None, :])
    assert (c.score(west, np.ones(5, dtype=bool)) == 0).all()  # away from it: full speed
    s = c.score(Trajectories(trajs.twists[2:], ends[2:, None], ends[2:, None]),
                np.ones(3, dtype=bool))
    assert s.tolist() == [0.0, -1.0, -1.0]  # none within the limit: the slowest may brake


def test_no_unknown_space_no_limit():
    c = UnknownSpeedCritic(0.15, 0.5, 0.5)
    c.prepare(context(local_with_unknown_east(10.0)))
    tw = np.array([[0.5, 0.0, 0.0]])
    end = np.array([[[0.7, 0.0, 0.0]]])
    assert c.score(Trajectories(tw, end, end), np.ones(1, dtype=bool)).tolist() == [0.0]


def dwa(critics):
    return DWAPlanner(DWAParams(
        max_vel_x=0.5, min_vel_x=-0.5, max_vel_y=0.5, min_vel_y=-0.5, max_vel_trans=0.5,
        min_vel_trans=0.05, max_vel_theta=1.5, min_vel_theta=0.3, acc_lim_x=2.0, acc_lim_y=2.0,
        acc_lim_theta=3.0, sim_time=1.2, stop_time_buffer=0.2, vx_samples=9, vy_samples=9,
        vth_samples=11, controller_frequency=10.0, forward_point_distance=0.0,
        critics=critics))


def drive(planner, x_unknown, goal_x):
    """Commands (n, 3) while accelerating from rest at (0, 0) towards (goal_x, 0)."""
    planner.set_plan(np.stack([np.linspace(0, goal_x, 20), np.zeros(20), np.zeros(20)], axis=1))
    cm = local_with_unknown_east(x_unknown)
    vel, out = np.zeros(3), []
    for _ in range(10):  # as fast as the dynamic window lets it
        res = planner.compute_velocity(cm, OCTAGON, 212, (0, 0, 0), vel)
        assert res.ok, res.reason
        vel = res.twist
        out.append(vel)
    return np.array(out), cm


def test_dwa_with_the_critic_slows_down_towards_unknown():
    base = ("Oscillation", "ObstacleFootprint", "PathDist", "GoalDist")
    limited = base[:2] + ("UnknownSpeed",) + base[2:]
    critic = UnknownSpeedCritic(0.15, 0.5, 0.5)
    r = np.hypot(0.16, 0.11)
    cmds, cm = drive(dwa(limited), 1.0, 0.9)  # unknown from x = 1 m, the goal just before
    iy, ix = np.nonzero(cm.data == NO_INFORMATION)
    ux, uy = cm.map_to_world(ix, iy)
    for twist in cmds:  # each command's pose 1.4 s ahead, its gap by brute force
        end = rollout(np.zeros(3), twist[None], 1.4, 28)[0, -1]
        cx, cy = cm.map_to_world(*cm.world_to_map(end[0], end[1])[:2])
        gap = max(float(np.min(np.hypot(ux - cx, uy - cy))) - r, 0.0)
        assert np.hypot(twist[0], twist[1]) <= critic.limit(gap) + 1e-6, (twist, gap)
    fast, _ = drive(dwa(base), 1.0, 0.9)
    speed = np.hypot(cmds[:, 0], cmds[:, 1])
    assert np.hypot(fast[:, 0], fast[:, 1]).max() > speed.max() + 0.05  # faster without it
    assert speed.max() > 0.2  # but it moves
    far, _ = drive(dwa(limited), 3.0, 1.4)
    assert np.hypot(far[:, 0], far[:, 1]).max() >= 0.49  # far from unknown: full speed

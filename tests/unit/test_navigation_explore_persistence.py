"""Goal persistence: driving towards a frontier the lidar sees into it and what is left of it
lies farther on; the approach follows it there instead of turning round for a frontier of
about the same score behind the robot (in the generated warehouses the robot turned back and
forth between two such frontiers, bench/explore_offline.py)."""
import numpy as np
from explore_worlds import RES, costmap_of

from omni_navigation.costmap import Costmap2D
from omni_navigation.explore import ExploreParams, Explorer, map_grid

LENGTH, WIDTH = 20.0, 1.6  # [m] an east-west corridor, its walls known all along


def corridor(west: float, east: float) -> np.ndarray:
    """The corridor's map (int8, rows from the south): the walls known, the floor known
    between x = west and x = east [m], unknown beyond: a frontier at each end."""
    n, m = int(round(LENGTH / RES)), int(round(WIDTH / RES))
    occ = np.full((m + 2, n), -1, dtype=np.int8)
    occ[[0, -1], :] = 100
    occ[1:-1, int(round(west / RES)):int(round(east / RES))] = 0
    return occ


def plan(ex: Explorer, occ: np.ndarray, x: float, t: float):
    pose = np.array([x, 1.0 * RES + WIDTH / 2.0, 0.0])
    return ex.plan(map_grid(occ, RES, 0.0, 0.0), costmap_of(occ), pose, t, t)


def test_the_approach_follows_its_frontier_when_the_lidar_sees_into_it():
    """At x = 10 m the east end (4.0 m) is nearer than the west one (4.1 m): the robot goes
    east. 0.4 m on the lidar has seen 1.2 m farther east, more than blacklist_radius: the
    east frontier is now 4.8 m away, the west one 4.5 m, 0.3 m of path nearer (0.9 of score,
    less than switch_margin 1). The robot keeps going east, to the new place of its frontier
    (before: its frontier counted as gone and the west end was chosen afresh)."""
    p = ExploreParams()
    ex = Explorer(p)
    first = plan(ex, corridor(5.9, 14.0), 10.0, 0.0)
    assert first.action == "goal" and first.goal[0] > 13.0, first
    d = plan(ex, corridor(5.9, 15.2), 10.4, 1.0)
    east, west = sorted((f for f in ex.frontiers if f.worth), key=lambda f: -f.centroid[0])
    assert 0.0 < east.cost - west.cost < p.switch_margin, (east.cost, west.cost)
    assert d.action == "goal" and d.reason == "the frontier moved", d
    assert d.goal[0] > 14.5, d.goal
    assert ex.approach is not None and ex.approach.goal[0] > 14.5


def test_a_frontier_behind_better_by_more_than_the_margin_is_still_chosen():
    """The same, but the lidar saw 2 m farther east: the west end is now 0.7 m of path nearer
    (2.1 of score): the switch rule turns the robot round."""
    ex = Explorer(ExploreParams())
    assert plan(ex, corridor(5.9, 14.0), 10.0, 0.0).goal[0] > 13.0
    d = plan(ex, corridor(5.9, 16.0), 10.4, 1.0)
    assert d.action == "goal" and d.goal[0] < 7.0, d


def test_a_path_costmap_that_does_not_cover_the_robot_is_waited_for_not_an_empty_map():
    """move_base's global costmap as first published (before its static layer has the map) is
    a small all-unknown grid round the origin: with the robot outside it, every frontier was
    unreachable, and two maps like that ended the exploration at its start. Now the explorer
    waits for a path costmap that covers the robot, then sends the goal it would have."""
    occ = corridor(5.9, 14.0)
    grid = map_grid(occ, RES, 0.0, 0.0)
    placeholder = Costmap2D(40, 40, RES, origin_x=-5.0, origin_y=-5.0, default_value=255)
    pose = np.array([10.0, 1.0 * RES + WIDTH / 2.0, 0.0])
    ex = Explorer(ExploreParams())
    for t in range(5):  # five maps, each with a new stamp
        d = ex.plan(grid, placeholder, pose, float(t), float(t))
        assert d.action == "wait" and "does not cover the robot" in d.reason, d
    assert ex.finished is None
    d = ex.plan(grid, costmap_of(occ), pose, 5.0, 5.0)
    assert d.action == "goal" and d.goal[0] > 13.0, d

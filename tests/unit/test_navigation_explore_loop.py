"""Frontier exploration's whole loop against a simulated 360-degree sensor in closed,
open-sided and unreachable worlds; the approaches and their progress."""

import numpy as np
from explore_worlds import RES, ROOMS, costmap_of, explore, occupancy, open_world, world
from scipy import ndimage

from omni_navigation.explore import ExploreParams, Explorer, classify, map_grid
from omni_navigation.explore.approaches import Approach, ApproachBook, is_open
from omni_navigation.explore.explorer import PROGRESS_STEP


def test_closed_world_is_explored_completely():
    truth = world(ROOMS, 10)
    ex, known, log = explore(truth, (1.0, 1.0))
    assert log[-1].action == "complete", [d.reason for d in log]
    free = ~truth
    assert np.count_nonzero(known[free] == 0) / np.count_nonzero(free) > 0.99
    assert ex.goals_sent <= 12
    assert ex.progress(0.0)["state"] == "complete"


def test_a_costmap_behind_the_map_does_not_end_exploration_early():
    """move_base's costmap two cycles behind the map: the cells up to every new frontier are
    still unknown in it; the map's knowledge fills them in, so exploring goes on to the end."""
    truth = world(ROOMS, 10)
    ex, known, log = explore(truth, (1.0, 1.0), lag=2)
    assert log[-1].action == "complete", [d.reason for d in log]
    free = ~truth
    assert np.count_nonzero(known[free] == 0) / np.count_nonzero(free) > 0.99


def test_open_side_is_not_chased_for_ever():
    """The open-sided room; the sensor reaches 4 m: exploring empty space stops some sensor
    ranges away from the room."""
    truth = open_world()
    ex, known, log = explore(truth, (14.0, 15.0), steps=150)
    assert log[-1].action == "complete"
    assert (known[273:327, 263:340] == 0).all()  # the room itself is mapped
    explored = np.count_nonzero(known == 0) / known.size
    assert explored < 0.6, explored  # and the empty world around it is not swept
    assert len(ex.book.outings) >= 2
    assert ex.goals_sent <= 25
    # every goal has a wall within the sensor range: the lidar and the SLAM keep one in view
    walls = ndimage.distance_transform_edt(~truth) * RES
    for d in log:
        if d.action == "goal":
            ix, iy = int(d.goal[0] / RES), int(d.goal[1] / RES)
            assert walls[iy, ix] <= ExploreParams().sensor_range + RES, (d.goal, walls[iy, ix])


def test_unreachable_goals_are_dropped_after_the_failed_approaches():
    """The robot never gets anywhere and move_base aborts each goal after 40 s (before the
    60 s progress timeout): each frontier is tried max_failed_approaches times."""
    truth = world(ROOMS, 10)
    params = ExploreParams(max_failed_approaches=2, progress_timeout=60.0)
    ex, known, log = explore(truth, (1.0, 1.0), params, steps=200, reach=False)
    assert log[-1].action == "complete", [d.reason for d in log][-5:]
    counts = [f.count for f in ex.book.failures]
    assert max(counts) == 2 and counts.count(1) == counts.count(2)  # every place twice


def test_a_goal_without_progress_is_dropped_at_once():
    """The robot never gets anywhere and move_base never gives up: each goal ends 35 s after
    it was sent (progress at the first cycle, then progress_timeout 30 s at 5 s cycles) and
    its place counts max_failed_approaches at once: no place is tried twice (explore_lite
    blacklists such a goal at once)."""
    truth = world(ROOMS, 10)
    params = ExploreParams(max_failed_approaches=2, progress_timeout=30.0)
    ex, known, log = explore(truth, (1.0, 1.0), params, steps=200, reach=False,
                             abort_after=None)
    assert log[-1].action == "complete", [d.reason for d in log][-5:]
    counts = [f.count for f in ex.book.failures]
    assert counts == [2] * 6, counts
    places = np.array([[f.x, f.y] for f in ex.book.failures])
    gaps = np.hypot(*(places[:, None, :] - places[None, :, :]).transpose(2, 0, 1))
    assert gaps[np.triu_indices(len(places), 1)].min() > params.blacklist_radius
    sent = [i * 5.0 for i, d in enumerate(log) if d.action == "goal"]
    assert sent[:3] == [0.0, 40.0, 80.0]  # ended at 40 s, 35 s after the last progress
    # 7 goals for 6 places: one approach was left for a better frontier (switch_margin)
    # when a failure split the frontier it was held back by; that one was no failure
    assert ex.goals_sent == 7


DETOUR = ["############",  # 0.25 m a character: the frontier is behind the wall, the way
          "#?????######",  # there goes east, through the gap and back west
          "#?????######",
          "#?????######",
          "#..........#",
          "#..........#",
          "#########..#",
          "#..........#",
          "#..........#",
          "############"]


def test_progress_is_measured_along_the_path():
    """Driving east to the gap the robot gets farther from the goal in a straight line, but
    its path there gets shorter: that is progress. Standing still from 30 s, the approach
    ends as "no progress" at 65 s (30 s after the last progress, at 5 s cycles), and on the
    next map its frontier is dropped (max_failed_approaches counted): exploring is over."""
    occ = np.kron(occupancy(DETOUR), np.ones((5, 5), dtype=np.int8))
    grid, cm = map_grid(occ, RES, 0.0, 0.0), costmap_of(occ)
    ex = Explorer(ExploreParams(progress_timeout=30.0))
    pose = np.array([0.9, 0.5, 0.0])
    d = ex.plan(grid, cm, pose, 0.0, 0.0)
    assert d.action == "goal" and abs(d.goal[0] - 0.875) <= RES and d.goal[1] > 1.0
    straight, to_go, t = [], [], 0.0
    while t < 30.0:
        t += 5.0
        pose = pose + [0.2, 0.0, 0.0]
        assert ex.plan(grid, cm, pose, t, t).action == "keep"
        straight.append(np.hypot(*(pose[:2] - ex.approach.goal)))
        to_go.append(ex.approach.best_distance)
    assert np.all(np.diff(straight) > 0.05), straight  # farther from the goal
    assert np.all(np.diff(to_go) < -PROGRESS_STEP), to_go  # yet closer along the path
    assert ex.approach.last_progress == 30.0
    actions = {}
    while t < 75.0:
        t += 5.0
        actions[t] = ex.plan(grid, cm, pose, t, t).action
    assert actions[60.0] == "keep" and actions[65.0] == "wait", actions
    assert [f.count for f in ex.book.failures] == [2]
    assert actions[75.0] == "complete", actions


def test_approach_progress_in_numbers():
    a = Approach(goal=np.zeros(2), anchor=np.zeros(2), started=0.0, last_progress=0.0)
    for to_go, now in ((5.0, 1.0), (4.95, 2.0), (4.85, 3.0), (np.inf, 4.0), (4.8, 5.0)):
        a.update_progress(to_go, now, 0.1)
    assert (a.best_distance, a.last_progress) == (4.85, 3.0)  # 4.95 and 4.8: not 0.1 closer
    a.new_goal([1.0, 2.0], np.array([1.0, 2.2]), 6.0)
    assert (a.best_distance, a.last_progress) == (np.inf, 6.0)
    assert a.goal.tolist() == [1.0, 2.0]


def open_at(rows, anchor, goal):
    occ = occupancy(rows)
    grid = map_grid(occ, 0.25, 0.0, 0.0)  # 0.25 m cells: 16 cells cover the sensor range
    return is_open(np.array(anchor), np.array(goal), grid, classify(grid, min_pocket=1), 4.0)


def test_an_open_frontier_has_nothing_beyond_it_within_the_sensor_range():
    room = ["##########..........",  # a room (x < 2.5 m) open to the east
            "#.........??????????",
            "#.........??????????",
            "#.........??????????",
            "##########??????????"]
    assert open_at(room, (2.4, 0.6), (2.0, 0.6))  # facing out of the open side
    assert not open_at(room, (0.4, 0.6), (0.8, 0.6))  # facing the west wall
    corridor_ = ["####################",  # a corridor whose walls run on past the frontier
                 "..........??????????",
                 "..........??????????",
                 "####################"]
    assert not open_at(corridor_, (2.4, 0.6), (2.0, 0.6))
    far = ["#..................?",  # the only wall behind the goal: still open
           "#..................?"]
    assert open_at(far, (4.6, 0.3), (4.2, 0.3))


def test_approaches_into_open_space_are_counted_along_the_way_out():
    book = ApproachBook(max_failed_approaches=2, blacklist_radius=0.5, sensor_range=4.0)
    book.went_out((10.0, 0.0), (9.6, 0.0))  # out to the east
    assert not book.open_exhausted((14.0, 0.0))  # one counted beyond it
    book.went_out((14.0, 0.0), (13.6, 0.0))  # the next frontier out: beyond, so it counts 2
    assert book.open_exhausted((15.0, 3.0)) and book.open_exhausted((21.0, 0.0))
    assert not book.open_exhausted((23.0, 0.0))  # beyond reach of both
    assert not book.open_exhausted((12.0, 4.0))  # beside the second, beyond the first only
    book.went_out((6.0, 0.0), (6.4, 0.0))  # the other way (a room wider than the range)
    assert int(book.outings[-1].count) == 1

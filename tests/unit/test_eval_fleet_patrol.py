"""omni_eval.fleet_patrol: the fleet's patrol orders against hand-written lists (and the
invariant that a lap is every waypoint once, ending on the start), the waypoint files it
writes read back by omni_common.waypoints, and the contact figures against counted examples."""
import math
from pathlib import Path

import pytest
import yaml

from omni_common.waypoints import load_waypoints
from omni_eval.fleet_patrol import (
    SPAWN,
    contact_episodes,
    contact_steps,
    counts_by_waypoint,
    fleet_plan,
    laps_done,
    patrol_order,
    waypoint_doc,
)

MAZE = Path(__file__).resolve().parents[2] / "worlds" / "maze.waypoints.yaml"


def test_patrol_order_forward_and_reversed():
    assert patrol_order(8, 7, False) == [0, 1, 2, 3, 4, 5, 6, 7]
    assert patrol_order(8, 7, True) == [6, 5, 4, 3, 2, 1, 0, 7]
    assert patrol_order(8, 3, False) == [4, 5, 6, 7, 0, 1, 2, 3]
    assert patrol_order(1, 0, True) == [0]


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_every_lap_visits_each_waypoint_once_and_ends_on_the_start(n):
    for start in range(n):
        for reverse in (False, True):
            order = patrol_order(n, start, reverse)
            assert sorted(order) == list(range(n))
            assert order[-1] == start
            steps = {(b - a) % n for a, b in zip([start, *order], order, strict=False)}
            assert steps == ({(n - 1) % n} if reverse else {1 % n})


def test_patrol_order_refuses_a_start_off_the_loop():
    with pytest.raises(ValueError, match="outside the loop of 8"):
        patrol_order(8, 8, False)


def test_fleet_plan_on_the_maze_loop():
    wps = load_waypoints(MAZE)
    plans = fleet_plan(wps, 3)
    assert [p.name for p in plans] == ["robot1", "robot2", "robot3"]
    assert plans[0].pose == SPAWN and plans[0].order == tuple(range(8))
    # robot2 on south_east (5, 0), reversed; robot3 on north_east, forward
    assert plans[1].pose == (5.0, 0.0, math.pi)
    assert plans[1].order == (6, 5, 4, 3, 2, 1, 0, 7) and plans[1].reverse
    assert plans[2].pose == pytest.approx((4.9, 7.7, -math.pi / 2))
    assert plans[2].order == (4, 5, 6, 7, 0, 1, 2, 3) and not plans[2].reverse
    starts = {p.pose[:2] for p in fleet_plan(wps, 4)}
    assert len(starts) == 4, "every robot spawns on a place of its own"
    with pytest.raises(ValueError, match="1..4"):
        fleet_plan(wps, 5)


def test_waypoint_doc_reads_back_in_the_new_order(tmp_path):
    wps = load_waypoints(MAZE)
    order = fleet_plan(wps, 2)[1].order
    path = tmp_path / "robot2.waypoints.yaml"
    path.write_text(yaml.safe_dump(waypoint_doc(wps, order), sort_keys=False))
    assert load_waypoints(path) == [wps[i] for i in order]


def test_counts_by_waypoint_maps_the_robots_indices_to_names():
    wps = load_waypoints(MAZE)
    plan = fleet_plan(wps, 2)[1]                  # visits 6, 5, 4, 3, 2, 1, 0, 7
    names = [w.name for w in wps]
    got = counts_by_waypoint(plan, [1, 0, 0, 0, 0, 0, 2, 1], names)
    assert got["east_middle_e"] == 1 and got["sw_corridor"] == 2 and got["south_east"] == 1
    assert sum(got.values()) == 4 and list(got) == names


def test_contact_steps_and_episodes():
    assert contact_steps({"robot1,robot2": 3}, {"robot1,robot2": 10, "robot1,robot3": 2}) == {
        "robot1,robot2": 7, "robot1,robot3": 2}
    events = [(10.0, "a"), (10.2, "a"), (10.6, "a"), (11.2, "a"), (10.1, "b")]
    # a: 10.0-10.6 (gaps 0.2, 0.4) one episode, 11.2 (0.6 later) a second; b: one
    assert contact_episodes(events) == {"a": 2, "b": 1}
    assert contact_episodes([]) == {}


def test_laps_done_counts_reached_and_skipped():
    assert not laps_done({}, 1)
    assert not laps_done({"total": 8, "reached": 7}, 1)
    assert laps_done({"total": 8, "reached": 6, "skipped": 2}, 1)
    assert not laps_done({"total": 8, "reached": 8}, 2)
    assert laps_done({"total": 8, "reached": 15, "skipped": 1}, 2)

"""explore's grids kept from whole messages and their ``_updates`` windows (LiveGrid): the grid
after updates equals the conversion of the whole latest grid, cell for cell; the planner's copy
is made again only after a change."""
import numpy as np
import pytest
import rospy

from omni_common.conversions import grid_to_msg, grid_update_msg
from omni_navigation.costmap.costs import costs_from_published
from omni_navigation.explore.conversions import LiveGrid
from omni_navigation.explore.frontiers import classes_of


def occupancy(rng, h=30, w=40):
    return rng.choice(np.array([-1, 0, 0, 0, 30, 70, 99, 100], dtype=np.int8), size=(h, w))


def msg(data, origin=(-1.0, -0.5, 0.0), stamp=1):
    return grid_to_msg(data, 0.05, origin, "map", rospy.Time(stamp))


@pytest.mark.parametrize("convert", [classes_of, costs_from_published])
def test_updates_and_whole_grids_give_the_latest_grid_converted(convert):
    rng = np.random.default_rng(4)
    live = LiveGrid(convert)
    a = occupancy(rng)
    live.full(msg(a))
    np.testing.assert_array_equal(live.grid.data, convert(a))
    first = live.snapshot()
    assert live.snapshot() is first  # nothing changed: the same copy
    b = a.copy()
    b[5:12, 20:31] = occupancy(rng, 7, 11)
    live.update(grid_update_msg(b[5:12, 20:31], 20, 5, "map", rospy.Time(2)))
    np.testing.assert_array_equal(live.grid.data, convert(b))
    assert live.stamp == 2.0
    second = live.snapshot()
    assert second is not first
    np.testing.assert_array_equal(first.data, convert(a))  # a copy handed out stays as it was
    c = b.copy()
    c[0, 0], c[29, 39] = 100, -1
    live.full(msg(c, stamp=3))  # same size and origin: only the cells that differ
    np.testing.assert_array_equal(live.grid.data, convert(c))
    assert (live.stamp, live.frame) == (3.0, "map")
    third = live.snapshot()
    live.full(msg(c.copy(), stamp=4))  # the same grid again
    assert live.snapshot() is third and live.stamp == 4.0
    grown = occupancy(rng, 35, 40)
    live.full(msg(grown, origin=(-1.0, -0.75, 0.0), stamp=5))  # grown: converted whole
    g = live.snapshot()
    assert (g.size_x, g.size_y, g.origin_y) == (40, 35, -0.75)
    np.testing.assert_array_equal(g.data, convert(grown))


def test_bad_updates_are_refused():
    live = LiveGrid(classes_of)
    up = grid_update_msg(np.zeros((2, 2), dtype=np.int8), 0, 0, "map", rospy.Time(1))
    with pytest.raises(ValueError, match="before any grid"):
        live.update(up)
    live.full(msg(np.zeros((4, 5), dtype=np.int8)))
    with pytest.raises(ValueError, match="does not fit"):
        live.update(grid_update_msg(np.zeros((2, 2), dtype=np.int8), 4, 0, "map",
                                    rospy.Time(1)))
    bad = grid_update_msg(np.zeros((2, 2), dtype=np.int8), 0, 0, "map", rospy.Time(1))
    bad.width = 3
    with pytest.raises(ValueError, match="carries"):
        live.update(bad)
    assert (live.grid.data == classes_of(np.zeros((4, 5), dtype=np.int8))).all()

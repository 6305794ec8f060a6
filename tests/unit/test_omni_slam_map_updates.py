"""slam_gmapping's map output: the whole map or the window of what changed (map_updates), and a
subscriber that applies the windows holds every map, cell for cell."""
import numpy as np
import rospy

from omni_common.conversions import grid_to_msg, grid_update_msg, with_update
from omni_slam.map_updates import MapUpdatePolicy


def room(h=50, w=70):
    occ = np.full((h, w), -1, dtype=np.int8)
    occ[5:45, 5:65] = 0
    occ[5, 5:65] = occ[44, 5:65] = 100
    occ[5:45, 5] = occ[5:45, 64] = 100
    return occ


def test_windows_then_every_nth_map_whole():
    policy = MapUpdatePolicy(full_every=3)
    a = room()
    out = policy.next(a, (-1.0, -1.0, 0.0))
    assert out.full and out.window is None  # the first map: whole, nothing to diff against
    b = a.copy()
    b[20:23, 30:34] = 100  # a box seen
    b[47, 10] = 0  # a cell revealed outside
    out = policy.next(b, (-1.0, -1.0, 0.0))
    assert not out.full and out.window == (10, 20, 34, 48)
    out = policy.next(b.copy(), (-1.0, -1.0, 0.0))
    assert not out.full and out.window is None  # nothing changed
    out = policy.next(b.copy(), (-1.0, -1.0, 0.0))
    assert out.full and out.window is None  # the third since the last whole one
    grown = np.full((60, 70), -1, dtype=np.int8)
    grown[10:] = b
    out = policy.next(grown, (-1.0, -1.5, 0.0))
    assert out.full and out.window is None  # new size and origin: whole at once
    policy.reset()
    assert policy.next(grown.copy(), (-1.0, -1.5, 0.0)).full


def test_defaults_send_every_map_whole_and_updates_off_sends_no_window():
    a, b = room(), room()
    b[10, 10] = 100
    policy = MapUpdatePolicy()  # full_every 1: every map whole, as slam_gmapping
    policy.next(a, (0.0, 0.0, 0.0))
    out = policy.next(b, (0.0, 0.0, 0.0))
    assert out.full and out.window == (10, 10, 11, 11)
    off = MapUpdatePolicy(full_every=5, updates=False)
    off.next(a, (0.0, 0.0, 0.0))
    out = off.next(b, (0.0, 0.0, 0.0))
    assert out.full and out.window is None


def test_subscriber_applying_windows_holds_each_map():
    """Maps that grow, get a wall, then shift by one cell (the best particle changed): the
    whole first map plus the update messages give each later map exactly."""
    rng = np.random.default_rng(2)
    maps = [room()]
    for k in range(6):
        m = maps[-1].copy()
        y, x = rng.integers(6, 40), rng.integers(6, 55)
        m[y:y + 3, x:x + 8] = 100 if k % 2 else 0
        maps.append(m)
    maps.append(np.roll(maps[-1], 1, axis=1))  # the whole map shifted: a window of ~all of it
    policy = MapUpdatePolicy(full_every=100)
    held = None
    sizes = []
    for k, m in enumerate(maps):
        stamp = rospy.Time(k + 1)
        out = policy.next(m, (0.0, 0.0, 0.0))
        if out.full:
            held = grid_to_msg(m, 0.05, (0.0, 0.0, 0.0), "map", stamp)
        elif out.window is not None:
            x0, y0, x1, y1 = out.window
            held = with_update(held, grid_update_msg(m[y0:y1, x0:x1], x0, y0, "map", stamp))
            sizes.append((x1 - x0) * (y1 - y0))
        np.testing.assert_array_equal(np.asarray(held.data).reshape(m.shape), m)
    assert len(sizes) >= 4
    assert max(sizes[:-1]) <= 3 * 8 * 4 and sizes[-1] > 0.5 * maps[0].size

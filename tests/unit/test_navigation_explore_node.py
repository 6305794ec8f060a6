"""Frontier exploration's parameters and its node's side: the documented defaults, the rviz
markers and progress message, the costmap updates written into the full grid."""
import math

import numpy as np
import pytest
from explore_worlds import RES, corridor

from omni_navigation.explore import ExploreParams, classify, find_frontiers, map_grid


def test_params_name_the_bad_one():
    with pytest.raises(ValueError, match="planner_frequency"):
        ExploreParams(planner_frequency=0.0).validate()
    with pytest.raises(ValueError, match="max_failed_approaches"):
        ExploreParams(max_failed_approaches=0).validate()


def test_the_node_documents_every_parameter_with_its_default():
    # the generated ROS API block in docs/exploration.md (the node's docstring points to it)
    import dataclasses
    import re

    from omni_common.api_docs import REPO, block_in

    block = block_in((REPO / "docs/exploration.md").read_text(encoding="utf-8"), "explore")
    documented = dict(re.findall(r"^\| `~(\w+)` \| [^|]+ \| `([^`]*)` \|", block, re.M))
    for f in dataclasses.fields(ExploreParams):
        assert f.name in documented, f"~{f.name} is not in explore's ROS API block"
        shown = documented[f.name]
        if isinstance(f.default, bool):
            assert shown == str(f.default).lower(), f.name
        elif isinstance(f.default, (int, float)):
            assert float(shown) == pytest.approx(f.default), f.name
        elif isinstance(f.default, tuple):
            assert shown == str(list(f.default)), f.name
        else:
            assert shown.strip("'") == f.default, f.name


def test_markers_show_every_frontier_where_it_is():
    from visualization_msgs.msg import Marker

    from omni_navigation.explore.conversions import frontier_markers, progress_msg
    grid = map_grid(corridor(), RES, -1.0, 2.0)
    classes = classify(grid)
    _, fronts = find_frontiers(grid, classes)
    fronts[0].goal = np.array([0.5, 2.6])
    dropped = find_frontiers(grid, classes)[1][0]
    dropped.dropped = "no gain"
    msg = frontier_markers([fronts[0], dropped], grid, [0.5, 2.6], "map", None)
    kinds = [(m.ns, m.type) for m in msg.markers]
    assert kinds[0] == ("", 0) and msg.markers[0].action == Marker.DELETEALL
    assert ("frontiers", Marker.POINTS) in kinds and ("dropped: no gain", Marker.POINTS) in kinds
    assert ("goals", Marker.SPHERE) in kinds and ("current goal", Marker.SPHERE) in kinds
    pts = next(m for m in msg.markers if m.ns == "frontiers").points
    assert len(pts) == len(fronts[0].cells)
    assert min(p.x for p in pts) == pytest.approx(-1.0 + 39.5 * RES)  # cell centres, world
    square = np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]])
    line = frontier_markers([], grid, None, "map", None, square).markers[-1]
    assert (line.ns, line.type) == ("boundary", Marker.LINE_STRIP)
    assert [(p.x, p.y) for p in line.points] == [(0, 0), (2, 0), (2, 1), (0, 0)]  # closed
    import json
    assert json.loads(progress_msg({"eta_s": math.inf, "rate_m2_s": 0.123456,
                                    "state": "exploring"}).data) == {
        "eta_s": None, "rate_m2_s": 0.123, "state": "exploring"}


def test_costmap_updates_are_written_into_the_full_grid():
    """costmap_2d sends the full costmap only when its geometry changes: the node applies
    costmap_updates (the explorer once planned on the first, nearly empty, costmap)."""
    import rospy
    from map_msgs.msg import OccupancyGridUpdate
    from nav_msgs.msg import OccupancyGrid

    from omni_common.conversions import with_update
    full = OccupancyGrid()
    full.header.frame_id = "map"
    full.info.width, full.info.height, full.info.resolution = 4, 3, 0.5
    full.info.origin.orientation.w = 1.0
    full.data = [0] * 12
    up = OccupancyGridUpdate(x=1, y=1, width=2, height=2, data=[100, 99, -1, 50])
    up.header.stamp = rospy.Time(7)
    out = with_update(full, up)
    grid = np.asarray(out.data, dtype=np.int8).reshape(3, 4)
    assert grid.tolist() == [[0, 0, 0, 0], [0, 100, 99, 0], [0, -1, 50, 0]]
    assert out.header.frame_id == "map" and out.header.stamp == rospy.Time(7)
    assert list(full.data) == [0] * 12  # the message it came from is left as it was
    with pytest.raises(ValueError, match="does not fit"):
        with_update(full, OccupancyGridUpdate(x=3, y=0, width=2, height=1, data=[0, 0]))

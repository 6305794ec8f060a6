"""costmap_2d core: inflation by hand, clearing, rolling window, parameter styles."""
import math

import numpy as np
import pytest

from omni_navigation.costmap import (
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
    InflationLayer,
    InflationLayerParams,
    LayeredCostmap,
    Observation,
    ObstacleLayer,
    ObstacleLayerParams,
    StaticLayer,
    build_costmap,
)
from omni_navigation.costmap.costs import occupancy_from_costs
from omni_navigation.costmap.footprint import (
    circumscribed_radius,
    footprint_from_radius,
    inscribed_radius,
)


def ascii_grid(data):
    sym = {0: ".", 253: "i", 254: "#", 255: "?"}
    return "\n".join("".join(sym.get(int(v), "+") for v in row) for row in data[::-1])


def occupancy_from_ascii(rows):
    """'#' occupied (100), '.' free (0), '?' unknown (-1); first row = top (largest y)."""
    val = {"#": 100, ".": 0, "?": -1}
    return np.array([[val[c] for c in row] for row in rows[::-1]], dtype=np.int8)


def test_inflation_hand_computed():
    """One lethal cell; inscribed 0.1 m, factor 3, radius 0.3 m, res 0.05: costs by hand."""
    lc = LayeredCostmap(0.05, 21, 21)
    obst = ObstacleLayer(ObstacleLayerParams(footprint_clearing_enabled=False))
    lc.add_layer(obst, "obstacle_layer")
    lc.add_layer(InflationLayer(InflationLayerParams(inflation_radius=0.3,
                                                     cost_scaling_factor=3.0)), "inflation")
    lc.set_footprint(np.array([[0.1, 0.1], [-0.1, 0.1], [-0.1, -0.1], [0.1, -0.1]]))
    assert lc.inscribed_radius == pytest.approx(0.1)
    obst.add_observation("s", Observation(origin=(0.025, 0.025), points=np.array([[0.525,
                                                                                   0.525]]),
                                          obstacle_range=2.0, marking=True, clearing=False))
    lc.update_map(0.0, 0.0, 0.0)
    d = lc.master.data
    assert d[10, 10] == LETHAL_OBSTACLE, ascii_grid(d)
    for (dx, dy) in [(1, 0), (2, 0), (1, 1), (3, 0), (2, 2), (4, 0), (3, 3), (6, 0), (5, 4),
                     (7, 0)]:
        dist = math.hypot(dx, dy) * 0.05
        if dist <= 0.1:
            want = INSCRIBED_INFLATED_OBSTACLE
        elif math.hypot(dx, dy) <= 6:
            want = int(252 * math.exp(-3.0 * (dist - 0.1)))
        else:
            want = 0
        assert d[10 + dy, 10 + dx] == want, (dx, dy, ascii_grid(d))
        assert d[10 - dx, 10 - dy] == want


def test_obstacle_layer_clears_along_ray_and_marks_hit():
    lc = LayeredCostmap(0.1, 20, 10)
    obst = ObstacleLayer(ObstacleLayerParams(footprint_clearing_enabled=False))
    lc.add_layer(obst, "obstacle_layer")
    obst.grid.data[5, 8] = LETHAL_OBSTACLE  # a stale obstacle on the beam
    obst.add_observation("s", Observation(origin=(0.25, 0.55), points=np.array([[1.55, 0.55],
                                                                                [1.85, 0.95]]),
                                          obstacle_range=1.5, raytrace_range=3.0, marking=True,
                                          clearing=True))
    lc.update_map(0, 0, 0)
    d = lc.master.data
    assert d[5, 8] == FREE_SPACE, ascii_grid(d)
    assert d[5, 15] == LETHAL_OBSTACLE, ascii_grid(d)
    assert d[9, 18] == FREE_SPACE, "beyond obstacle_range: not marked"


def test_obstacle_layer_ray_off_grid_is_clipped():
    lc = LayeredCostmap(0.1, 10, 10)
    obst = ObstacleLayer(ObstacleLayerParams(footprint_clearing_enabled=False))
    lc.add_layer(obst, "obstacle_layer")
    obst.grid.data[5, 9] = LETHAL_OBSTACLE
    obst.add_observation("s", Observation(origin=(0.55, 0.55), points=np.array([[3.0, 0.55]]),
                                          raytrace_range=5.0, marking=False, clearing=True))
    lc.update_map(0, 0, 0)
    assert lc.master.data[5, 9] == FREE_SPACE


def test_rolling_window_keeps_world_cells():
    g = Costmap2D(10, 10, 0.5, 0.0, 0.0, NO_INFORMATION)
    g.data[4, 6] = LETHAL_OBSTACLE  # world centre (3.25, 2.25)
    g.update_origin(1.2, -0.7)  # snapped to (1.0, -1.0): shift +2, -2 cells
    assert (g.origin_x, g.origin_y) == (1.0, -1.0)
    assert g.cost_at(3.25, 2.25) == LETHAL_OBSTACLE
    assert g.data[6, 4] == LETHAL_OBSTACLE
    assert int((g.data == LETHAL_OBSTACLE).sum()) == 1
    assert (g.data[:, 8:] == NO_INFORMATION).all() and (g.data[:2] == NO_INFORMATION).all()


def test_layered_rolling_window_follows_robot():
    params, lc = build_costmap({"rolling_window": True, "width": 3, "height": 3,
                                "resolution": 0.05, "robot_radius": 0.1,
                                "observation_sources": "scan",
                                "scan": {"data_type": "LaserScan", "marking": True}})
    lc.update_map(5.0, -2.0, 0.0)
    assert lc.master.origin_x == pytest.approx(3.5)
    assert lc.master.origin_y == pytest.approx(-3.5)
    lc.layer("obstacle_layer").add_observation("scan", Observation(
        origin=(5.0, -2.0), points=np.array([[5.82, -2.0]]), obstacle_range=2.5))
    lc.update_map(5.0, -2.0, 0.0)
    lc.update_map(5.5, -2.0, 0.0)
    assert lc.master.cost_at(5.82, -2.0) == LETHAL_OBSTACLE


def test_static_layer_and_inflation_ascii_map():
    rows = ["#########",
            "#.......#",
            "#...#...#",
            "#.......#",
            "#########"]
    params, lc = build_costmap({"static_map": True, "robot_radius": 0.05,
                                "footprint_padding": 0.0, "inflation_radius": 0.1,
                                "cost_scaling_factor": 1.0})
    lc.layer("static_layer").set_map(occupancy_from_ascii(rows), 0.1, -0.45, -0.25)
    lc.update_map(0, 0, 0)
    d = lc.master.data
    assert d.shape == (5, 9)
    assert d[2, 4] == LETHAL_OBSTACLE and d[2, 2] == FREE_SPACE, ascii_grid(d)
    # neighbours of the centre post at 0.1 m: inflated with 252 exp(-(0.1 - r_in))
    want = int(252 * math.exp(-1.0 * (0.1 - lc.inscribed_radius)))
    assert d[2, 3] == want and d[1, 4] == max(want, 0), ascii_grid(d)


def test_plugin_style_matches_pre_plugin_style():
    common = {"obstacle_range": 3.0, "raytrace_range": 3.5, "robot_radius": 0.09,
              "inflation_radius": 1.0, "cost_scaling_factor": 3.0, "observation_sources": "scan",
              "scan": {"sensor_frame": "sensor_lidar", "data_type": "LaserScan",
                       "topic": "scan", "marking": True, "clearing": True}}
    old = dict(common, static_map=True)
    new = {"robot_radius": 0.09,
           "plugins": [{"name": "static", "type": "costmap_2d::StaticLayer"},
                       {"name": "obst", "type": "costmap_2d::ObstacleLayer"},
                       {"name": "infl", "type": "costmap_2d::InflationLayer"}],
           "obst": {"obstacle_range": 3.0, "raytrace_range": 3.5,
                    "observation_sources": "scan", "scan": common["scan"]},
           "infl": {"inflation_radius": 1.0, "cost_scaling_factor": 3.0}}
    occ = occupancy_from_ascii(["#....", ".....", "..#..", "....?"])
    grids = []
    for d in (old, new):
        _, lc = build_costmap(d)
        kinds = [type(layer).__name__ for layer in lc.layers]
        assert kinds == ["StaticLayer", "ObstacleLayer", "InflationLayer"]
        lc.layers[0].set_map(occ, 0.05, 0, 0)
        lc.update_map(0, 0, 0)
        src = lc.layers[1].params.observation_sources[0]
        assert (src.obstacle_range, src.raytrace_range, src.sensor_frame) == (3.0, 3.5,
                                                                              "sensor_lidar")
        grids.append(lc.master.data.copy())
    np.testing.assert_array_equal(grids[0], grids[1])
    # as costmap_2d: an obstacle layer that does not track unknown space (its default) writes
    # FREE over the static layer's unknown cells (updateWithMax)
    assert (grids[0] != NO_INFORMATION).all()


def test_bad_parameters_name_the_field():
    with pytest.raises(ValueError, match="inflation_radius"):
        build_costmap({"inflation_radius": -1.0})
    with pytest.raises(ValueError, match=r"unknown costmap layer plugin 'foo::Bar' \(known: "
                       r"costmap_2d::StaticLayer, costmap_2d::ObstacleLayer, "):
        build_costmap({"plugins": [{"name": "x", "type": "foo::Bar"}]})
    with pytest.raises(ValueError, match="resolution"):
        build_costmap({"resolution": 0.0})


def test_footprint_radii_and_publisher_values():
    sq = np.array([[0.16, 0.11], [0.11, 0.16], [-0.11, 0.16], [-0.16, 0.11], [-0.16, -0.11],
                   [-0.11, -0.16], [0.11, -0.16], [0.16, -0.11]])
    assert inscribed_radius(sq) == pytest.approx(0.16)
    assert circumscribed_radius(sq) == pytest.approx(math.hypot(0.16, 0.11))
    assert circumscribed_radius(footprint_from_radius(0.2)) == pytest.approx(0.2)
    occ = occupancy_from_costs(np.array([0, 1, 128, 252, 253, 254, 255], dtype=np.uint8))
    assert occ.tolist() == [0, 1, 1 + 97 * 127 // 251, 1 + 97 * 251 // 251, 99, 100, -1]


def test_static_layer_in_rolling_window_samples_map():
    _, lc = build_costmap({"rolling_window": True, "width": 1.0, "height": 1.0,
                           "resolution": 0.1, "robot_radius": 0.05, "inflation_radius": 0.0,
                           "plugins": [{"name": "s", "type": "costmap_2d::StaticLayer"}]})
    static = lc.layer("s")
    assert isinstance(static, StaticLayer)
    occ = np.zeros((40, 40), dtype=np.int8)
    occ[25, 22] = 100  # map cell centre (2.25, 2.55)
    static.set_map(occ, 0.1, 0.0, 0.0)
    lc.update_map(2.0, 2.3, 0.0)
    assert lc.master.cost_at(2.25, 2.55) == LETHAL_OBSTACLE
    assert int((lc.master.data == LETHAL_OBSTACLE).sum()) == 1


def test_observation_persistence_and_stale_sources():
    """observation_persistence 0 keeps the latest observation (re-applied every update);
    1.0 s keeps those of the last second; expected_update_rate 0.5 s makes a silent source
    stale (0 never does)."""
    _, lc = build_costmap({"width": 2.0, "height": 1.0, "resolution": 0.1, "robot_radius": 0.05,
                           "footprint_padding": 0.0, "inflation_radius": 0.0,
                           "observation_sources": "a b",
                           "a": {"data_type": "LaserScan", "observation_persistence": 1.0,
                                 "expected_update_rate": 0.5},
                           "b": {"data_type": "LaserScan"}})
    layer = lc.layer("obstacle_layer")
    layer.activate(0.0)

    def obs(x, t):
        return Observation((0.05, 0.05), np.array([[x, 0.55]]), obstacle_range=3.0, stamp=t)

    layer.add_observation("a", obs(0.55, 0.0), 0.0)
    layer.add_observation("a", obs(1.05, 0.5), 0.5)
    layer.add_observation("b", obs(1.55, 0.0), 0.0)
    layer.add_observation("b", obs(1.85, 0.5), 0.5)
    assert [o.points[0, 0] for o in layer.observations] == [0.55, 1.05, 1.85]
    layer.add_observation("a", obs(1.25, 1.2), 1.2)  # 1.2 - 0.0 > 1.0: the first one goes
    assert [o.points[0, 0] for o in layer.buffers["a"].observations] == [1.05, 1.25]
    assert layer.stale_sources(1.6) == []
    assert layer.stale_sources(1.9) == ["a"]
    assert layer.stale_sources(0.3) == []  # time went back: current
    layer.grid.reset()
    lc.update_map(0.0, 0.0, 0.0)  # the buffered observations mark again
    marked = sorted(round(float(x), 2) for x in lc.master.map_to_world(
        np.nonzero(lc.master.data == LETHAL_OBSTACLE)[1], 0)[0])
    assert marked == [1.05, 1.25, 1.85]


def test_static_layer_map_updates_and_clearing():
    params, lc = build_costmap({"static_map": True, "robot_radius": 0.05,
                                "footprint_padding": 0.0, "inflation_radius": 0.0})
    static = lc.layer("static_layer")
    static.set_map(occupancy_from_ascii(["......", "......", "......"]), 0.1, 0.0, 0.0)
    lc.update_map(0, 0, 0)
    static.update_region(2, 1, np.array([[100, 100], [0, -1]], dtype=np.int8))
    lc.update_map(0, 0, 0)
    d = lc.master.data  # rows 1 and 2 of the map: lethal lethal / free unknown
    assert d[1, 2] == d[1, 3] == LETHAL_OBSTACLE and d[2, 2] == FREE_SPACE, ascii_grid(d)
    assert int((d == LETHAL_OBSTACLE).sum()) == 2, ascii_grid(d)
    assert static.map.data[2, 3] == NO_INFORMATION
    with pytest.raises(ValueError, match="does not fit"):
        static.update_region(5, 0, np.zeros((1, 2), dtype=np.int8))
    static.clear_area(0.25, 0.15, 0.2)  # keep only the cells around (0.25, 0.15)
    lc.update_map(0, 0, 0)
    assert static.map.data[1, 2] == LETHAL_OBSTACLE and static.map.data[1, 3] == NO_INFORMATION
    assert lc.master.data[1, 2] == LETHAL_OBSTACLE and lc.master.data[1, 3] == FREE_SPACE

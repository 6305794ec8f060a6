"""dynamic_reconfigure reaches the cores: the new frozen parameters are used from the next cycle
(DWA's velocity limits, an inflation layer's radius over the whole map, AMCL's models, the SLAM's
matcher), and what must stay (the plan, the particles, the maps) stays."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
from test_navigation_costmap import occupancy_from_ascii

from omni_navigation.amcl.localizer import Localizer
from omni_navigation.amcl.map_model import OccupancyMap
from omni_navigation.amcl.motion_models import make_motion_model
from omni_navigation.amcl.params import AmclParams
from omni_navigation.amcl.sensor_models import BeamModel, LikelihoodFieldModel
from omni_navigation.costmap import build_costmap
from omni_navigation.dwa import DWAParams, DWAPlanner
from omni_navigation.reconfigure import DWA_PLANNER, INFLATION_LAYER
from omni_slam.filter.rbpf import GridSlamProcessor
from omni_slam.params import GMappingParams


def open_local_costmap():
    _, lc = build_costmap({"rolling_window": True, "width": 3, "height": 3, "resolution": 0.05,
                           "robot_radius": 0.15, "inflation_radius": 0.3,
                           "observation_sources": "s", "s": {"data_type": "LaserScan"}})
    lc.update_map(0, 0, 0)
    return lc


def test_dwa_speed_follows_a_new_max_and_keeps_its_plan():
    lc = open_local_costmap()
    params = DWAParams(max_vel_x=0.5, max_vel_trans=0.5, vx_samples=11, vy_samples=1,
                       max_vel_y=0.0, min_vel_y=0.0, use_dwa=False)
    dwa = DWAPlanner(params)
    plan = np.stack([np.linspace(0, 2.0, 41), np.zeros(41), np.zeros(41)], axis=1)
    dwa.set_plan(plan)
    fast = dwa.compute_velocity(lc.master, lc.footprint, 200, (0, 0, 0), (0.5, 0, 0))
    assert fast.ok and fast.twist[0] > 0.45, fast.twist
    slow = DWA_PLANNER.apply(params, {**DWA_PLANNER.values(params), "max_vel_x": 0.2,
                                      "max_vel_trans": 0.2})
    dwa.reconfigure(slow)
    assert dwa.plan is not None and np.array_equal(dwa.plan, plan)
    res = dwa.compute_velocity(lc.master, lc.footprint, 200, (0, 0, 0), (0.5, 0, 0))
    assert res.ok and 0.15 < math.hypot(res.twist[0], res.twist[1]) <= 0.2 + 1e-9, res.twist


def test_inflation_radius_change_reaches_the_whole_map_at_the_next_update():
    rows = ["##########",
            "#........#",
            "#...##...#",
            "#........#",
            "##########"]
    _, lc = build_costmap({"robot_radius": 0.05, "footprint_padding": 0.0, "plugins": [
        {"name": "static_layer", "type": "costmap_2d::StaticLayer"},
        {"name": "inflation_layer", "type": "costmap_2d::InflationLayer"}],
        "inflation_layer": {"inflation_radius": 0.3, "cost_scaling_factor": 1.0}})
    lc.layer("static_layer").set_map(occupancy_from_ascii(rows), 0.1, -0.5, -0.25)
    lc.update_map(0, 0, 0)
    inflated = int(np.count_nonzero((lc.master.data > 0) & (lc.master.data < 254)))
    lc.update_map(0, 0, 0)  # nothing changed: the static layer's bounds are empty
    assert lc.last_bounds[2] <= lc.last_bounds[0]
    layer = lc.layer("inflation_layer")
    layer.reconfigure(INFLATION_LAYER.apply(layer.params, {"inflation_radius": 0.1}))
    lc.update_map(0, 0, 0)
    assert lc.last_bounds == (0, 0, 10, 5)
    fewer = int(np.count_nonzero((lc.master.data > 0) & (lc.master.data < 254)))
    assert 0 < fewer < inflated, (fewer, inflated)
    layer.reconfigure(dataclasses.replace(layer.params, enabled=False))
    lc.update_map(0, 0, 0)
    assert not np.any((lc.master.data > 0) & (lc.master.data < 254))


def test_amcl_models_change_and_the_particles_stay():
    grid = np.zeros((40, 40), dtype=np.int8)
    grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = 100
    occ = OccupancyMap(grid, 0.05, (0.0, 0.0))
    loc = Localizer(AmclParams(max_particles=500, odom_model_type="diff"), occ,
                    np.random.default_rng(0))
    poses = loc.pf.poses.copy()
    assert isinstance(loc.laser_model, LikelihoodFieldModel)
    new = dataclasses.replace(loc.params, odom_model_type="omni", max_particles=300,
                              laser_model_type="beam", odom_alpha1=0.5)
    loc.reconfigure(new)
    assert isinstance(loc.motion_model, type(make_motion_model("omni", new.alphas)))
    assert not isinstance(loc.motion_model, type(make_motion_model("diff", new.alphas)))
    assert loc.pf.max_particles == 300 and np.array_equal(loc.pf.poses, poses)
    assert isinstance(loc.laser_model, BeamModel)
    assert loc.params is new


def test_slam_matcher_and_gating_change_the_maps_stay():
    p = GMappingParams.flat(particles=3, xmin=-2, ymin=-2, xmax=2, ymax=2, maxRange=4.0,
                            maxUrange=3.0).filter
    angles = np.linspace(-math.pi, math.pi, 90, endpoint=False)
    gsp = GridSlamProcessor(p, angles, np.random.default_rng(0))
    maps = gsp.maps
    new = dataclasses.replace(p, sigma=0.1, linearUpdate=0.2, srr=0.3)
    gsp.reconfigure(new)
    assert gsp.params is not p and gsp.params == new and gsp.maps is maps
    assert gsp.matcher.sigma == 0.1 and gsp.motion.srr == 0.3

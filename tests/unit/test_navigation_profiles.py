"""Both parameter profiles load into move_base's namespaces as navigation.launch loads them."""
from pathlib import Path

import pytest
import yaml

from omni_navigation.costmap import build_costmap
from omni_navigation.move_base.config import read_config

CONFIG = Path(__file__).resolve().parents[2] / "omni_navigation" / "config"


LOCAL_PLANNERS = {"dwa": "dwa_local_planner/DWAPlannerROS",
                  "trajectory": "base_local_planner/TrajectoryPlannerROS"}


def private_namespace(profile: str, local_planner: str | None = "dwa") -> dict:
    """The parameter tree under /move_base after navigation.launch's rosparam loads
    (local_planner None: no base_local_planner parameter at all)."""
    base = CONFIG / profile
    common = yaml.safe_load((base / "costmap_common_params.yaml").read_text())
    ns = {"global_costmap": dict(common), "local_costmap": dict(common)}
    files = ["local_costmap_params", "global_costmap_params", "move_base_params",
             "dwa_local_planner_params"]
    if local_planner != "dwa" or profile != "report":
        files.append("base_local_planner_params")
    for name in files:
        for key, value in yaml.safe_load((base / f"{name}.yaml").read_text()).items():
            if isinstance(value, dict) and isinstance(ns.get(key), dict):
                ns[key].update(value)
            else:
                ns[key] = value
    if local_planner is None:
        ns.pop("base_local_planner", None)
    else:
        ns["base_local_planner"] = LOCAL_PLANNERS[local_planner]
    return ns


def test_report_profile_values_verbatim():
    ns = private_namespace("report")
    cfg = read_config(ns)
    d, mb = cfg.dwa, cfg.move_base
    assert (d.max_vel_x, d.min_vel_x, d.max_vel_y, d.min_vel_y) == (0.5, -0.5, 0.0, 0.0)
    assert (d.max_vel_trans, d.min_vel_trans, d.max_vel_theta, d.min_vel_theta) == \
        (0.5, 0.13, 1.0, 0.2)
    assert (d.acc_lim_x, d.acc_lim_y, d.acc_lim_theta) == (2.5, 0.0, 3.2)
    assert (d.xy_goal_tolerance, d.yaw_goal_tolerance, d.latch_xy_goal_tolerance) == \
        (0.05, 0.17, False)
    assert (d.sim_time, d.vx_samples, d.vy_samples, d.vth_samples) == (1.0, 20, 0, 40)
    assert (d.path_distance_bias, d.goal_distance_bias, d.occdist_scale) == (64.0, 24.0, 0.02)
    assert (d.forward_point_distance, d.stop_time_buffer, d.scaling_speed,
            d.max_scaling_factor, d.oscillation_reset_dist) == (0.325, 0.2, 0.25, 0.2, 0.05)
    assert d.publish_traj_pc and d.publish_cost_grid_pc and d.controller_frequency == 10.0
    assert (mb.controller_frequency, mb.planner_patience, mb.controller_patience,
            mb.conservative_reset_dist, mb.planner_frequency, mb.oscillation_timeout,
            mb.oscillation_distance, mb.shutdown_costmaps) == (10.0, 5.0, 15.0, 3.0, 5.0, 10.0,
                                                               0.2, False)
    assert mb.planner_name == "NavfnROS" and cfg.planner.cost_factor == 0.8
    gp, glc = build_costmap(ns["global_costmap"])
    lp, llc = build_costmap(ns["local_costmap"])
    assert (gp.global_frame, gp.robot_base_frame, gp.update_frequency, gp.transform_tolerance) \
        == ("map", "base_footprint", 10.0, 0.5)
    assert [type(la).__name__ for la in glc.layers] == ["StaticLayer", "ObstacleLayer",
                                                        "InflationLayer"]
    assert (lp.global_frame, lp.rolling_window, lp.width, lp.height, lp.resolution) == \
        ("odom", True, 3.0, 3.0, 0.05)
    assert [type(la).__name__ for la in llc.layers] == ["ObstacleLayer", "InflationLayer"]
    src = llc.layers[0].params.observation_sources[0]
    assert (src.sensor_frame, src.obstacle_range, src.raytrace_range) == ("sensor_lidar", 3.0,
                                                                          3.5)
    infl = llc.layers[1].params
    assert (infl.inflation_radius, infl.cost_scaling_factor) == (1.0, 3.0)
    assert glc.circumscribed_radius == pytest.approx(0.1)  # robot_radius 0.09 + padding 0.01


def test_omni_profile_is_holonomic_with_the_real_footprint():
    ns = private_namespace("omni")
    cfg = read_config(ns)
    assert cfg.dwa.vy_samples > 1 and cfg.dwa.max_vel_y > 0 > cfg.dwa.min_vel_y
    assert cfg.move_base.planner_name == "GlobalPlanner" and not cfg.planner.use_dijkstra
    for name in ("global_costmap", "local_costmap"):
        _, lc = build_costmap(ns[name])
        assert lc.inscribed_radius == pytest.approx(0.16)
        assert 0.18 < lc.circumscribed_radius < 0.2
        obstacle = [la for la in lc.layers if type(la).__name__ == "ObstacleLayer"][0]
        assert obstacle.params.observation_sources[0].sensor_frame == "sensor_lidar"


def test_omni_footprint_is_omni_descriptions_and_encloses_the_robot():
    from matplotlib.path import Path as Polygon

    from omni_description.geometry import load_geometry
    geometry = load_geometry()
    common = yaml.safe_load((CONFIG / "omni" / "costmap_common_params.yaml").read_text())
    assert [tuple(p) for p in common["footprint"]] == list(geometry.footprint)
    inside = Polygon(geometry.footprint).contains_points(geometry.outline(0.005))
    assert inside.all()


def test_report_trajectory_planner_file_loads_unchanged():
    """The report's base_local_planner_params.yaml, as written, drives TrajectoryPlannerROS;
    without a base_local_planner parameter move_base runs it, as ROS's default."""
    for local in ("trajectory", None):
        cfg = read_config(private_namespace("report", local))
        assert cfg.local_kind == "trajectory"
        t = cfg.local
        assert (t.max_vel_x, t.min_vel_x, t.max_vel_theta, t.min_vel_theta,
                t.min_in_place_vel_theta) == (0.18, 0.08, 1.0, -1.0, 1.0)
        assert (t.acc_lim_x, t.acc_lim_y, t.acc_lim_theta) == (1.0, 0.0, 0.6)
        assert (t.xy_goal_tolerance, t.yaw_goal_tolerance, t.holonomic_robot) == \
            (0.10, 0.05, False)
        assert (t.sim_time, t.vx_samples, t.vtheta_samples, t.sim_granularity) == \
            (0.8, 18, 20, 0.05)
        assert t.controller_frequency == 10.0  # move_base's, searched upwards as in ROS
        rotate = [s for s in cfg.recoveries if s.name == "rotate_recovery"][0].params
        assert (rotate.max_rotational_vel, rotate.min_rotational_vel, rotate.acc_lim_th,
                rotate.tolerance) == (1.0, 1.0, 0.6, 0.05)
    dwa = read_config(private_namespace("report", "dwa"))
    assert dwa.local_kind == "dwa"
    rotate = [s for s in dwa.recoveries if s.name == "rotate_recovery"][0].params
    assert (rotate.max_rotational_vel, rotate.min_rotational_vel) == (1.0, 0.4)  # ROS defaults


def test_omni_trajectory_planner_profile_and_recoveries():
    cfg = read_config(private_namespace("omni", "trajectory"))
    assert cfg.local_kind == "trajectory" and cfg.local.holonomic_robot
    assert cfg.local.y_velocities == (-0.3, -0.1, 0.1, 0.3) and not cfg.local.meter_scoring
    names = [(s.name, getattr(s.params, "layer_names", None)) for s in cfg.recoveries]
    assert names == [("conservative_reset", ("obstacle_layer",)), ("rotate_recovery", None),
                     ("aggressive_reset", ("obstacle_layer",)), ("rotate_recovery", None)]
    assert cfg.recoveries[1].params.max_rotational_vel == 1.5

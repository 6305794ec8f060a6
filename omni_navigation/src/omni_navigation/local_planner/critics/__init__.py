"""The trajectory critics of the local planners, one module each, and the registry that builds
them from a planner's parameters (see :mod:`.base` for the interface).

``critics`` (a parameter of DWAPlannerROS here) lists them by name in scoring order; each takes
its weight from the DWAPlannerROS parameter ROS uses for it:

========================  ===============================================================
``Oscillation``           rejects reversals (oscillation_reset_dist, oscillation_reset_angle)
``ObstacleFootprint``     occdist_scale (rejects footprints on lethal or unknown cells)
``PathDist``              path_distance_bias x resolution
``GoalDist``              goal_distance_bias x resolution
``PathAlign``             path_distance_bias x resolution, at forward_point_distance ahead
                          (off within forward_point_distance x sqrt(cheat_factor) of the goal)
``GoalAlign``             goal_distance_bias x resolution, at forward_point_distance ahead,
                          to the goal shifted as far beyond it (dwa_local_planner's goal-front)
``Twirling``              twirling_scale
``UnknownSpeed``          ours: rejects speeds above the limit near unknown cells
                          (max_vel_unknown, unknown_slowdown_dist; not in the default list)
``MovingObstacle``        ours: keeps clear of where tracked moving bodies will be
                          (moving_obstacle_scale, moving_obstacle_clearance,
                          moving_obstacle_horizon, moving_obstacle_min_speed,
                          moving_obstacle_max_size; not in the default list)
========================  ===============================================================

TrajectoryPlannerROS builds its own list from its parameters (ObstacleFootprint, PathDist,
GoalDist with or without meter_scoring, Heading when heading_scoring, GoalAttraction when
simple_attractor): see ``omni_navigation.trajectory_planner``.
"""
from __future__ import annotations

from ...pluginlib import Plugin, Registry
from .base import ScoringContext, TrajectoryCritic, forward_points
from .distance import GoalAttractionCritic, GoalDistanceCritic, PathDistanceCritic, distance_map
from .heading import HeadingCritic
from .moving import MovingObstacleCritic
from .obstacle import ObstacleFootprintCritic
from .oscillation import OscillationCritic
from .twirling import TwirlingCritic
from .unknown_speed import UnknownSpeedCritic


def _oscillation(p):
    return OscillationCritic(p.oscillation_reset_dist, p.oscillation_reset_angle,
                             p.min_vel_trans)


def _obstacle(p):
    return ObstacleFootprintCritic(p.occdist_scale, p.max_vel_trans, p.scaling_speed,
                                   p.max_scaling_factor)


def _path_align(p):
    return PathDistanceCritic(p.path_distance_bias, p.forward_point_distance,
                              off_near_goal=True, cheat_factor=p.cheat_factor)


def _unknown_speed(p):
    return UnknownSpeedCritic(p.max_vel_unknown, p.unknown_slowdown_dist, p.max_vel_trans)


def _moving(p):
    return MovingObstacleCritic(p.moving_obstacle_scale, p.moving_obstacle_clearance,
                                p.moving_obstacle_min_speed, p.moving_obstacle_max_size,
                                p.sim_time, p.moving_obstacle_horizon)


def _critic(name: str, factory) -> Plugin:
    """A critic: weighted from the planner's parameters (``params`` None), no ROS side."""
    return Plugin((name,), name, None, factory)


# the registry of DWAPlannerROS's critics: factory(planner parameters) -> TrajectoryCritic
CRITICS = Registry("critic", (
    _critic("Oscillation", _oscillation),
    _critic("ObstacleFootprint", _obstacle),
    _critic("PathDist", lambda p: PathDistanceCritic(p.path_distance_bias)),
    _critic("GoalDist", lambda p: GoalDistanceCritic(p.goal_distance_bias)),
    _critic("PathAlign", _path_align),
    _critic("GoalAlign", lambda p: GoalDistanceCritic(p.goal_distance_bias,
                                                      p.forward_point_distance)),
    _critic("Twirling", lambda p: TwirlingCritic(p.twirling_scale)),
    _critic("UnknownSpeed", _unknown_speed),
    _critic("MovingObstacle", _moving),
), unknown="unknown critic")
DEFAULT_CRITICS = ("Oscillation", "ObstacleFootprint", "PathDist", "GoalDist", "PathAlign",
                   "GoalAlign", "Twirling")


def make_critics(names, params) -> list[TrajectoryCritic]:
    """The critics ``names`` (in order), weighted from ``params``; ValueError on an unknown name."""
    unknown = [n for n in names if n not in CRITICS]
    if unknown:
        CRITICS.resolve(unknown[0])  # raises, naming it and the known ones
    return [CRITICS[n].factory(params) for n in names]


__all__ = ["CRITICS", "DEFAULT_CRITICS", "GoalAttractionCritic", "GoalDistanceCritic",
           "HeadingCritic", "MovingObstacleCritic", "ObstacleFootprintCritic",
           "OscillationCritic", "PathDistanceCritic", "ScoringContext", "TrajectoryCritic",
           "TwirlingCritic", "UnknownSpeedCritic",
           "distance_map", "forward_points", "make_critics"]

"""TrajectoryPlannerROS's parameters: every parameter of ROS 1's base_local_planner.

Names, meanings and ranges are base_local_planner's. The defaults are what TrajectoryPlannerROS
runs with in ROS: for the parameters of its dynamic_reconfigure definition (BaseLocalPlanner.cfg)
the definition's defaults win over those the node reads at start (so ``dwa`` is false,
``vx_samples`` 20, ``sim_time`` 1.7 s, ``max_vel_x`` 0.55 m/s); the others are the node's. One
difference on purpose: ``y_vels`` defaults to -0.3, -0.1, 0.1, 0.3 (the node's list; the cfg's
"-0.3,-0.1,0.1,-0.3" repeats -0.3 by a typo and never strafes left fast). Legacy names
(``pdist_scale``, ``gdist_scale``, ``acc_lim_th``, ``max_rotational_vel``,
``min_in_place_rotational_vel``, ``backup_vel``) still set the new ones (``ALIASES``).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from omni_common.params import Params, from_mapping, param

ALIASES = {"pdist_scale": "path_distance_bias", "gdist_scale": "goal_distance_bias",
           "acc_lim_th": "acc_lim_theta", "max_rotational_vel": "max_vel_theta",
           "min_in_place_rotational_vel": "min_in_place_vel_theta", "backup_vel": "escape_vel"}

ACC = dict(ge=0.0, le=20.0)
WEIGHT = dict(ge=0.0, le=5.0)
STOPPED_VEL = 0.01  # [m/s], [rad/s] base_local_planner's fixed "stopped" thresholds


@dataclass(frozen=True)
class TrajectoryPlannerParams(Params):
    # robot configuration
    acc_lim_x: float = param(2.5, **ACC, unit="m/s^2", doc='forward acceleration')
    acc_lim_y: float = param(2.5, **ACC, unit="m/s^2", doc='sideways acceleration')
    acc_lim_theta: float = param(3.2, **ACC, unit="rad/s^2", doc='angular acceleration')
    max_vel_x: float = param(0.55, ge=0.0, le=20.0, unit="m/s", doc='fastest forward speed')
    min_vel_x: float = param(0.0, ge=0.0, le=20.0, unit="m/s",
                             doc='slowest forward speed (forward only; the escape backs up)')
    max_vel_theta: float = param(1.0, ge=0.0, le=20.0, unit="rad/s",
                                 doc='fastest turn to the left')
    min_vel_theta: float = param(-1.0, ge=-20.0, le=0.0, unit="rad/s",
                                 doc='fastest turn to the right (signed)')
    min_in_place_vel_theta: float = param(0.4, ge=0.0, le=20.0, unit="rad/s",
                                          doc='slowest turn on the spot')
    escape_vel: float = param(-0.1, ge=-2.0, le=2.0, unit="m/s",
                              doc='speed of backing up when stuck')
    holonomic_robot: bool = param(True, doc='the strafes of y_vels are tried')
    y_vels: str = param("-0.3,-0.1,0.1,0.3",
                        doc='strafing speeds [m/s] tried when nothing else works')
    # goal tolerance
    yaw_goal_tolerance: float = param(0.05, ge=0.0, unit="rad",
                                      doc="the goal's heading is reached this close")
    xy_goal_tolerance: float = param(0.10, ge=0.0, unit="m", doc='the goal is reached this close')
    latch_xy_goal_tolerance: bool = param(False,
            doc='once within xy_goal_tolerance, only turn to the heading')
    # forward simulation
    sim_time: float = param(1.7, gt=0.0, le=10.0, unit="s",
                            doc='how far ahead trajectories are rolled out')
    sim_granularity: float = param(0.025, gt=0.0, le=5.0, unit="m",
                                   doc='between trajectory points')
    angular_sim_granularity: float = param(0.025, gt=0.0, le=math.pi / 2, unit="rad",
                                           doc='between trajectory points')
    vx_samples: int = param(20, ge=1, le=300, doc='forward speeds sampled')
    vtheta_samples: int = param(20, ge=1, le=300, doc='turn rates sampled')
    controller_frequency: float = param(20.0, gt=0.0, unit="Hz",
                                        doc="rate of the planner (move_base's when not set)")
    # trajectory scoring
    meter_scoring: bool = param(False,
            doc='distances in metres, not cells (the biases times the resolution)')
    path_distance_bias: float = param(0.6, **WEIGHT, doc='weight of staying on the plan')
    goal_distance_bias: float = param(0.8, **WEIGHT, doc='weight of getting to the local goal')
    occdist_scale: float = param(0.01, **WEIGHT, doc='weight of avoiding obstacles')
    heading_lookahead: float = param(0.325, ge=0.0, le=5.0, unit="m",
                                     doc='how far ahead an in-place rotation is looked at')
    heading_scoring: bool = param(False, doc='score the heading difference with the plan')
    heading_scoring_timestep: float = param(0.1, ge=0.0, le=1.0, unit="s",
                                            doc='how far along a trajectory the heading is taken')
    dwa: bool = param(False, doc='sample within one control period (DWA); false: trajectory '
                      'rollout over sim_time')
    simple_attractor: bool = param(False,
            doc='score the squared distance to the goal instead of the plan maps')
    stop_time_buffer: float = param(0.2, ge=0.0, unit="s",
                                    doc='collision check beyond sim_time')
    publish_cost_grid_pc: bool = param(False, doc='publish cost_cloud')
    # (ROS too stamps the cost cloud in the costmap's frame)
    global_frame_id: str = param("odom", doc="read, unused: the clouds are in the costmap's frame")
    # oscillation prevention and escape
    oscillation_reset_dist: float = param(0.05, ge=0.0, le=5.0, unit="m",
            doc="moving this far resets the stuck flags of the in-place rotations")
    escape_reset_dist: float = param(0.10, ge=0.0, le=5.0, unit="m",
                                     doc='moving this far ends the escape')
    escape_reset_theta: float = param(math.pi / 2, ge=0.0, le=5.0, unit="rad",
                                      doc='turning this far ends the escape')
    # global plan
    prune_plan: bool = param(True, doc='drop the part of the plan the robot has passed')
    # world model: only the costmap (as ROS; the point_grid/* parameters go with "freespace")
    world_model: str = param("costmap", choices=("costmap",),
                             doc='what collisions are checked in')
    restore_defaults: bool = param(False, doc='dynamic_reconfigure: back to the start-up values')

    def rules(self):
        yield (_floats(self.y_vels) is not None, "y_vels",
               "a list of numbers [m/s], e.g. [-0.3, -0.1, 0.1, 0.3] or \"-0.3,-0.1,0.1,0.3\"")
        yield (self.min_vel_x <= self.max_vel_x, "min_vel_x",
               f"<= max_vel_x ({self.max_vel_x}) [m/s]")

    # what the shared generator and the stop-and-rotate controller read
    @property
    def sim_period(self) -> float:
        """[s] one control cycle: the window with ``dwa`` spans acc * sim_period."""
        return 1.0 / self.controller_frequency

    @property
    def y_velocities(self) -> tuple[float, ...]:
        return _floats(self.y_vels) or ()

    trans_stopped_vel = STOPPED_VEL
    theta_stopped_vel = STOPPED_VEL


def _floats(text: str):
    """The numbers of a y_vels string ("-0.3,-0.1 0.1 [0.3]"), or None if one is not a number."""
    out = []
    for token in re.split(r"[\[\],\s]+", text.strip()):
        if not token:
            continue
        try:
            out.append(float(token))
        except ValueError:
            return None
    return tuple(out)


def trajectory_planner_params(values: dict, **overrides) -> TrajectoryPlannerParams:
    """The parameters from a ``TrajectoryPlannerROS`` namespace (a dict); y_vels may be a list
    as in older base_local_planner files. Raises ValueError naming a bad parameter."""
    values = dict(values)
    if isinstance(values.get("y_vels"), (list, tuple)):
        values["y_vels"] = ",".join(str(v) for v in values["y_vels"])
    return from_mapping(TrajectoryPlannerParams, values, aliases=ALIASES,
                        **overrides).validate()

"""DWAPlannerROS's parameters: names and defaults of dwa_local_planner (ROS 1), units."""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, param

from ..local_planner.critics import CRITICS, DEFAULT_CRITICS

# old names that dwa_local_planner still reads (base_local_planner's LocalPlannerLimits)
ALIASES = {"max_trans_vel": "max_vel_trans", "min_trans_vel": "min_vel_trans",
           "max_rot_vel": "max_vel_theta", "min_rot_vel": "min_vel_theta"}


NONNEG = dict(ge=0.0)


@dataclass(frozen=True)
class DWAParams(Params):
    # robot configuration (velocities in the robot frame)
    max_vel_x: float = param(0.55, unit="m/s", doc='fastest forward speed')
    min_vel_x: float = param(0.0, unit="m/s", doc='slowest forward speed (negative: backwards)')
    max_vel_y: float = param(0.1, unit="m/s", doc='fastest strafe to the left')
    min_vel_y: float = param(-0.1, unit="m/s", doc='fastest strafe to the right (negative)')
    max_vel_trans: float = param(0.55, **NONNEG, unit="m/s", doc='limit of hypot(vx, vy)')
    min_vel_trans: float = param(0.1, unit="m/s", doc='slowest translation of hypot(vx, vy)')
    max_vel_theta: float = param(1.0, **NONNEG, unit="rad/s", doc='fastest turn (absolute)')
    min_vel_theta: float = param(0.4, unit="rad/s",
                                 doc='the least useful turn (absolute)')
    acc_lim_x: float = param(2.5, **NONNEG, unit="m/s^2", doc='forward acceleration')
    acc_lim_y: float = param(2.5, **NONNEG, unit="m/s^2", doc='sideways acceleration')
    acc_lim_theta: float = param(3.2, **NONNEG, unit="rad/s^2", doc='angular acceleration')
    acc_lim_trans: float = param(0.1, unit="m/s^2", doc='read, unused by DWA (as in ROS)')
    trans_stopped_vel: float = param(0.1, **NONNEG, unit="m/s",
                                     doc='below this translation the robot is stopped')
    theta_stopped_vel: float = param(0.1, **NONNEG, unit="rad/s",
                                     doc='below this turn rate the robot is stopped')
    # goal tolerance
    xy_goal_tolerance: float = param(0.10, **NONNEG, unit="m",
                                     doc='the goal is reached this close')
    # (LocalPlannerLimits' .cfg values, which DWAPlannerROS runs with when unset; the wiki's
    # 0.05 rad and prune_plan true are TrajectoryPlannerROS's node defaults)
    yaw_goal_tolerance: float = param(0.1, **NONNEG, unit="rad",
                                      doc="the goal's heading is reached this close")
    latch_xy_goal_tolerance: bool = param(False,
            doc='once within xy_goal_tolerance, only turn to the heading')
    # forward simulation
    sim_time: float = param(1.7, gt=0.0, unit="s", doc='how far ahead trajectories are rolled out')
    sim_granularity: float = param(0.025, gt=0.0, unit="m", doc='between trajectory points')
    angular_sim_granularity: float = param(0.1, gt=0.0, unit="rad",
                                           doc='between trajectory points')
    vx_samples: int = param(3, ge=0, le=200, doc='forward speeds sampled')
    vy_samples: int = param(10, ge=0, le=200, doc='sideways speeds sampled')
    vth_samples: int = param(20, ge=0, le=200, doc='turn rates sampled')
    controller_frequency: float = param(20.0, gt=0.0, unit="Hz",
                                        doc="rate of the planner (move_base's value when set)")
    use_dwa: bool = param(True,
            doc='sample around the current velocity within acc * sim_period')
    # scoring
    path_distance_bias: float = param(32.0, **NONNEG, doc='weight of staying on the plan')
    goal_distance_bias: float = param(24.0, **NONNEG, doc='weight of getting to the local goal')
    occdist_scale: float = param(0.01, **NONNEG, doc='weight of avoiding obstacles')
    twirling_scale: float = param(0.0, **NONNEG, doc='weight of not turning')
    forward_point_distance: float = param(0.325, **NONNEG, unit="m",
            doc='distance of the point ahead of the robot that the alignment critics score')
    # (read at start, not reconfigurable, as dwa_local_planner's ~cheat_factor)
    cheat_factor: float = param(1.0, **NONNEG,
            doc='PathAlign is off within forward_point_distance x sqrt(this) of the local goal')
    stop_time_buffer: float = param(0.2, **NONNEG, unit="s",
                                    doc='the robot must be able to stop this long before a hit')
    scaling_speed: float = param(0.25, **NONNEG, unit="m/s",
                                 doc='above this speed the footprint grows')
    max_scaling_factor: float = param(0.2, **NONNEG, doc="the footprint's largest growth")
    # oscillation prevention
    oscillation_reset_dist: float = param(0.05, **NONNEG, unit="m",
            doc='moving this far resets the oscillation check')
    oscillation_reset_angle: float = param(0.2, **NONNEG, unit="rad",
            doc='turning this far resets the oscillation check')
    critics: tuple = param(DEFAULT_CRITICS,
                           doc='the critics, in scoring order (ours; local_planner.critics)')
    # the UnknownSpeed critic (ours)
    max_vel_unknown: float = param(0.15, **NONNEG, unit="m/s", doc='speed at unknown cells')
    unknown_slowdown_dist: float = param(0.5, **NONNEG, unit="m",
                                         doc='full speed this far from unknown cells')
    # the MovingObstacle critic (ours)
    moving_obstacle_scale: float = param(30.0, **NONNEG,
            doc='weight of keeping clear of where moving bodies will be')
    moving_obstacle_clearance: float = param(0.8, gt=0.0, unit="m",
            doc='clearance to a moving body below which a trajectory costs')
    moving_obstacle_horizon: float = param(2.5, gt=0.0, unit="s",
            doc='how far ahead a trajectory is checked, the robot standing after sim_time')
    moving_obstacle_min_speed: float = param(0.25, gt=0.0, unit="m/s",
            doc='a tracked cluster this fast or faster counts as moving')
    moving_obstacle_max_size: float = param(0.8, gt=0.0, unit="m",
            doc='the widest cluster tracked as a body (wider ones are walls)')
    # debugging and plan handling
    publish_traj_pc: bool = param(False, doc='publish trajectory_cloud')
    publish_cost_grid_pc: bool = param(False, doc='publish cost_cloud')
    prune_plan: bool = param(False,
            doc='drop the passed part of the plan (the local plan starts at the nearest pose '
                'either way)')
    global_frame_id: str = param("odom", doc="read, unused: the clouds are in the costmap's frame")
    restore_defaults: bool = param(False, doc='dynamic_reconfigure: back to the start-up values')

    def rules(self):
        unknown = [c for c in self.critics if c not in CRITICS]
        yield not unknown, "critics", f"a list of critics among {', '.join(CRITICS)}"
        yield (self.min_vel_x <= self.max_vel_x, "min_vel_x",
               f"<= max_vel_x ({self.max_vel_x}) [m/s]")
        yield (self.min_vel_y <= self.max_vel_y, "min_vel_y",
               f"<= max_vel_y ({self.max_vel_y}) [m/s]")

    @property
    def sim_period(self) -> float:
        """[s] one control cycle: the dynamic window spans acc * sim_period."""
        return 1.0 / self.controller_frequency

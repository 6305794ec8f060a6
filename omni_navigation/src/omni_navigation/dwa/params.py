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
    max_vel_x: float = param(0.55, unit="m/s")
    min_vel_x: float = param(0.0, unit="m/s")  # negative: backwards allowed
    max_vel_y: float = param(0.1, unit="m/s")
    min_vel_y: float = param(-0.1, unit="m/s")
    max_vel_trans: float = param(0.55, **NONNEG, unit="m/s")  # limit of hypot(vx, vy)
    min_vel_trans: float = param(0.1, unit="m/s")
    max_vel_theta: float = param(1.0, **NONNEG, unit="rad/s")  # absolute
    min_vel_theta: float = param(0.4, unit="rad/s")  # absolute, the least useful rotation
    acc_lim_x: float = param(2.5, **NONNEG, unit="m/s^2")
    acc_lim_y: float = param(2.5, **NONNEG, unit="m/s^2")
    acc_lim_theta: float = param(3.2, **NONNEG, unit="rad/s^2")
    acc_lim_trans: float = param(0.1, unit="m/s^2")  # (read, unused by DWA as in ROS)
    trans_stopped_vel: float = param(0.1, **NONNEG, unit="m/s")  # below: the robot is stopped
    theta_stopped_vel: float = param(0.1, **NONNEG, unit="rad/s")
    # goal tolerance
    xy_goal_tolerance: float = param(0.10, **NONNEG, unit="m")
    # (LocalPlannerLimits' .cfg values, which DWAPlannerROS runs with when unset; the wiki's
    # 0.05 rad and prune_plan true are TrajectoryPlannerROS's node defaults)
    yaw_goal_tolerance: float = param(0.1, **NONNEG, unit="rad")
    latch_xy_goal_tolerance: bool = False
    # forward simulation
    sim_time: float = param(1.7, gt=0.0, unit="s")
    sim_granularity: float = param(0.025, gt=0.0, unit="m")  # between trajectory points
    angular_sim_granularity: float = param(0.1, gt=0.0, unit="rad")  # between trajectory points
    vx_samples: int = param(3, ge=0, le=200)
    vy_samples: int = param(10, ge=0, le=200)
    vth_samples: int = param(20, ge=0, le=200)
    # (move_base's value wins when set there)
    controller_frequency: float = param(20.0, gt=0.0, unit="Hz")
    use_dwa: bool = True  # sample around the current velocity within acc * sim_period
    # scoring
    path_distance_bias: float = param(32.0, **NONNEG)
    goal_distance_bias: float = param(24.0, **NONNEG)
    occdist_scale: float = param(0.01, **NONNEG)
    twirling_scale: float = param(0.0, **NONNEG)
    forward_point_distance: float = param(0.325, **NONNEG, unit="m")
    # PathAlign is off within forward_point_distance x sqrt(cheat_factor) of the local goal
    # (read at start, not reconfigurable, as dwa_local_planner's ~cheat_factor)
    cheat_factor: float = param(1.0, **NONNEG)
    # the robot must be able to stop this long before a hit
    stop_time_buffer: float = param(0.2, **NONNEG, unit="s")
    scaling_speed: float = param(0.25, **NONNEG, unit="m/s")  # above: the footprint grows
    max_scaling_factor: float = param(0.2, **NONNEG)
    # oscillation prevention
    oscillation_reset_dist: float = param(0.05, **NONNEG, unit="m")
    oscillation_reset_angle: float = param(0.2, **NONNEG, unit="rad")
    # the critics, in scoring order (ours; see omni_navigation.local_planner.critics)
    critics: tuple = DEFAULT_CRITICS
    # the UnknownSpeed critic (ours): speed at unknown cells, full speed this far from them
    max_vel_unknown: float = param(0.15, **NONNEG, unit="m/s")
    unknown_slowdown_dist: float = param(0.5, **NONNEG, unit="m")
    # debugging and plan handling
    publish_traj_pc: bool = False
    publish_cost_grid_pc: bool = False
    prune_plan: bool = False  # (here the local plan starts at the nearest pose either way)
    global_frame_id: str = "odom"
    restore_defaults: bool = False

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

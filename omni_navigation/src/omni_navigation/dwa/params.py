"""DWAPlannerROS's parameters: names and defaults of dwa_local_planner (ROS 1), units."""
from __future__ import annotations

from dataclasses import dataclass

# old names that dwa_local_planner still reads (base_local_planner's LocalPlannerLimits)
ALIASES = {"max_trans_vel": "max_vel_trans", "min_trans_vel": "min_vel_trans",
           "max_rot_vel": "max_vel_theta", "min_rot_vel": "min_vel_theta"}


@dataclass(frozen=True)
class DWAParams:
    # robot configuration (velocities in the robot frame)
    max_vel_x: float = 0.55  # [m/s]
    min_vel_x: float = 0.0  # [m/s] negative: backwards allowed
    max_vel_y: float = 0.1  # [m/s]
    min_vel_y: float = -0.1  # [m/s]
    max_vel_trans: float = 0.55  # [m/s] limit of hypot(vx, vy)
    min_vel_trans: float = 0.1  # [m/s]
    max_vel_theta: float = 1.0  # [rad/s] absolute
    min_vel_theta: float = 0.4  # [rad/s] absolute, the least useful rotation
    acc_lim_x: float = 2.5  # [m/s^2]
    acc_lim_y: float = 2.5  # [m/s^2]
    acc_lim_theta: float = 3.2  # [rad/s^2]
    acc_lim_trans: float = 0.1  # [m/s^2] (read, unused by DWA as in ROS)
    trans_stopped_vel: float = 0.1  # [m/s] below: the robot counts as stopped
    theta_stopped_vel: float = 0.1  # [rad/s]
    # goal tolerance
    xy_goal_tolerance: float = 0.10  # [m]
    yaw_goal_tolerance: float = 0.05  # [rad]
    latch_xy_goal_tolerance: bool = False
    # forward simulation
    sim_time: float = 1.7  # [s]
    sim_granularity: float = 0.025  # [m] between trajectory points
    angular_sim_granularity: float = 0.1  # [rad] between trajectory points
    vx_samples: int = 3
    vy_samples: int = 10
    vth_samples: int = 20
    controller_frequency: float = 20.0  # [Hz] (move_base's value wins when set there)
    use_dwa: bool = True  # sample around the current velocity within acc * sim_period
    # scoring
    path_distance_bias: float = 32.0
    goal_distance_bias: float = 24.0
    occdist_scale: float = 0.01
    twirling_scale: float = 0.0
    forward_point_distance: float = 0.325  # [m]
    stop_time_buffer: float = 0.2  # [s] the robot must be able to stop this long before a hit
    scaling_speed: float = 0.25  # [m/s] above which the footprint is scaled up
    max_scaling_factor: float = 0.2
    # oscillation prevention
    oscillation_reset_dist: float = 0.05  # [m]
    oscillation_reset_angle: float = 0.2  # [rad]
    # debugging and plan handling
    publish_traj_pc: bool = False
    publish_cost_grid_pc: bool = False
    prune_plan: bool = True
    global_frame_id: str = "odom"
    restore_defaults: bool = False

    def validate(self) -> "DWAParams":
        for key in ("max_vel_trans", "max_vel_theta", "acc_lim_x", "acc_lim_y",
                    "acc_lim_theta", "xy_goal_tolerance", "yaw_goal_tolerance", "sim_granularity",
                    "angular_sim_granularity", "stop_time_buffer", "oscillation_reset_dist",
                    "oscillation_reset_angle", "forward_point_distance", "scaling_speed",
                    "max_scaling_factor", "trans_stopped_vel", "theta_stopped_vel"):
            if not getattr(self, key) >= 0.0:
                raise ValueError(f"{key} must be >= 0, got {getattr(self, key)}")
        for key in ("sim_time", "controller_frequency", "sim_granularity",
                    "angular_sim_granularity"):
            if not getattr(self, key) > 0.0:
                raise ValueError(f"{key} must be > 0, got {getattr(self, key)}")
        if self.min_vel_x > self.max_vel_x:
            raise ValueError(f"min_vel_x ({self.min_vel_x}) must be <= max_vel_x "
                             f"({self.max_vel_x})")
        if self.min_vel_y > self.max_vel_y:
            raise ValueError(f"min_vel_y ({self.min_vel_y}) must be <= max_vel_y "
                             f"({self.max_vel_y})")
        for key in ("vx_samples", "vy_samples", "vth_samples"):
            if not 0 <= getattr(self, key) <= 200:
                raise ValueError(f"{key} must be in [0, 200], got {getattr(self, key)}")
        for key in ("path_distance_bias", "goal_distance_bias", "occdist_scale",
                    "twirling_scale"):
            if not getattr(self, key) >= 0.0:
                raise ValueError(f"{key} must be >= 0, got {getattr(self, key)}")
        return self

    @property
    def sim_period(self) -> float:
        """[s] one control cycle: the dynamic window spans acc * sim_period."""
        return 1.0 / self.controller_frequency

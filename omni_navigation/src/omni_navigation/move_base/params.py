"""move_base's own parameters: names and defaults of ROS 1 move_base, units."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MoveBaseParams:
    base_global_planner: str = "navfn/NavfnROS"  # or global_planner/GlobalPlanner
    base_local_planner: str = "dwa_local_planner/DWAPlannerROS"  # the only one here
    controller_frequency: float = 20.0  # [Hz] control loop and cmd_vel rate
    planner_frequency: float = 0.0  # [Hz] replanning while controlling; 0 = only on demand
    planner_patience: float = 5.0  # [s] without a valid plan before recovery
    controller_patience: float = 15.0  # [s] without a valid command before recovery
    max_planning_retries: int = -1  # -1 = only planner_patience limits retries
    conservative_reset_dist: float = 3.0  # [m] conservative clearing keeps this square
    recovery_behavior_enabled: bool = True
    clearing_rotation_allowed: bool = True
    shutdown_costmaps: bool = False
    oscillation_timeout: float = 0.0  # [s] 0 = no oscillation check
    oscillation_distance: float = 0.5  # [m] moving this far resets the oscillation timer
    make_plan_clear_costmap: bool = True
    make_plan_add_unreachable_goal: bool = True
    restore_defaults: bool = False

    def validate(self) -> "MoveBaseParams":
        if not self.controller_frequency > 0.0:
            raise ValueError(f"controller_frequency must be > 0 [Hz], got "
                             f"{self.controller_frequency}")
        for key in ("planner_frequency", "planner_patience", "controller_patience",
                    "conservative_reset_dist", "oscillation_timeout", "oscillation_distance"):
            if not getattr(self, key) >= 0.0:
                raise ValueError(f"{key} must be >= 0, got {getattr(self, key)}")
        if self.max_planning_retries < -1:
            raise ValueError(f"max_planning_retries must be >= -1, got "
                             f"{self.max_planning_retries}")
        if self.base_global_planner not in ("navfn/NavfnROS", "global_planner/GlobalPlanner"):
            raise ValueError("base_global_planner must be navfn/NavfnROS or "
                             f"global_planner/GlobalPlanner, got {self.base_global_planner!r}")
        if self.base_local_planner != "dwa_local_planner/DWAPlannerROS":
            raise ValueError("base_local_planner must be dwa_local_planner/DWAPlannerROS (the "
                             f"only local planner here), got {self.base_local_planner!r}")
        return self

    @property
    def planner_name(self) -> str:
        """The planner's parameter namespace under move_base (NavfnROS or GlobalPlanner)."""
        return self.base_global_planner.split("/")[1]


@dataclass(frozen=True)
class RotateRecoveryParams:
    """rotate_recovery's parameters (read from the local planner's namespace in ROS)."""

    max_rotational_vel: float = 1.0  # [rad/s]
    min_rotational_vel: float = 0.4  # [rad/s]
    acc_lim_th: float = 3.2  # [rad/s^2]
    tolerance: float = 0.10  # [rad] the turn is complete this close to a full circle
    sim_granularity: float = 0.017  # [rad] between collision checks ahead
    frequency: float = 20.0  # [Hz]

    def validate(self) -> "RotateRecoveryParams":
        if not 0.0 < self.min_rotational_vel <= self.max_rotational_vel:
            raise ValueError("need 0 < min_rotational_vel <= max_rotational_vel, got "
                             f"{self.min_rotational_vel}, {self.max_rotational_vel}")
        if not self.acc_lim_th > 0.0:
            raise ValueError(f"acc_lim_th must be > 0, got {self.acc_lim_th}")
        return self

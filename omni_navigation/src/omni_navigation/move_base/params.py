"""move_base's own parameters: names and defaults of ROS 1 move_base, units."""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, param

GLOBAL_PLANNERS = ("navfn/NavfnROS", "global_planner/GlobalPlanner")
LOCAL_PLANNERS = ("dwa_local_planner/DWAPlannerROS",)


@dataclass(frozen=True)
class MoveBaseParams(Params):
    base_global_planner: str = param("navfn/NavfnROS", choices=GLOBAL_PLANNERS)
    # the only local planner here
    base_local_planner: str = param("dwa_local_planner/DWAPlannerROS", choices=LOCAL_PLANNERS)
    # control loop and cmd_vel rate
    controller_frequency: float = param(20.0, gt=0.0, unit="Hz")
    # replanning while controlling; 0 = only on demand
    planner_frequency: float = param(0.0, ge=0.0, unit="Hz")
    planner_patience: float = param(5.0, ge=0.0, unit="s")  # without a plan before recovery
    controller_patience: float = param(15.0, ge=0.0, unit="s")  # without a command before it
    max_planning_retries: int = param(-1, ge=-1)  # -1 = only planner_patience limits retries
    conservative_reset_dist: float = param(3.0, ge=0.0, unit="m")  # clearing keeps this square
    recovery_behavior_enabled: bool = True
    clearing_rotation_allowed: bool = True
    shutdown_costmaps: bool = False
    oscillation_timeout: float = param(0.0, ge=0.0, unit="s")  # 0 = no oscillation check
    # moving this far resets the oscillation timer
    oscillation_distance: float = param(0.5, ge=0.0, unit="m")
    make_plan_clear_costmap: bool = True
    make_plan_add_unreachable_goal: bool = True
    restore_defaults: bool = False

    @property
    def planner_name(self) -> str:
        """The planner's parameter namespace under move_base (NavfnROS or GlobalPlanner)."""
        return self.base_global_planner.split("/")[1]


@dataclass(frozen=True)
class RotateRecoveryParams(Params):
    """rotate_recovery's parameters (read from the local planner's namespace in ROS)."""

    max_rotational_vel: float = param(1.0, gt=0.0, unit="rad/s")
    min_rotational_vel: float = param(0.4, gt=0.0, unit="rad/s")
    acc_lim_th: float = param(3.2, gt=0.0, unit="rad/s^2")
    # the turn is complete this close to a full circle
    tolerance: float = param(0.10, ge=0.0, unit="rad")
    sim_granularity: float = param(0.017, gt=0.0, unit="rad")  # between collision checks ahead
    frequency: float = param(20.0, gt=0.0, unit="Hz")

    def rules(self):
        yield (self.min_rotational_vel <= self.max_rotational_vel, "min_rotational_vel",
               f"<= max_rotational_vel ({self.max_rotational_vel}) [rad/s]")

"""Parameters of the simulator: the one list of names, defaults, units and accepted ranges.

The node reads every field from its private namespace (``~<field>``); the core takes the object.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from omni_common.params import Params, param

DEFAULT_WORLD = str(Path(__file__).resolve().parents[3] / 'worlds' / 'maze.world')
RATES = ('clock_rate', 'joint_state_rate', 'ground_truth_rate', 'imu_rate', 'scan_rate',
         'camera_rate', 'actor_rate')


@dataclass(frozen=True)
class SimParams(Params):
    world: str = param(DEFAULT_WORLD, nonempty=True, doc='SDF world file')
    x: float = param(0.0, unit='m', doc='spawn of base_footprint in the world')
    y: float = param(0.0, unit='m', doc='spawn of base_footprint in the world')
    yaw: float = param(0.0, unit='rad', doc='spawn heading of base_footprint in the world')
    real_time_factor: float = param(1.0, doc='sim time / wall time; <= 0: as fast as possible')
    seed: int = param(0, doc='sensor noise seed')
    gui: bool = param(False, doc='pybullet GUI window (needs a display)')
    # physics step (every rate below is a multiple of it)
    time_step: float = param(0.005, ge=1e-4, le=0.02, unit='s',
                             doc='physics step (every rate is a multiple of it)')
    solver_iterations: int = param(50, ge=1, le=1000, doc='pybullet numSolverIterations')
    # pybullet's cone friction (its default): the omni contact's grip then depends on the
    # robot's heading in the world (none at 45 deg, see sim_core); off = the pyramid model
    cone_friction: bool = param(False,
                                doc="pybullet's cone friction model; false: the pyramid model")
    clock_rate: float = param(50.0, gt=0.0, unit='Hz', doc='rate of /clock')
    joint_state_rate: float = param(50.0, gt=0.0, unit='Hz',
                                    doc="rate of the rims' and turret's /omni_car/joint_states")
    # the passive rollers' joint states (visual only: rviz's model; 0 = never), apart from
    # the rims' and the turret's so that /tf carries their 32 frames at this rate only
    roller_joint_rate: float = param(5.0, ge=0.0, unit='Hz',
            doc="rate of the passive rollers' joint states, a message of their own (0: never)")
    ground_truth_rate: float = param(100.0, gt=0.0, unit='Hz', doc='rate of /ground_truth/odom')
    actor_rate: float = param(20.0, gt=0.0, unit='Hz',
            doc="rate of ~actors and ~actor_contacts (worlds with actors only)")
    imu_rate: float = param(50.0, gt=0.0, unit='Hz', doc='rate of /omni_car/imu/data')
    imu_gyro_noise: float = param(0.01, ge=0.0, le=1.0, unit='rad/s',
                                  doc='sigma of the angular velocity')
    imu_accel_noise: float = param(0.01, ge=0.0, le=1.0, unit='m/s^2',
                                   doc='sigma of the linear acceleration')
    imu_orientation_noise: float = param(0.001, ge=0.0, le=1.0, unit='rad',
                                         doc='sigma of the orientation, per axis')
    scan_rate: float = param(5.0, gt=0.0, unit='Hz', doc='rate of /scan')
    scan_beams: int = param(360, ge=3, le=4096, doc='beams over the full circle')
    range_min: float = param(0.12, ge=0.0, unit='m', doc='nearest range the lidar reports')
    range_max: float = param(5.0, gt=0.0, le=100.0, unit='m',
                             doc='farthest range (beyond it: inf, no return)')
    range_noise: float = param(0.01, ge=0.0, le=1.0, unit='m', doc='sigma of each range')
    camera: bool = param(False, doc='render and publish the camera')
    # software TINY renderer: ~50-250 ms a frame at 320x240 on 2 cores; the original ran
    # 640x480 at 30 Hz
    camera_rate: float = param(5.0, gt=0.0, unit='Hz',
                               doc="rate of the camera image (pybullet's software renderer)")
    camera_width: int = param(320, ge=16, le=4096, unit='px', doc='image width')
    camera_height: int = param(240, ge=16, le=4096, unit='px', doc='image height')
    camera_hfov: float = param(2.0944, ge=0.1, le=3.0, unit='rad', doc='horizontal field of view')
    wheel_max_torque: float = param(1.5, gt=0.0, le=100.0, unit='N m',
                                    doc='torque limit of the rim velocity motors')
    # rim-ground friction coefficient (pybullet multiplies the two bodies' coefficients)
    wheel_friction: float = param(1.0, gt=0.0, le=10.0,
            doc="rim-ground friction coefficient (pybullet multiplies the two bodies')")
    ground_friction: float = param(1.0, gt=0.0, le=10.0, doc="the ground's friction coefficient")
    turret_max_torque: float = param(1.0, gt=0.0, le=100.0, unit='N m',
                                     doc="torque limit of the turret's position motors")

    def rules(self):
        for name in RATES:
            yield (getattr(self, name) <= 1.0 / self.time_step, name,
                   f'a rate in (0, 1/time_step = {1.0 / self.time_step:g}] [Hz]')
        yield (self.roller_joint_rate <= 1.0 / self.time_step, 'roller_joint_rate',
               f'a rate in [0, 1/time_step = {1.0 / self.time_step:g}] [Hz] (0: never)')
        yield (self.range_min < self.range_max, 'range_min',
               f'< range_max ({self.range_max}) [m]')

    def steps_per(self, rate: float) -> int:
        """Physics steps between two publications at ``rate`` [Hz] (at least 1)."""
        return max(1, int(round(1.0 / (rate * self.time_step))))

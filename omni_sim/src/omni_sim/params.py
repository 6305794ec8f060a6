"""Parameters of the simulator: the one list of names, defaults, units and accepted ranges.

The node reads every field from its private namespace (``~<field>``); the core takes the object.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

DEFAULT_WORLD = str(Path(__file__).resolve().parents[3] / 'worlds' / 'maze.world')


@dataclass(frozen=True)
class SimParams:
    world: str = DEFAULT_WORLD        # SDF world file
    x: float = 0.0                    # spawn of base_footprint in the world [m]
    y: float = 0.0                    # [m]
    yaw: float = 0.0                  # [rad]
    real_time_factor: float = 1.0     # sim time / wall time; <= 0: as fast as possible
    seed: int = 0                     # sensor noise seed
    gui: bool = False                 # pybullet GUI window (needs a display)
    time_step: float = 0.005          # physics step [s] (every rate below is a multiple of it)
    solver_iterations: int = 50       # pybullet numSolverIterations
    clock_rate: float = 100.0         # /clock [Hz]
    joint_state_rate: float = 100.0   # /omni_car/joint_states [Hz]
    ground_truth_rate: float = 100.0  # /ground_truth/odom [Hz]
    imu_rate: float = 100.0           # /omni_car/imu/data [Hz]
    imu_gyro_noise: float = 0.01      # angular velocity sigma [rad/s]
    imu_accel_noise: float = 0.01     # linear acceleration sigma [m/s^2]
    imu_orientation_noise: float = 0.001  # orientation sigma per axis [rad]
    scan_rate: float = 5.0            # /scan [Hz]
    scan_beams: int = 360             # beams over the full circle
    range_min: float = 0.12           # [m]
    range_max: float = 5.0            # [m]
    range_noise: float = 0.01         # range sigma [m]
    camera: bool = False              # render and publish the camera
    camera_rate: float = 5.0          # [Hz] (software TINY renderer: ~50-250 ms a frame at
    #                                   320x240 on 2 cores; the original ran 640x480 at 30 Hz)
    camera_width: int = 320           # [px]
    camera_height: int = 240          # [px]
    camera_hfov: float = 2.0944       # horizontal field of view [rad]
    wheel_max_torque: float = 1.5     # rim velocity motors' torque limit [N m]
    wheel_friction: float = 1.0       # rim-ground friction coefficient (pybullet multiplies
    ground_friction: float = 1.0      #  the two bodies' coefficients)
    turret_max_torque: float = 1.0    # turret position motors [N m]

    def validate(self) -> 'SimParams':
        """Raise ValueError naming the first bad field and its accepted range."""
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f'~{f.name} must be finite, got {v}')
        if not 1e-4 <= self.time_step <= 0.02:
            raise ValueError(f'~time_step must be in [0.0001, 0.02] s, got {self.time_step}')
        if not 1 <= self.solver_iterations <= 1000:
            raise ValueError(f'~solver_iterations must be in [1, 1000], got '
                             f'{self.solver_iterations}')
        for name in ('clock_rate', 'joint_state_rate', 'ground_truth_rate', 'imu_rate',
                     'scan_rate', 'camera_rate'):
            rate = getattr(self, name)
            if not 0.0 < rate <= 1.0 / self.time_step:
                raise ValueError(f'~{name} must be in (0, 1/time_step = '
                                 f'{1.0 / self.time_step:g}] Hz, got {rate}')
        for name in ('imu_gyro_noise', 'imu_accel_noise', 'imu_orientation_noise',
                     'range_noise'):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f'~{name} must be in [0, 1], got {getattr(self, name)}')
        if not 3 <= self.scan_beams <= 4096:
            raise ValueError(f'~scan_beams must be in [3, 4096], got {self.scan_beams}')
        if not 0.0 <= self.range_min < self.range_max <= 100.0:
            raise ValueError(f'~range_min, ~range_max need 0 <= range_min < range_max <= 100 m, '
                             f'got {self.range_min}, {self.range_max}')
        if not (16 <= self.camera_width <= 4096 and 16 <= self.camera_height <= 4096):
            raise ValueError(f'~camera_width/~camera_height must be in [16, 4096] px, got '
                             f'{self.camera_width}x{self.camera_height}')
        if not 0.1 <= self.camera_hfov <= 3.0:
            raise ValueError(f'~camera_hfov must be in [0.1, 3.0] rad, got {self.camera_hfov}')
        for name in ('wheel_max_torque', 'turret_max_torque'):
            if not 0.0 < getattr(self, name) <= 100.0:
                raise ValueError(f'~{name} must be in (0, 100] N m, got {getattr(self, name)}')
        for name in ('wheel_friction', 'ground_friction'):
            if not 0.0 < getattr(self, name) <= 10.0:
                raise ValueError(f'~{name} must be in (0, 10], got {getattr(self, name)}')
        if not self.world:
            raise ValueError('~world must name an SDF world file')
        return self

    def steps_per(self, rate: float) -> int:
        """Physics steps between two publications at ``rate`` [Hz] (at least 1)."""
        return max(1, int(round(1.0 / (rate * self.time_step))))

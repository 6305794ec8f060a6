"""Parameters of the omni_odometry node: one frozen dataclass, defaults and units."""
from __future__ import annotations

import math
from dataclasses import dataclass

MODES = ('encoders', 'encoders_imu', 'ground_truth')


@dataclass(frozen=True)
class OdometryParams:
    """``~name`` parameters of omni_odometry."""

    mode: str = 'encoders_imu'          # encoders | encoders_imu | ground_truth
    publish_tf: bool = True             # broadcast odom_frame -> base_frame
    odom_frame: str = 'odom'
    base_frame: str = 'base_footprint'
    ground_truth_frame: str = 'world'   # frame_id /ground_truth/odom must have (ground_truth mode)
    slip: float = 1.0                   # k_slip of the report: encoder vx, vy scaled by it [-]
    imu_timeout: float = 0.1            # [s] without IMU samples -> encoder yaw rate is used
    use_imu_orientation: bool = True    # correct the heading with the IMU's orientation yaw
    imu_yaw_variance: float = 1e-4      # [rad^2] of the IMU yaw when its covariance is not given
    gyro_variance_rate: float = 1e-5    # [rad^2/s] heading variance growth on the gyro
    encoder_yaw_variance: float = 2e-3  # [rad^2/rad] heading variance growth per rad turned
    position_variance: float = 1e-3     # [m^2/m] x and y variance growth per metre travelled

    def validate(self) -> None:
        if self.mode not in MODES:
            raise ValueError(f'mode must be one of {", ".join(MODES)}, got {self.mode!r}')
        for name in ('odom_frame', 'base_frame', 'ground_truth_frame'):
            value = getattr(self, name)
            if not value or value.startswith('/') or ' ' in value:
                raise ValueError(f'{name} must be a non-empty tf frame id without a leading '
                                 f'"/" or spaces, got {value!r}')
        if self.odom_frame == self.base_frame:
            raise ValueError(f'odom_frame and base_frame must differ, both are {self.odom_frame!r}')
        _check_range('slip', self.slip, 0.5, 1.5, 'closed')
        _check_range('imu_timeout', self.imu_timeout, 0.0, 10.0, 'open-closed')
        for name in ('imu_yaw_variance', 'gyro_variance_rate', 'encoder_yaw_variance',
                     'position_variance'):
            _check_range(name, getattr(self, name), 0.0, 1.0, 'open-closed')


def _check_range(name: str, value: float, lo: float, hi: float, kind: str) -> None:
    ok_lo = value >= lo if kind == 'closed' else value > lo
    if not (math.isfinite(value) and ok_lo and value <= hi):
        bracket = '[' if kind == 'closed' else '('
        raise ValueError(f'{name} must be in {bracket}{lo}, {hi}], got {value}')

"""Parameters of the omni_odometry node: one frozen dataclass, defaults and units."""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, frame, param

MODES = ('encoders', 'encoders_imu', 'ground_truth')


@dataclass(frozen=True)
class OdometryParams(Params):
    """``~name`` parameters of omni_odometry."""

    mode: str = param('encoders_imu', choices=MODES)
    publish_tf: bool = True             # broadcast odom_frame -> base_frame
    # /odom and tf at most this often (0: one per source message)
    publish_rate: float = param(50.0, ge=0.0, le=1000.0, unit='Hz')
    odom_frame: str = frame('odom')
    base_frame: str = frame('base_footprint')
    ground_truth_frame: str = frame('world')  # frame_id of /ground_truth/odom (ground_truth mode)
    slip: float = param(1.0, ge=0.5, le=1.5)  # k_slip of the report: encoder vx, vy scaled by it
    # a rim joint step faster than this is an encoder fault: skipped, positions re-anchored
    max_joint_speed: float = param(200.0, gt=0.0, le=1e4, unit='rad/s')
    # added to the gyro's yaw rate: an uncalibrated gyro's offset (0 in the sim), or a bad
    # odometry made on purpose for tests
    gyro_bias: float = param(0.0, ge=-0.2, le=0.2, unit='rad/s')
    # without IMU samples for this long the encoder yaw rate is used
    imu_timeout: float = param(0.1, gt=0.0, le=10.0, unit='s')
    use_imu_orientation: bool = True    # correct the heading with the IMU's orientation yaw
    # of the IMU yaw when its covariance is not given
    imu_yaw_variance: float = param(1e-4, gt=0.0, le=1.0, unit='rad^2')
    # heading variance growth on the gyro
    gyro_variance_rate: float = param(1e-5, gt=0.0, le=1.0, unit='rad^2/s')
    # heading variance growth per rad turned
    encoder_yaw_variance: float = param(2e-3, gt=0.0, le=1.0, unit='rad^2/rad')
    # x and y variance growth per metre travelled
    position_variance: float = param(1e-3, gt=0.0, le=1.0, unit='m^2/m')

    def rules(self):
        for name in ('odom_frame', 'base_frame', 'ground_truth_frame'):
            value = getattr(self, name)
            yield (not value.startswith('/') and ' ' not in value, name,
                   'a tf frame id without a leading "/" or spaces')
        yield (self.odom_frame != self.base_frame, 'odom_frame',
               f'a frame that differs from base_frame ({self.base_frame!r})')

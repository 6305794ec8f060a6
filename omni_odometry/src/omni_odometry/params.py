"""Parameters of the omni_odometry node: one frozen dataclass, defaults and units."""
from __future__ import annotations

from dataclasses import dataclass

from omni_common.params import Params, frame, param

MODES = ('encoders', 'encoders_imu', 'ground_truth')


@dataclass(frozen=True)
class OdometryParams(Params):
    """``~name`` parameters of omni_odometry."""

    mode: str = param('encoders_imu', choices=MODES,
                      doc='encoders, encoders_imu or ground_truth: where the pose comes from')
    publish_tf: bool = param(True, doc='broadcast odom_frame -> base_frame with each /odom')
    # /odom and tf at most this often (0: one per source message)
    publish_rate: float = param(50.0, ge=0.0, le=1000.0, unit='Hz',
            doc="/odom and tf at most this often, in the stamps' time (0: one per source message)")
    odom_frame: str = frame('odom', doc='frame_id of /odom and the parent of the tf')
    base_frame: str = frame('base_footprint', doc='child_frame_id of /odom and the child of the tf')
    ground_truth_frame: str = frame('world',
                                    doc='frame_id of /ground_truth/odom (mode ground_truth)')
    slip: float = param(1.0, ge=0.5, le=1.5,
                        doc='k_slip: the encoder vx, vy scaled by it (< 1 on wheels that slip)')
    # a rim joint step faster than this is an encoder fault: skipped, positions re-anchored
    max_joint_speed: float = param(200.0, gt=0.0, le=1e4, unit='rad/s',
            doc='a rim step faster than this is an encoder fault: skipped, positions re-anchored')
    # added to the gyro's yaw rate: an uncalibrated gyro's offset (0 in the sim), or a bad
    # odometry made on purpose for tests
    gyro_bias: float = param(0.0, ge=-0.2, le=0.2, unit='rad/s',
                             doc="added to the gyro's yaw rate (an uncalibrated gyro)")
    # without IMU samples for this long the encoder yaw rate is used
    imu_timeout: float = param(0.1, gt=0.0, le=10.0, unit='s',
            doc='without an IMU sample for this long the encoder yaw rate is used')
    use_imu_orientation: bool = param(True,
                                      doc="correct the heading with the IMU orientation's yaw")
    # of the IMU yaw when its covariance is not given
    imu_yaw_variance: float = param(1e-4, gt=0.0, le=1.0, unit='rad^2',
                                    doc='variance of the IMU yaw when its covariance is not given')
    # heading variance growth on the gyro
    gyro_variance_rate: float = param(1e-5, gt=0.0, le=1.0, unit='rad^2/s',
                                      doc='heading variance growth on the gyro')
    # heading variance growth per rad turned
    encoder_yaw_variance: float = param(2e-3, gt=0.0, le=1.0, unit='rad^2/rad',
            doc='heading variance growth per rad turned on the encoders')
    # x and y variance growth per metre travelled
    position_variance: float = param(1e-3, gt=0.0, le=1.0, unit='m^2/m',
                                     doc='x and y variance growth per metre travelled')

    def rules(self):
        for name in ('odom_frame', 'base_frame', 'ground_truth_frame'):
            value = getattr(self, name)
            yield (not value.startswith('/') and ' ' not in value, name,
                   'a tf frame id without a leading "/" or spaces')
        yield (self.odom_frame != self.base_frame, 'odom_frame',
               f'a frame that differs from base_frame ({self.base_frame!r})')

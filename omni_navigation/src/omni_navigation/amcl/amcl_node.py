"""amcl node: ROS adapter of the AMCL core (drop-in for ROS 1 amcl).

ROS API: docs/navigation.md#ros-api-amcl, generated from ``API`` below. At ~save_pose_rate the
last estimate is stored in ~initial_pose_* and ~initial_cov_*, so a respawned amcl starts where
the last one was (as ROS amcl).
dynamic_reconfigure
    AMCL.cfg's parameters at ``~`` (ROS's set and bounds); a change is used from the next scan
    (new models and filter limits, the particles kept; use_map_topic subscribes or calls
    static_map, save_pose_rate restarts its timer).
Faults: a scan that cannot be used (no beams, a length its angles do not give, bad limits, a
frame without tf) and an /initialpose that is not finite, has a zero quaternion, a covariance
that is not positive semi-definite, lies off the map or is in another frame are dropped with a
throttled warning naming the fault, the filter untouched. When the scans' stamps go back (a
simulator reset) the particles are carried by the odometry's jump, keeping map -> odom.
A scan or initial pose still waiting for tf when the node shuts down ends without a word.
"""
from __future__ import annotations

import sys
import threading

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseArray, PoseWithCovarianceStamped, TransformStamped
from nav_msgs.msg import OccupancyGrid
from nav_msgs.srv import GetMap, SetMap, SetMapResponse
from sensor_msgs.msg import LaserScan
from std_srvs.srv import Empty, EmptyResponse

from omni_common.api import NodeApi, ParamSet, Tf, Topic
from omni_common.conversions import OccupancyGridArray, pose2d_from_transform, transform_msg
from omni_common.node import quiet_at_shutdown, run
from omni_common.publisher_ros import TransformBroadcaster
from omni_common.reconfigure import RESTORE
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose, relative
from omni_common.tf_ros import tf_listener

from . import conversions as conv
from .localizer import Estimate, Localizer
from .params import AmclParams
from .reconfigure import AMCL

API = NodeApi(
    name='amcl', page='docs/navigation.md',
    summary='KLD-sampling Monte Carlo localisation on a known map (drop-in for ROS 1 amcl).',
    params=(ParamSet(AmclParams, doc="ROS amcl's names and defaults; AMCL.cfg's set is "
                     'reconfigurable at ~, used from the next scan'),),
    subscribes=(
        Topic('scan', 'sensor_msgs/LaserScan', 'laser scans (any frame on the robot, via tf)'),
        Topic('initialpose', 'geometry_msgs/PoseWithCovarianceStamped',
              're-initialise the filter (in ~global_frame_id)'),
        Topic('map', 'nav_msgs/OccupancyGrid', 'only when ~use_map_topic is true')),
    publishes=(
        Topic('amcl_pose', 'geometry_msgs/PoseWithCovarianceStamped',
              'after every filter update (latched)'),
        Topic('particlecloud', 'geometry_msgs/PoseArray',
              'at most ~gui_publish_rate (-1: every update; latched)')),
    services=(
        Topic('global_localization', 'std_srvs/Empty', 'spread the particles over the free space'),
        Topic('request_nomotion_update', 'std_srvs/Empty',
              'update the filter on the next scan without motion'),
        Topic('set_map', 'nav_msgs/SetMap', 'a new map, re-initialised at the given pose')),
    calls=(Topic('static_map', 'nav_msgs/GetMap', 'at start when ~use_map_topic is false'),),
    tf_provides=(Tf('~global_frame_id', '~odom_frame_id',
                    'on every scan, stamped scan time + ~transform_tolerance'),),
    tf_needs=(Tf('~odom_frame_id', '~base_frame_id', 'the odometry'),
              Tf('~base_frame_id', "the scan's frame", 'the laser on the robot')))

_TF_TIMEOUT = rospy.Duration(1.0)  # [s] waiting for odom -> base at a scan's stamp (a lagging
#   odometry under load; newer scans replace the waiting one in the queue of 1)


class AmclNode:
    def __init__(self, params: AmclParams):
        self.params = params
        rng = np.random.default_rng(None if params.seed < 0 else params.seed)
        self.localizer = Localizer(params, None, rng)
        self.lock = threading.Lock()
        self.laser_poses: dict[str, tuple] = {}
        self.map_to_odom: np.ndarray | None = None
        self.have_map = False
        self.last_cloud_time = None
        self.last_scan_stamp = None
        self.tf_buffer, self.tf_listener = tf_listener()
        self.tf_broadcaster = TransformBroadcaster()  # direct (omni_common.publisher_ros)
        self.pose_pub = rospy.Publisher("amcl_pose", PoseWithCovarianceStamped, queue_size=2,
                                        latch=True)
        self.cloud_pub = rospy.Publisher("particlecloud", PoseArray, queue_size=2, latch=True)
        self.services = [
            rospy.Service("global_localization", Empty, self.on_global_localization),
            rospy.Service("request_nomotion_update", Empty, self.on_nomotion_update),
            rospy.Service("set_map", SetMap, self.on_set_map),
        ]
        self.map_sub = None
        self.subscribe_map()
        self.initial_sub = rospy.Subscriber("initialpose", PoseWithCovarianceStamped,
                                            self.on_initial_pose, queue_size=2)
        self.scan_sub = rospy.Subscriber("scan", LaserScan, self.on_scan, queue_size=1,
                                         buff_size=1 << 20)
        self.save_timer = None
        self.start_save_timer()
        self.reconfigure = ReconfigureServer(AMCL, params, self.on_reconfigure)

    def subscribe_map(self) -> None:
        if self.params.use_map_topic:
            self.map_sub = rospy.Subscriber("map", OccupancyGridArray, self.on_map, queue_size=1)
        else:
            self.on_map(self.request_static_map())

    def start_save_timer(self) -> None:
        if self.save_timer is not None:
            self.save_timer.shutdown()
        rate = self.params.save_pose_rate
        self.save_timer = rospy.Timer(rospy.Duration(1.0 / rate), self.save_pose,
                                      reset=True) if rate > 0 else None

    def on_reconfigure(self, params: AmclParams) -> None:
        """dynamic_reconfigure: the filter takes the new parameters before its next scan."""
        old = self.params
        with self.lock:
            self.params = params
            self.localizer.reconfigure(params)
        if params.use_map_topic != old.use_map_topic:
            if self.map_sub is not None:
                self.map_sub.unregister()
                self.map_sub = None
            threading.Thread(target=self.subscribe_map, daemon=True).start()
        if params.save_pose_rate != old.save_pose_rate:
            self.start_save_timer()
        if params.base_frame_id != old.base_frame_id:
            self.laser_poses.clear()

    # --- map ---
    def request_static_map(self) -> OccupancyGrid:
        rospy.loginfo("amcl: requesting the map from static_map")
        while not rospy.is_shutdown():
            try:
                rospy.wait_for_service("static_map", timeout=5.0)
                return rospy.ServiceProxy("static_map", GetMap)().map
            except (rospy.ROSException, rospy.ServiceException) as e:
                rospy.logwarn("amcl: static_map not available yet (%s)", e)
        sys.exit(0)

    def on_map(self, msg: OccupancyGrid) -> None:
        if self.have_map and self.params.first_map_only:
            return
        try:
            occ_map = conv.occupancy_map_from_msg(msg)
        except ValueError as e:
            rospy.logwarn_throttle(5.0, f"amcl: map dropped: {e}")
            return
        with self.lock:
            self.localizer.set_map(occ_map)
            if self.have_map and self.localizer.last_estimate is not None:
                p = self.params
                self.localizer.init_pose(self.localizer.last_estimate.pose, np.diag(
                    [p.initial_cov_xx, p.initial_cov_yy, p.initial_cov_aa]))
            self.have_map = True
        rospy.loginfo("amcl: map %d x %d at %.3f m/cell", occ_map.width, occ_map.height,
                      occ_map.resolution)

    # --- services and /initialpose ---
    def on_global_localization(self, _req):
        with self.lock:
            if self.localizer.occ_map is None:
                return EmptyResponse()
            self.localizer.global_localization()
            poses = self.localizer.pf.poses
        rospy.loginfo("amcl: global localization: %d particles over free space", len(poses))
        self.last_cloud_time = None  # shown at once, whatever gui_publish_rate
        self.publish_particles(poses, rospy.Time.now())
        return EmptyResponse()

    def on_nomotion_update(self, _req):
        with self.lock:
            self.localizer.request_nomotion_update()
        return EmptyResponse()

    def on_set_map(self, req):
        try:
            occ_map = conv.occupancy_map_from_msg(req.map)
            mean, cov = conv.initial_pose_from_msg(req.initial_pose)
        except ValueError as e:
            rospy.logwarn(f"amcl: set_map refused: {e}")
            return SetMapResponse(success=False)
        with self.lock:
            self.localizer.set_map(occ_map)
            self.localizer.init_pose(mean, cov)
            self.have_map = True
        return SetMapResponse(success=True)

    @quiet_at_shutdown  # its tf waits end in ROSInterruptException when the node shuts down
    def on_initial_pose(self, msg: PoseWithCovarianceStamped) -> None:
        if msg.header.frame_id.strip("/") != self.params.global_frame_id.strip("/"):
            rospy.logwarn_throttle(5.0, f"amcl: initial pose in frame '{msg.header.frame_id}' "
                                   f"dropped (expected '{self.params.global_frame_id}')")
            return
        try:
            mean, cov = conv.initial_pose_from_msg(msg)
        except ValueError as e:
            rospy.logwarn_throttle(5.0, f"amcl: initial pose dropped: {e}")
            return
        occ = self.localizer.occ_map
        if occ is not None:
            row, col = occ.world_to_cell(mean[0], mean[1])
            if not (0 <= row < occ.height and 0 <= col < occ.width):
                rospy.logwarn_throttle(5.0, f"amcl: initial pose ({mean[0]:.3g}, {mean[1]:.3g}) "
                                       f"dropped: off the map")
                return
        mean = self.carry_to_now(mean, msg.header.stamp)
        with self.lock:
            self.localizer.init_pose(mean, cov)
        rospy.loginfo("amcl: initial pose (%.3f, %.3f, %.3f)", *mean)

    def carry_to_now(self, mean: np.ndarray, stamp) -> np.ndarray:
        """Move a pose given at ``stamp`` by the odometry since then (as ROS amcl does)."""
        if stamp.is_zero():
            return mean
        try:
            then = self.odom_pose(stamp)
            now = self.odom_pose(rospy.Time(0))
        except tf2_ros.TransformException:
            return mean
        return compose(mean, relative(then, now))

    # --- scans: the per-scan steps ---
    @quiet_at_shutdown  # as on_initial_pose: tf waits, publishers closing
    def on_scan(self, msg: LaserScan) -> None:
        try:
            laser_pose = self.laser_pose(msg.header.frame_id)
            odom_pose = self.odom_pose(msg.header.stamp)
            scan = conv.scan_from_msg(msg, laser_pose)
        except (tf2_ros.TransformException, ValueError) as e:
            rospy.logwarn_throttle(5.0, f"amcl: scan dropped: {e}")
            return
        stamp, last = msg.header.stamp, self.last_scan_stamp
        self.last_scan_stamp = stamp
        with self.lock:
            if last is not None and stamp < last:
                rospy.logwarn(f"amcl: time went back from {last.to_sec():.3f} to "
                              f"{stamp.to_sec():.3f} s (simulator reset?): particles carried by "
                              f"the odometry's jump, map -> odom kept")
                self.localizer.odometry_restarted(odom_pose)
            est = self.localizer.process_scan(odom_pose, scan)
            poses = self.localizer.pf.poses if est is not None else None
        if est is not None:
            self.map_to_odom = est.map_to_odom
            self.publish_pose(est, msg.header.stamp)
            self.publish_particles(poses, msg.header.stamp)
        self.publish_map_to_odom(msg.header.stamp)

    def laser_pose(self, frame: str) -> tuple:
        if frame not in self.laser_poses:
            t = self.tf_buffer.lookup_transform(self.params.base_frame_id, frame, rospy.Time(0),
                                                _TF_TIMEOUT)
            self.laser_poses[frame] = tuple(pose2d_from_transform(t))
        return self.laser_poses[frame]

    def odom_pose(self, stamp) -> np.ndarray:
        t = self.tf_buffer.lookup_transform(self.params.odom_frame_id, self.params.base_frame_id,
                                            stamp, _TF_TIMEOUT)
        return pose2d_from_transform(t)

    def publish_pose(self, est: Estimate, stamp) -> None:
        self.pose_pub.publish(conv.pose_with_cov_msg(est.pose, est.cov,
                                                     self.params.global_frame_id, stamp))

    def publish_particles(self, poses: np.ndarray, stamp) -> None:
        rate = self.params.gui_publish_rate
        now = rospy.get_time()
        if rate > 0 and self.last_cloud_time is not None and now - self.last_cloud_time < 1 / rate:
            return
        self.last_cloud_time = now
        self.cloud_pub.publish(conv.particle_cloud_msg(poses, self.params.global_frame_id, stamp))

    def publish_map_to_odom(self, stamp) -> None:
        if self.map_to_odom is None or not self.params.tf_broadcast:
            return
        t = TransformStamped()
        t.header.frame_id = self.params.global_frame_id
        t.header.stamp = stamp + rospy.Duration(self.params.transform_tolerance)
        t.child_frame_id = self.params.odom_frame_id
        t.transform = transform_msg(self.map_to_odom)
        self.tf_broadcaster.sendTransform(t)

    def save_pose(self, _event) -> None:
        est = self.localizer.last_estimate
        if est is None:
            return
        for name, value in (("initial_pose_x", est.pose[0]), ("initial_pose_y", est.pose[1]),
                            ("initial_pose_a", est.pose[2]), ("initial_cov_xx", est.cov[0, 0]),
                            ("initial_cov_yy", est.cov[1, 1]), ("initial_cov_aa", est.cov[2, 2])):
            rospy.set_param("~" + name, float(value))


def main() -> int:
    return run("amcl", AmclParams, AmclNode, known=(RESTORE,))

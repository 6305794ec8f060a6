"""slam_gmapping: the GMapping RBPF (omni_slam.filter) as a drop-in for ROS's slam_gmapping node.

Each scan goes through the pipeline of ``slam_replay`` (:mod:`omni_slam.pipeline`): the
scan-matched odometry front end, then the particle filter on the corrected odometry;
``map -> odom`` is computed against the raw odometry from tf, so tf's odom -> base stays the
wheels' and map -> odom carries the correction.

ROS API: docs/slam.md#ros-api-slam_gmapping, generated from ``API`` below: slam_gmapping's
             names and defaults, and ours (the map updates, the front end, loop closure). With
             the front end, ``~srr`` .. ``~stt`` describe the wheel odometry (the front end's
             prior), as in slam_gmapping. A bad value is logged (fatal) and the node exits
             with 1.
dynamic_reconfigure: ``omni_slam.reconfigure.GMAPPING``'s parameters at ``~`` (ROS's slam_gmapping
             has none): used from the next scan.
Faults:      a scan whose beam count or frame differs from the first one's, or whose pose the
             odometry cannot give, is dropped with a throttled warning; NaN and short ranges are no
             readings, inf is no return (clears nothing unless ``~clear_no_return``); when the
             scans' stamps go back (a simulator reset) mapping starts again with a fresh map
             (log line).

The filter tracks the laser's origin with the base frame's orientation: beam angles are turned
into the base frame once (from the static base -> laser transform, so a yawed or upside-down
laser works), the odometry pose of the laser is odom -> base composed with the laser's offset.
"""
from __future__ import annotations

import sys
import threading

import numpy as np
import rospy
import tf2_ros
from map_msgs.msg import OccupancyGridUpdate
from nav_msgs.msg import MapMetaData, OccupancyGrid
from nav_msgs.srv import GetMap, GetMapResponse
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float64

from omni_common.api import NodeApi, ParamSet, Tf, Topic
from omni_common.conversions import (
    grid_to_msg,
    grid_update_msg,
    pose2d_from_transform,
    scan_problem,
    transform_stamped,
)
from omni_common.node import run
from omni_common.param_groups import classes_of
from omni_common.publisher_ros import TransformBroadcaster
from omni_common.reconfigure import RESTORE
from omni_common.reconfigure_ros import ReconfigureServer
from omni_common.se2 import compose
from omni_common.tf_ros import Buffer, TransformListener
from omni_common.timing_ros import published_timings
from omni_slam.conversions import scan_to_arrays
from omni_slam.map_updates import MapUpdatePolicy
from omni_slam.params import GMappingParams
from omni_slam.pipeline import SlamPipeline, StepReport
from omni_slam.reconfigure import GMAPPING

API = NodeApi(
    name="slam_gmapping", page="docs/slam.md",
    summary="The GMapping RBPF with a scan-matching front end and loop closure (drop-in for ROS's "
            "slam_gmapping).",
    params=tuple(ParamSet(cls, doc="" if i else "every group (the node's, the filter's, the "
                          "front end's, loop closure's) read flat from ~; GMAPPING's set is "
                          "reconfigurable at ~, used from the next scan")
                 for i, cls in enumerate(classes_of(GMappingParams))),
    subscribes=(Topic("scan", "sensor_msgs/LaserScan", "the laser scans"),),
    publishes=(
        Topic("map", "nav_msgs/OccupancyGrid", "latched; -1 unknown, 0 free, 100 occupied"),
        Topic("map_metadata", "nav_msgs/MapMetaData", "latched"),
        Topic("map_updates", "map_msgs/OccupancyGridUpdate", "ours: each map of the last one's "
              "size and origin as the window of the cells it changed, before the whole map"),
        Topic("~entropy", "std_msgs/Float64", "entropy of the particle weights (latched)"),
        Topic("~timing", "std_msgs/String", "latched JSON timings of filter_update, a scan that "
              "updated the particles, and map_update, one map built and published",
              computed="omni_common.timing_ros.published_timings")),
    services=(Topic("dynamic_map", "nav_msgs/GetMap", "the latest map"),),
    tf_provides=(Tf("~map_frame", "~odom_frame", "every ~transform_publish_period"),),
    tf_needs=(Tf("~odom_frame", "~base_frame", "the odometry"),
              Tf("~base_frame", "the scan's frame", "the laser on the robot")))

ODOM_WAIT = 1.0  # [s] (sim time) a scan waits at most for the odometry of its time
# [-] scans queued while the node is busy (an update, a map, numba compiling its kernels on the
# first scans with a cold cache): 20 s of a 5 Hz lidar. A filter fed a different set of scans
# draws a different map, so the replay of the same run no longer agrees (docs/slam.md)
SCAN_QUEUE = 100
# [s] (sim time) of odometry kept for the scans: a node that has fallen behind this far drops the
# scans it has not read yet for want of their odometry. rospy reads a subscription only between
# callbacks, so scans wait in the socket too, beyond SCAN_QUEUE: in a fresh-clone make test the
# node ran 30-38 s behind at 2x real time and, with 30 s kept, dropped scans (docs/slam.md)
TF_CACHE = 300.0


def beam_angles_in_base(angles: np.ndarray, rotation) -> np.ndarray:
    """Beam angles [rad] of the laser frame expressed in the base frame (3x3 ``rotation``).

    A 3-D rotation of the beams' directions projected on the base's plane (a laser mounted
    upside down mirrors them), not a planar transform: omni_common.se2 has no equivalent."""
    c, s = np.cos(angles), np.sin(angles)
    return np.arctan2(rotation[1, 0] * c + rotation[1, 1] * s,
                      rotation[0, 0] * c + rotation[0, 1] * s)


class SlamGmappingNode:
    def __init__(self, params: GMappingParams):
        self.params = params
        self.lock = threading.Lock()
        self.slam: SlamPipeline | None = None
        self.laser_offset = np.zeros(3)       # laser origin in the base frame (x, y, 0)
        self.angles: np.ndarray | None = None
        self.map_msg = None
        self.map_policy = MapUpdatePolicy(params.node.map_full_every,
                                          params.node.publish_map_updates)
        self.last_map_update = None
        self.last_tf_stamp = None
        self.scan_count = 0
        self.tf_buffer = Buffer(cache_time=rospy.Duration(TF_CACHE))
        self.tf_listener = TransformListener(self.tf_buffer)
        self.tf_broadcaster = TransformBroadcaster()  # direct (omni_common.publisher_ros)
        self.map_pub = rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True)
        self.meta_pub = rospy.Publisher("map_metadata", MapMetaData, queue_size=1, latch=True)
        # not latched: a window means nothing to a subscriber without the maps before it
        self.update_pub = rospy.Publisher("map_updates", OccupancyGridUpdate, queue_size=10)
        self.entropy_pub = rospy.Publisher("~entropy", Float64, queue_size=1, latch=True)
        self.timings = published_timings()
        self.service = rospy.Service("dynamic_map", GetMap, self.handle_map_request)
        self.tf_timer = None
        self.start_tf_timer()
        self.pending: GMappingParams | None = None  # from dynamic_reconfigure, for the next scan
        self.reconfigure = ReconfigureServer(GMAPPING, params, self.on_reconfigure)
        self.last_scan_stamp = None
        # last: a scan may arrive at once, and its callback needs all of the above
        self.last_seq: int | None = None
        self.scans_lost = 0
        self.scan_sub = rospy.Subscriber("scan", LaserScan, self.scan_callback,
                                         queue_size=SCAN_QUEUE)

    def start_tf_timer(self) -> None:
        if self.tf_timer is not None:
            self.tf_timer.shutdown()
        period = self.params.node.transform_publish_period
        self.tf_timer = rospy.Timer(rospy.Duration(period), lambda _e: self.publish_map_to_odom(),
                                    reset=True) if period > 0 else None

    def on_reconfigure(self, params: GMappingParams) -> None:
        self.pending = params

    def apply_reconfigure(self) -> None:
        """The parameters dynamic_reconfigure changed, from this scan on."""
        new, self.pending = self.pending, None
        if new is None:
            return
        period = self.params.node.transform_publish_period
        # maxRange / maxUrange stay as resolved from the first scan
        self.params = new.replace(maxRange=self.params.filter.maxRange,
                                  maxUrange=self.params.filter.maxUrange)
        if self.slam is not None:
            with self.lock:
                self.slam.reconfigure(self.params)
        if self.params.node.transform_publish_period != period:
            self.start_tf_timer()

    # --- scans: the callback's steps ---
    def scan_callback(self, scan) -> None:
        self.apply_reconfigure()
        if not self.accept_scan(scan):
            return
        ranges = self.scan_ranges(scan)
        if ranges is None:
            return
        odom_pose = self.laser_odom_pose(scan.header.stamp)
        if odom_pose is None:
            return
        report = self.step_pipeline(odom_pose, ranges, scan.header.stamp)
        if report.updated:
            self.entropy_pub.publish(report.entropy)
            self.publish_map_if_due(scan.header.stamp)

    def accept_scan(self, scan) -> bool:
        """A valid scan, not throttled away, with the mapper built (on the first one)."""
        problem = scan_problem(scan)
        if problem:
            rospy.logwarn_throttle(5.0, f"slam_gmapping: scan dropped: {problem}")
            return False
        self.count_lost(scan.header.seq)
        self.scan_count += 1
        if self.scan_count % self.params.node.throttle_scans != 0:
            return False
        self.restart_if_time_went_back(scan.header.stamp)
        return self.slam is not None or self.init_mapper(scan)

    def scan_ranges(self, scan) -> np.ndarray | None:
        """The ranges [m] of a scan from the mapper's laser with its beam count, else None."""
        if scan.header.frame_id != self.laser_frame:
            rospy.logwarn_throttle(5.0, f"slam_gmapping: scan in frame "
                                        f"{scan.header.frame_id!r} dropped, the mapper's laser is "
                                        f"{self.laser_frame!r}")
            return None
        _angles, ranges = scan_to_arrays(scan)
        if len(ranges) != len(self.angles):
            rospy.logwarn_throttle(5.0, f"slam_gmapping: scan with {len(ranges)} beams dropped, "
                                        f"expected {len(self.angles)}")
            return None
        return ranges

    def step_pipeline(self, odom_pose: np.ndarray, ranges: np.ndarray, stamp) -> StepReport:
        """The reading through the front end, the filter and loop closure (timed, logged)."""
        with self.lock:
            report = self.slam.process(odom_pose, ranges, stamp.to_sec())
        if report.updated:
            self.timings.record("filter_update", report.wall_s, report.cpu_s)
        if report.loop_closed:
            rospy.loginfo(f"slam_gmapping: loop closed at update {report.update}: "
                          f"{report.correction[0]:.3f} m, "
                          f"{np.degrees(report.correction[1]):.2f} deg "
                          f"({report.closures} closures, {report.loop_edges} loop edges)")
        return report

    def count_lost(self, seq: int) -> None:
        """Scans the subscriber's queue dropped (gaps in header.seq): a throttled warning."""
        last, self.last_seq = self.last_seq, seq
        if last is None or not last < seq <= last + 1000:  # first, or the publisher restarted
            return
        if seq > last + 1:
            self.scans_lost += seq - last - 1
            rospy.logwarn_throttle(10.0, f"slam_gmapping: {self.scans_lost} scans lost so far "
                                         f"(the node fell behind by more than {SCAN_QUEUE})")

    def restart_if_time_went_back(self, stamp) -> None:
        """Scans older than the last one (a simulator reset, a restarted bag): the odometry
        starts again, so the filter does too, with a fresh map (log line)."""
        last, self.last_scan_stamp = self.last_scan_stamp, stamp
        if last is None or stamp >= last or self.slam is None:
            return
        rospy.logwarn(f"slam_gmapping: time went back from {last.to_sec():.3f} to "
                      f"{stamp.to_sec():.3f} s (simulator reset?): mapping starts again")
        with self.lock:
            self.slam = None
            self.last_map_update = None
            self.last_tf_stamp = None
            self.map_policy.reset()

    def init_mapper(self, scan) -> bool:
        """Laser geometry from tf and the first scan; build the filter."""
        base_frame = self.params.node.base_frame
        try:
            t = self.tf_buffer.lookup_transform(base_frame, scan.header.frame_id,
                                                scan.header.stamp, rospy.Duration(1.0))
        except tf2_ros.TransformException as e:
            rospy.logwarn_throttle(5.0, f"slam_gmapping: no tf {base_frame} -> "
                                        f"{scan.header.frame_id}: {e}")
            return False
        q = t.transform.rotation
        rot = _rotation_matrix(q.x, q.y, q.z, q.w)
        n = len(scan.ranges)
        raw = scan.angle_min + scan.angle_increment * np.arange(n)
        self.angles = beam_angles_in_base(raw, rot)
        self.laser_offset = np.array([t.transform.translation.x, t.transform.translation.y, 0.0])
        self.laser_frame = scan.header.frame_id
        self.params = self.params.resolve_ranges(scan.range_max)
        f = self.params.filter
        self.slam = SlamPipeline(self.params, self.angles, np.random.default_rng(f.seed))
        rospy.loginfo(f"slam_gmapping: laser {scan.header.frame_id}, {n} beams, maxRange "
                      f"{f.maxRange:.2f} m, maxUrange {f.maxUrange:.2f} m, "
                      f"{f.particles} particles")
        return True

    def laser_odom_pose(self, stamp):
        """Pose of the laser origin (base orientation) in the odom frame, or None."""
        p = self.params.node
        try:
            # as slam_gmapping's tf MessageFilter (5 scans queued): wait for the odometry of
            # the scan's time, up to ODOM_WAIT; on a loaded machine tf came up to 0.37 s behind
            # the scans, and a 0.2 s wait dropped them. Only a scan newer than the latest
            # odometry waits: one older than the buffer never gets it, and waiting ODOM_WAIT
            # for each such scan kept a node that had fallen behind from ever catching up
            # (make demo on a loaded machine: 220 s behind and growing)
            wait = rospy.Duration(ODOM_WAIT)
            try:
                latest = self.tf_buffer.lookup_transform(p.odom_frame, p.base_frame,
                                                         rospy.Time(0)).header.stamp
                if stamp <= latest:
                    wait = rospy.Duration(0)
            except tf2_ros.TransformException:
                pass  # no odometry yet: wait for it
            t = self.tf_buffer.lookup_transform(p.odom_frame, p.base_frame, stamp, wait)
        except tf2_ros.TransformException as e:
            rospy.logwarn_throttle(5.0, f"slam_gmapping: scan dropped, no odometry: {e}")
            return None
        except rospy.ROSInterruptException:  # shutting down while waiting for the transform
            return None
        return compose(pose2d_from_transform(t), self.laser_offset)

    # --- outputs ---
    def publish_map_to_odom(self) -> None:
        p = self.params.node
        stamp = rospy.Time.now() + rospy.Duration(p.tf_delay)
        if stamp == self.last_tf_stamp:  # sim time may not have advanced since the last one
            return
        self.last_tf_stamp = stamp
        map_to_odom = self.slam.map_to_odom if self.slam is not None else np.zeros(3)
        self.tf_broadcaster.sendTransform(
            transform_stamped(map_to_odom, p.map_frame, p.odom_frame, stamp))

    def publish_map_if_due(self, stamp) -> None:
        """A map after an update, once ``map_update_interval`` has passed since the last."""
        if (self.last_map_update is None or (stamp - self.last_map_update).to_sec()
                > self.params.node.map_update_interval):
            with self.timings.measure("map_update"):
                self.update_map(stamp)
            self.last_map_update = stamp

    def update_map(self, stamp) -> None:
        frame, delta = self.params.node.map_frame, self.params.filter.delta
        with self.lock:  # the map kept from the last one, traced again where it changed
            data, (xmin, ymin) = self.slam.map_data()
            data = data.copy()
        origin = (xmin, ymin, 0.0)
        msg = grid_to_msg(data, delta, origin, frame, stamp)
        self.map_msg = msg  # dynamic_map answers with the latest map, sent whole or not
        out = self.map_policy.next(data, origin)
        if out.window is not None:
            x0, y0, x1, y1 = out.window
            self.update_pub.publish(grid_update_msg(data[y0:y1, x0:x1], x0, y0, frame, stamp))
        if out.full:
            self.map_pub.publish(msg)
            self.meta_pub.publish(msg.info)

    def handle_map_request(self, _req):
        if self.map_msg is None:
            raise rospy.ServiceException("slam_gmapping: no map yet")
        return GetMapResponse(map=self.map_msg)


def _rotation_matrix(x: float, y: float, z: float, w: float) -> np.ndarray:
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def main() -> int:
    return run("slam_gmapping", GMappingParams, SlamGmappingNode, known=(RESTORE,))


if __name__ == "__main__":
    sys.exit(main())

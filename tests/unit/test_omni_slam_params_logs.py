"""Parameters (ROS names and defaults), CARMEN reading, the Kuemmerle metric, replay placement."""
from pathlib import Path

import numpy as np
import pytest
import yaml

from omni_common.se2 import compose, relative
from omni_eval.trajectory_metrics import metric, relation_errors
from omni_slam.io.carmen import LogFormatError, read_carmen
from omni_slam.params import GMappingParams, from_mapping

REPO = Path(__file__).resolve().parents[2]

# slam_gmapping's documented defaults (ROS wiki "gmapping", gmapping 1.4)
ROS_DEFAULTS = dict(
    throttle_scans=1, base_frame="base_link", map_frame="map", odom_frame="odom",
    map_update_interval=5.0, maxUrange=None, sigma=0.05, kernelSize=1, lstep=0.05, astep=0.05,
    iterations=5, lsigma=0.075, ogain=3.0, lskip=0, minimumScore=0.0, srr=0.1, srt=0.2,
    str=0.1, stt=0.2, linearUpdate=1.0, angularUpdate=0.5, temporalUpdate=-1.0,
    resampleThreshold=0.5, particles=30, xmin=-100.0, ymin=-100.0, xmax=100.0, ymax=100.0,
    delta=0.05, llsamplerange=0.01, llsamplestep=0.01, lasamplerange=0.005,
    lasamplestep=0.005, transform_publish_period=0.05, occ_thresh=0.25, maxRange=None)


def test_defaults_are_slam_gmappings():
    p = GMappingParams().values()
    for name, value in ROS_DEFAULTS.items():
        assert p[name] == value, name


def test_report_yaml_loads_unchanged():
    values = yaml.safe_load((REPO / "omni_slam/config/gmapping_params.yaml").read_text())
    p = from_mapping(values).validate()
    flat = p.values()
    for name, value in values.items():
        assert flat[name] == value, name
    f = p.filter
    assert (f.particles, f.maxUrange, f.minimumScore, f.xmin) == (100, 3.0, 50.0, -10.0)


@pytest.mark.parametrize("field,value", [("particles", 0), ("sigma", -1.0), ("kernelSize", 1.5),
                                         ("resampleThreshold", 2.0), ("xmax", -200.0),
                                         ("delta", float("nan")), ("base_frame", "")])
def test_validate_names_the_bad_parameter(field, value):
    with pytest.raises(ValueError, match=field):
        GMappingParams().replace(**{field: value}).validate()


def test_from_mapping_rejects_wrong_types_and_resolves_ranges():
    with pytest.raises(ValueError, match="sigma"):
        from_mapping({"sigma": "wide"})
    p = from_mapping({"delta": 1}).resolve_ranges(5.0).filter
    assert p.delta == 1.0 and isinstance(p.delta, float)
    assert p.maxRange == pytest.approx(4.99) and p.maxUrange == pytest.approx(4.99)
    q = GMappingParams.flat(maxUrange=3.0).resolve_ranges(5.0).filter
    assert (q.maxRange, q.maxUrange) == (pytest.approx(4.99), 3.0)


CARMEN = ("""# a comment
PARAM robot_frontlaser_offset 0.0 nohost 0
ODOM 0.1 0.2 0.3 0.0 0.0 0.0 100.5 nohost 0.0
FLASER 4 1.0 2.0 3.0 4.0 0.5 0.6 0.7 0.5 0.6 0.7 101.25 nohost 0.1
""" + "ROBOTLASER1 0 -1.5 3.0 1.0 8.0 0.01 0 3 1.5 2.5 3.5 0 1.0 2.0 0.1 1.1 2.1 0.2 "
          "0.0 0.0 0.5 0.5 0.0 102.5 nohost 0.2\n")


def test_read_carmen_lines(tmp_path):
    log = tmp_path / "a.clf"
    log.write_text(CARMEN)
    lasers, odoms = read_carmen(log)
    assert len(lasers) == 2 and len(odoms) == 1
    assert odoms[0].stamp == 100.5 and odoms[0].pose.tolist() == [0.1, 0.2, 0.3]
    f, r = lasers
    np.testing.assert_allclose(f.angles, -np.pi / 2 + np.pi / 4 * np.arange(4))
    assert f.ranges.tolist() == [1.0, 2.0, 3.0, 4.0] and f.odom.tolist() == [0.5, 0.6, 0.7]
    assert f.stamp == 101.25
    np.testing.assert_allclose(r.angles, [-1.5, -0.5, 0.5])
    assert r.ranges.tolist() == [1.5, 2.5, 3.5] and r.odom.tolist() == [1.0, 2.0, 0.1]
    assert r.stamp == 102.5


def test_malformed_carmen_line_names_file_and_line(tmp_path):
    log = tmp_path / "b.clf"
    log.write_text(CARMEN + "FLASER 3 1.0 2.0\n" + CARMEN)  # not the last line: an error
    with pytest.raises(LogFormatError, match=r"b\.clf:6: malformed FLASER"):
        read_carmen(log)
    with pytest.raises(LogFormatError, match="missing.clf"):
        read_carmen(tmp_path / "missing.clf")


def test_metric_zero_for_the_truth_and_known_for_a_perturbation():
    rng = np.random.default_rng(0)
    stamps = np.arange(50) * 0.2 + 1000.0
    steps = rng.normal([0.1, 0.0, 0.05], [0.05, 0.02, 0.1], size=(50, 3))
    poses = [np.zeros(3)]
    for s in steps[1:]:
        poses.append(compose(poses[-1], s))
    poses = np.array(poses)
    pairs = rng.integers(0, 50, size=(30, 2))
    rel = relative(poses[pairs[:, 0]], poses[pairs[:, 1]])
    relations = np.column_stack([stamps[pairs[:, 0]], stamps[pairs[:, 1]], rel[:, 0], rel[:, 1],
                                 np.zeros(30), np.zeros(30), np.zeros(30), rel[:, 2]])
    m = metric(stamps, poses, relations)
    assert m["trans_mean"] < 1e-12 and m["rot_mean"] < 1e-9
    # rotating and moving the whole trajectory leaves every relation unchanged
    moved = compose(np.array([3.0, -2.0, 1.0]), poses)
    assert metric(stamps, moved, relations)["trans_mean"] < 1e-9
    # a 0.1 m jump after pose 25 along x in the world frame
    jumped = poses.copy()
    jumped[25:, 0] += 0.1
    trans, rot = relation_errors(stamps, jumped, relations)
    crosses = (pairs[:, 0] < 25) != (pairs[:, 1] < 25)
    np.testing.assert_allclose(trans[crosses], 0.1, atol=1e-9)
    np.testing.assert_allclose(trans[~crosses], 0.0, atol=1e-9)
    with pytest.raises(ValueError, match="no trajectory pose"):
        metric(stamps[:10], poses[:10], relations)


def test_read_rosbag_scans_with_odometry(tmp_path):
    rosbag = pytest.importorskip("rosbag")
    import rospy
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import LaserScan

    from omni_common.se2 import quaternion_from_yaw
    from omni_slam.io.bagfile_ros import read_rosbag
    path = tmp_path / "run.bag"
    with rosbag.Bag(str(path), "w") as bag:
        for k in range(11):
            o = Odometry()
            o.header.stamp = rospy.Time.from_sec(10.0 + 0.1 * k)
            o.header.frame_id, o.child_frame_id = "odom", "base_footprint"
            o.pose.pose.position.x = 0.1 * k
            q = quaternion_from_yaw(0.05 * k)
            (o.pose.pose.orientation.x, o.pose.pose.orientation.y, o.pose.pose.orientation.z,
             o.pose.pose.orientation.w) = q
            bag.write("/odom", o, o.header.stamp)
        s = LaserScan()
        s.header.stamp, s.header.frame_id = rospy.Time.from_sec(10.25), "sensor_lidar"
        s.angle_min, s.angle_increment, s.range_min, s.range_max = -1.0, 0.5, 0.1, 5.0
        s.ranges = [1.0, float("inf"), float("nan"), 0.05, 7.0]
        bag.write("/scan", s, s.header.stamp)
    (r,) = read_rosbag(path)
    assert r.stamp == pytest.approx(10.25)
    np.testing.assert_allclose(r.angles, [-1.0, -0.5, 0.0, 0.5, 1.0])
    np.testing.assert_allclose(r.odom, [0.25, 0.0, 0.125], atol=1e-9)
    assert r.ranges[0] == 1.0 and np.isposinf(r.ranges[1]) and np.isposinf(r.ranges[4])
    assert np.isnan(r.ranges[2]) and np.isnan(r.ranges[3])

"""Property-based tests (hypothesis): random and hostile messages and files into each node's
conversions and core entry points. Whatever comes in, an entry point either accepts it and keeps
its invariants (finite outputs, wheel limits, angles in [-pi, pi], grids with map values), or
refuses it the declared way (``Rejected``, ``ValueError``, ``MapFileError`` naming the file):
never another exception, never a NaN passed on.

The messages are real ROS message objects (no master needed). Each test runs 60 to 200 examples
(10 to 20 s for the file on an idle machine).
"""
from __future__ import annotations

import math
import os

import numpy as np
import pytest
import rospy
from geometry_msgs.msg import Twist
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from nav_msgs.msg import OccupancyGrid, Odometry
from sensor_msgs.msg import Imu, JointState
from std_msgs.msg import Float64

from omni_common.conversions import grid_from_msg, pose2d_from_pose, twist_from_msg
from omni_kinematics.ik import IkParams, WheelCommander
from omni_kinematics.kinematics import default_drive
from omni_odometry.conversions import (
    MAX_YAW_RATE,
    ImuSample,
    JointSample,
    Rejected,
    ground_truth_from_msg,
    imu_from_msg,
    joints_from_msg,
)
from omni_odometry.odometry import WheelOdometry
from omni_odometry.params import OdometryParams
from omni_sim.conversions import command_value
from omni_slam.io.map_files import MapFileError, load_map, save_map

# Deterministic examples by default (the same in every run and in CI); a random search of N
# examples per test with OMNI_HYPOTHESIS_EXAMPLES=N (1500 found nothing when this was written).
_EXPLORE = os.environ.get("OMNI_HYPOTHESIS_EXAMPLES")
SETTINGS = settings(max_examples=int(_EXPLORE or 200), derandomize=_EXPLORE is None,
                    deadline=None, database=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])
FILE_SETTINGS = settings(SETTINGS, max_examples=60)   # each example writes files
KIN, MAPPING = default_drive()
RIMS = list(MAPPING.rim_joint_names)
OTHER_JOINTS = ['joint_1_link', 'joint_2_link', 'front_left_roller_0_joint', 'typo_rim_joint']

# any float, the hostile ones made likely: NaN, +-inf, huge, tiny, zero
ANY_FLOAT = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                      st.sampled_from([0.0, -0.0, 1e308, -1e308, 1e-300, math.nan, math.inf,
                                       -math.inf]),
                      st.floats(-10.0, 10.0))
SANE_FLOAT = st.floats(-50.0, 50.0, allow_nan=False)
STAMP = st.one_of(st.just(rospy.Time(0)),
                  st.builds(rospy.Time, st.integers(0, 10**6), st.integers(0, 999_999_999)))


# --- omni_ik: /cmd_vel -> wheel commands -------------------------------------------------
@SETTINGS
@given(commands=st.lists(st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT), min_size=1, max_size=8),
       max_wheel_speed=st.floats(0.1, 1000.0))
def test_ik_wheel_commands_are_finite_and_within_the_limit(commands, max_wheel_speed):
    cmd = WheelCommander(KIN, MAPPING, IkParams(max_wheel_speed=max_wheel_speed))
    for k, (vx, vy, wz) in enumerate(commands):
        msg = Twist()
        msg.linear.x, msg.linear.y, msg.angular.z = vx, vy, wz
        twist = twist_from_msg(msg)
        reason = cmd.set_command(float(k), twist)
        wheels = cmd.joint_velocities(float(k))
        assert wheels.shape == (4,) and np.all(np.isfinite(wheels))
        assert np.max(np.abs(wheels)) <= max_wheel_speed * (1 + 1e-9)
        if reason is None:           # accepted: the wheels drive the commanded direction
            body = KIN.forward(MAPPING.from_joints(wheels))
            scale = cmd.saturation()
            assert 0.0 < scale <= 1.0 or np.all(twist == 0.0)
            np.testing.assert_allclose(body, twist * scale, rtol=1e-6, atol=1e-9)
        else:
            assert isinstance(reason, str) and reason


@SETTINGS
@given(value=ANY_FLOAT)
def test_sim_wheel_command_is_finite_or_dropped(value):
    v = command_value(Float64(value))
    assert (v is None) == (not math.isfinite(value))


# --- omni_odometry: joint states, IMU, ground truth ---------------------------------------
@st.composite
def joint_states(draw):
    """A JointState with the rims missing, repeated or shuffled among other joints; positions
    and velocities of any length and any value."""
    names = draw(st.lists(st.sampled_from(RIMS + OTHER_JOINTS), max_size=9))
    if draw(st.booleans()):
        names = draw(st.permutations(RIMS + draw(st.lists(st.sampled_from(OTHER_JOINTS),
                                                          max_size=3, unique=True))))
    n = len(names)
    size = draw(st.one_of(st.just(n), st.integers(0, n + 2)))
    pos = draw(st.lists(st.one_of(SANE_FLOAT, ANY_FLOAT), min_size=size, max_size=size))
    vel = draw(st.lists(st.one_of(SANE_FLOAT, ANY_FLOAT), min_size=0, max_size=n + 1))
    msg = JointState(name=names, position=pos, velocity=vel)
    msg.header.stamp = draw(STAMP)
    return msg


@SETTINGS
@given(msg=joint_states())
def test_joint_states_are_picked_by_name_or_rejected_with_a_reason(msg):
    out = joints_from_msg(msg, RIMS)
    if out is None:  # none of the rims: another publisher's message, ignored
        assert not set(RIMS) & set(msg.name)
        return
    assert set(RIMS) & set(msg.name)
    if isinstance(out, Rejected):
        assert out.reason
        return
    assert isinstance(out, JointSample) and out.stamp > 0.0
    assert np.all(np.isfinite(out.positions))
    expected = [msg.position[max(i for i, n in enumerate(msg.name) if n == rim)] for rim in RIMS]
    np.testing.assert_array_equal(out.positions, expected)   # by name, whatever the order
    assert out.velocities is None or np.all(np.isfinite(out.velocities))


@st.composite
def imu_messages(draw):
    msg = Imu()
    msg.header.stamp = draw(STAMP)
    o = msg.orientation
    o.x, o.y, o.z, o.w = draw(st.one_of(
        st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT),
        st.just((0.0, 0.0, 0.0, 0.0)),
        st.tuples(st.just(0.0), st.just(0.0), st.floats(-1, 1), st.floats(-1, 1))))
    msg.orientation_covariance = [draw(st.sampled_from([-1.0, 0.0, 1e-4]))] + [0.0] * 7 + \
        [draw(ANY_FLOAT)]
    msg.angular_velocity.z = draw(ANY_FLOAT)
    msg.angular_velocity_covariance = [draw(st.sampled_from([-1.0, 0.0]))] + [0.0] * 8
    return msg


@SETTINGS
@given(msg=imu_messages())
def test_imu_gives_finite_values_or_is_rejected(msg):
    out = imu_from_msg(msg)
    if isinstance(out, Rejected):
        assert out.reason
        return
    assert isinstance(out, ImuSample)
    assert out.yaw_rate is None or abs(out.yaw_rate) <= MAX_YAW_RATE
    assert out.yaw is None or -math.pi <= out.yaw <= math.pi
    assert out.yaw_variance is None or (math.isfinite(out.yaw_variance) and out.yaw_variance > 0)
    assert out.yaw is not None or out.yaw_rate is not None
    given_orientation = msg.orientation_covariance[0] != -1.0
    rate = msg.angular_velocity.z
    given_rate = msg.angular_velocity_covariance[0] != -1.0 and math.isfinite(rate)
    impossible_rate = given_rate and abs(rate) > MAX_YAW_RATE
    assert ((out.yaw is None and given_orientation) or impossible_rate) == bool(out.note)


@SETTINGS
@given(values=st.tuples(*[ANY_FLOAT] * 9), frame=st.sampled_from(['world', '/world', 'odom', '']))
def test_ground_truth_is_finite_or_rejected(values, frame):
    msg = Odometry()
    msg.header.frame_id = frame
    msg.header.stamp = rospy.Time(3)
    p, o, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    p.x, p.y, o.x, o.y, o.z, o.w, tw.linear.x, tw.linear.y, tw.angular.z = values
    out = ground_truth_from_msg(msg, 'world')
    if isinstance(out, Rejected):
        return
    _, pose, twist = out
    assert np.all(np.isfinite(pose)) and np.all(np.isfinite(twist))
    assert -math.pi <= pose[2] <= math.pi


@settings(SETTINGS, max_examples=100)
@given(msgs=st.lists(st.one_of(joint_states(), imu_messages()), min_size=1, max_size=20),
       mode=st.sampled_from(['encoders', 'encoders_imu']))
def test_odometry_stays_finite_and_bounded_whatever_it_is_fed(msgs, mode):
    """The node's path: conversion, then the core; the pose never becomes NaN, its heading
    stays wrapped, and no step moves the base faster than max_joint_speed allows."""
    params = OdometryParams(mode=mode)
    odo = WheelOdometry(KIN, MAPPING, params)
    # a rim at max_joint_speed moves the base at most r * max_joint_speed / (min singular value)
    bound = np.linalg.norm(KIN.forward_matrix, 2) * params.max_joint_speed
    last = None
    for msg in msgs:
        if isinstance(msg, JointState):
            s = joints_from_msg(msg, RIMS)
            if s is None or isinstance(s, Rejected):
                continue
            out = odo.add_joints(s.stamp, s.positions, s.velocities)
        else:
            s = imu_from_msg(msg)
            if isinstance(s, Rejected):
                continue
            out = odo.add_imu(s.stamp, s.yaw_rate, s.yaw, s.yaw_variance)
        for est in out:
            assert np.all(np.isfinite(est.pose)) and np.all(np.isfinite(est.twist))
            assert -math.pi <= est.pose[2] <= math.pi
            assert np.all(np.linalg.eigvalsh(est.pose_covariance) >= -1e-12)
            assert np.hypot(*est.twist[:2]) <= bound * (1 + 1e-9)
            if last is not None and est.stamp > last.stamp:
                step = np.hypot(*(est.pose[:2] - last.pose[:2]))
                assert step <= bound * (est.stamp - last.stamp) * (1 + 1e-6) + 1e-9
            last = est


# --- OccupancyGrid messages (map_saver, amcl, costmaps) ----------------------------------
@SETTINGS
@given(width=st.integers(0, 40), height=st.integers(0, 40), extra=st.integers(-3, 3),
       resolution=ANY_FLOAT, origin=st.tuples(ANY_FLOAT, ANY_FLOAT),
       quat=st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT, ANY_FLOAT))
def test_grid_messages_are_whole_or_rejected(width, height, extra, resolution, origin, quat):
    msg = OccupancyGrid()
    msg.info.width, msg.info.height, msg.info.resolution = width, height, resolution
    msg.info.origin.position.x, msg.info.origin.position.y = origin
    o = msg.info.origin.orientation
    o.x, o.y, o.z, o.w = quat
    msg.data = [((i * 37) % 102) - 1 for i in range(max(0, width * height + extra))]
    try:
        data, res, org = grid_from_msg(msg)
    except ValueError as e:
        assert str(e)
        return
    assert data.shape == (height, width) and len(msg.data) == width * height
    assert res > 0.0 and math.isfinite(res)
    assert np.all((data >= -1) & (data <= 100))
    assert np.all(np.isfinite(org)) and -math.pi <= org[2] <= math.pi
    np.testing.assert_allclose(org[:2], origin)


# --- map files (map_server) ---------------------------------------------------------------
GRID_VALUES = st.sampled_from([-1, 0, 100])


@FILE_SETTINGS
@given(grid=st.integers(1, 30).flatmap(lambda h: st.integers(1, 30).flatmap(
    lambda w: st.lists(GRID_VALUES, min_size=h * w, max_size=h * w).map(
        lambda v: np.array(v, np.int8).reshape(h, w)))),
       resolution=st.floats(0.001, 10.0), origin=st.tuples(*[st.floats(-1e4, 1e4)] * 3))
def test_saved_maps_load_back_cell_for_cell(tmp_path, grid, resolution, origin):
    _, yml = save_map(tmp_path / "m", grid, resolution, origin)
    m = load_map(yml)
    np.testing.assert_array_equal(m.data, grid)
    assert m.resolution == pytest.approx(resolution, rel=1e-5, abs=1e-6)
    np.testing.assert_allclose(m.origin, origin, atol=1e-6)


YAML_VALUES = st.one_of(st.none(), st.booleans(), st.integers(-5, 5), ANY_FLOAT,
                        st.text(max_size=8), st.lists(ANY_FLOAT, max_size=4))
FIELDS = ["image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh", "mode"]


@FILE_SETTINGS
@given(fields=st.dictionaries(st.sampled_from(FIELDS), YAML_VALUES),
       keep=st.sets(st.sampled_from(FIELDS)))
def test_map_yaml_with_any_fields_loads_or_names_the_file(tmp_path, fields, keep):
    import yaml
    (tmp_path / "g.pgm").write_bytes(b"P5\n3 2\n255\n" + bytes([0, 205, 254, 254, 0, 205]))
    desc = {"image": "g.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
            "occupied_thresh": 0.65, "free_thresh": 0.196}
    desc.update({k: v for k, v in fields.items() if k not in keep})
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(desc))
    try:
        m = load_map(path)
    except MapFileError as e:
        assert str(path) in str(e) or "g.pgm" in str(e) or str(tmp_path) in str(e)
        return
    assert m.data.shape == (2, 3) and m.resolution > 0
    assert np.all(np.isin(m.data, [-1, 0, 100])) or m.mode != "trinary"


@FILE_SETTINGS
@given(payload=st.one_of(st.binary(max_size=64),
                         st.binary(max_size=40).map(lambda b: b"P5\n3 2\n255\n" + b),
                         st.tuples(st.integers(0, 5000), st.integers(0, 5000),
                                   st.integers(0, 70000), st.binary(max_size=30)).map(
                             lambda t: f"P5\n{t[0]} {t[1]}\n{t[2]}\n".encode() + t[3])))
def test_map_image_of_any_bytes_loads_or_names_the_image(tmp_path, payload):
    (tmp_path / "g.pgm").write_bytes(payload)
    (tmp_path / "m.yaml").write_text("image: g.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                     "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    try:
        m = load_map(tmp_path / "m.yaml")
    except MapFileError as e:
        assert str(tmp_path / "g.pgm") in str(e)
        return
    assert m.data.size > 0 and np.all(np.isin(m.data, [-1, 0, 100]))


def test_pose_conversion_of_a_zero_quaternion_is_finite():
    """pose2d_from_pose underlies goals and initial poses: a zero quaternion gives yaw 0, not
    NaN (the nodes reject it before, by quaternion_is_valid)."""
    from geometry_msgs.msg import Pose
    assert np.all(np.isfinite(pose2d_from_pose(Pose())))


# --- laser scans (amcl, costmaps, slam_gmapping) ------------------------------------------
@st.composite
def laser_scans(draw):
    from sensor_msgs.msg import LaserScan
    msg = LaserScan()
    n = draw(st.integers(0, 40))
    msg.angle_min = draw(st.one_of(st.just(-math.pi), ANY_FLOAT))
    msg.angle_increment = draw(st.one_of(st.just(2 * math.pi / 40), ANY_FLOAT))
    extra = draw(st.sampled_from([0, 0, 0, 1, -5, 7]))
    msg.angle_max = msg.angle_min + (n - 1 + extra) * msg.angle_increment
    msg.range_min = draw(st.one_of(st.just(0.12), ANY_FLOAT))
    msg.range_max = draw(st.one_of(st.just(5.0), ANY_FLOAT))
    msg.ranges = draw(st.lists(st.one_of(st.floats(0.0, 6.0), ANY_FLOAT, st.just(math.inf),
                                         st.just(5.0)), min_size=n, max_size=n))
    return msg


@SETTINGS
@given(msg=laser_scans())
def test_scans_are_usable_everywhere_or_rejected_with_a_reason(msg):
    from omni_common.conversions import scan_problem
    from omni_navigation.amcl.conversions import scan_from_msg
    from omni_navigation.amcl.sensor_models import prepare_scan
    from omni_navigation.costmap.conversions import laser_points
    from omni_slam.conversions import scan_to_arrays
    problem = scan_problem(msg)
    if problem:
        with pytest.raises(ValueError, match=problem[:20].replace('[', r'\[')):
            scan_from_msg(msg, (0.0, 0.0, 0.0))
        return
    scan = prepare_scan(scan_from_msg(msg, (0.1, 0.0, 0.0)), 30)
    assert np.all(np.isfinite(scan.ranges)) and np.all(np.isfinite(scan.angles))
    assert np.all((scan.ranges >= scan.range_min) & (scan.ranges <= scan.range_max))
    for inf_is_valid in (False, True):
        hits, ends = laser_points(msg, inf_is_valid)
        assert np.all(np.isfinite(hits)) and np.all(np.isfinite(ends))
        assert np.all(np.hypot(*ends.T) <= msg.range_max * (1 + 1e-9)) if len(ends) else True
    angles, ranges = scan_to_arrays(msg)
    assert len(angles) == len(ranges) == len(msg.ranges)
    assert not np.any(np.isinf(ranges) & (ranges < 0))


@SETTINGS
@given(values=st.tuples(*[ANY_FLOAT] * 7), cov=st.tuples(ANY_FLOAT, ANY_FLOAT, ANY_FLOAT,
                                                         ANY_FLOAT))
def test_initial_poses_are_finite_and_psd_or_rejected(values, cov):
    from geometry_msgs.msg import PoseWithCovarianceStamped

    from omni_navigation.amcl.conversions import initial_pose_from_msg
    msg = PoseWithCovarianceStamped()
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    p.x, p.y, p.z, o.x, o.y, o.z, o.w = values
    c = np.zeros(36)
    c[0], c[7], c[35], c[1] = cov
    c[6] = c[1]
    msg.pose.covariance = c.tolist()
    try:
        mean, cv = initial_pose_from_msg(msg)
    except ValueError as e:
        assert str(e)
        return
    assert np.all(np.isfinite(mean)) and np.all(np.isfinite(cv))
    assert -math.pi <= mean[2] <= math.pi
    assert np.all(np.linalg.eigvalsh(cv) >= 0.0)
    np.random.default_rng(0).multivariate_normal(mean, cv, 5, method="eigh")   # samplable

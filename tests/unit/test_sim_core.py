"""omni_sim.sim_core, headless: the robot rests without creeping, commanded rim speeds give the
motion of the closed-form kinematics (w_joint_i = (-sin g_i vx + cos g_i vy + R wz) / r), the
lidar sees the SDF walls, the IMU sees gravity and the yaw rate, reset returns to the spawn."""
import math

import numpy as np
import pytest

from omni_common.se2 import wrap_angle
from omni_description.description import robot_description
from omni_description.geometry import load_geometry
from omni_sim.params import SimParams
from omni_sim.sdf_world import load_world, raycast_2d, world_footprints
from omni_sim.sim_core import OmniSim

SPAWN = (2.0, 3.0, 0.3)      # room for 0.6 m in every direction in the maze


def closed_form_joint_speeds(names, vx, vy, wz):
    g = load_geometry()
    ang = dict(zip(g.wheel_names, g.wheel_angles, strict=True))
    return np.array([(-math.sin(ang[n]) * vx + math.cos(ang[n]) * vy
                      + g.contact_radius * wz) / g.wheel_radius for n in names])


@pytest.fixture(scope='module')
def sim():
    prm = SimParams(x=SPAWN[0], y=SPAWN[1], yaw=SPAWN[2], range_noise=0.0, imu_gyro_noise=0.0,
                    imu_accel_noise=0.0, imu_orientation_noise=0.0).validate()
    s = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(1))
    yield s
    s.close()


def steps(sim, seconds):
    return int(round(seconds / sim.params.time_step))


def test_spawn_pose_and_rest_without_creep(sim):
    sim.reset()
    p0 = sim.pose2d()
    np.testing.assert_allclose(p0, SPAWN, atol=1e-3)
    sim.step(steps(sim, 0.2))
    p0 = sim.pose2d()
    sim.step(steps(sim, 5.0))
    p1 = sim.pose2d()
    assert np.linalg.norm(p1[:2] - p0[:2]) < 5e-4
    assert abs(wrap_angle(p1[2] - p0[2])) < math.radians(0.05)
    assert abs(sim.ground_truth().position[2]) < 1e-3          # footprint on the floor


@pytest.mark.parametrize('vx, vy, wz', [(0.3, 0.0, 0.0), (0.0, 0.3, 0.0), (-0.2, 0.2, 0.0),
                                        (0.0, 0.0, 1.0), (0.2, 0.0, 0.5)],
                         ids=['forward', 'left', 'diagonal', 'rotate', 'arc'])
def test_wheel_speeds_give_the_kinematic_twist(sim, vx, vy, wz):
    sim.reset()
    sim.set_wheel_velocities(closed_form_joint_speeds(sim.wheel_names(), vx, vy, wz))
    sim.step(steps(sim, 0.5))                                  # start-up
    gt = sim.ground_truth()
    p0 = sim.pose2d()
    sim.step(steps(sim, 1.0))
    p1 = sim.pose2d()
    sim.set_wheel_velocities(np.zeros(4))
    np.testing.assert_allclose(gt.linear_body[:2], [vx, vy], atol=0.005)
    assert gt.angular_body[2] == pytest.approx(wz, abs=0.01)
    # steady state over 1 s: the body-frame displacement of a constant twist (exact arc)
    c, s = math.cos(p0[2]), math.sin(p0[2])
    d_world = p1[:2] - p0[:2]
    d_body = np.array([c * d_world[0] + s * d_world[1], -s * d_world[0] + c * d_world[1]])
    th = wz * 1.0
    k1, k2 = (math.sin(th) / th, (1 - math.cos(th)) / th) if th else (1.0, 0.0)
    want = np.array([k1 * vx - k2 * vy, k2 * vx + k1 * vy])
    np.testing.assert_allclose(d_body, want, atol=0.004)
    assert wrap_angle(p1[2] - p0[2]) == pytest.approx(th, abs=math.radians(0.5))


@pytest.mark.parametrize('yaw_deg', [40.0, 45.0, 135.0])
def test_grip_does_not_depend_on_the_heading_in_the_world(yaw_deg):
    """pybullet's default cone friction, with the anisotropic rim contact, gives no grip at a
    world heading of 45 degrees (the robot stands still under a full command) and a third of it
    at 40: the simulator uses the pyramid model. From rest, a diagonal command (two wheels
    drive) reaches its speed within 0.2 s and braking stops the robot within 0.2 s."""
    prm = SimParams(x=SPAWN[0], y=SPAWN[1], yaw=math.radians(yaw_deg)).validate()
    s = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(1))
    try:
        s.step(steps(s, 0.5))
        s.set_wheel_velocities(closed_form_joint_speeds(s.wheel_names(), 0.2, -0.2, 0.0))
        s.step(steps(s, 0.2))
        np.testing.assert_allclose(s.ground_truth().linear_body[:2], [0.2, -0.2], atol=0.01)
        s.set_wheel_velocities(np.zeros(4))
        s.step(steps(s, 0.2))
        assert np.hypot(*s.ground_truth().linear_body[:2]) < 0.01
    finally:
        s.close()


def test_forward_command_moves_plus_x(sim):
    sim.reset()
    sim.set_wheel_velocities(closed_form_joint_speeds(sim.wheel_names(), 0.2, 0.0, 0.0))
    sim.step(steps(sim, 1.0))
    sim.set_wheel_velocities(np.zeros(4))
    d = sim.pose2d()[:2] - np.array(SPAWN[:2])
    heading = np.array([math.cos(SPAWN[2]), math.sin(SPAWN[2])])
    assert d @ heading > 0.15


def test_joint_states_report_every_movable_joint(sim):
    sim.reset()
    w = closed_form_joint_speeds(sim.wheel_names(), 0.0, 0.2, 0.0)
    sim.set_wheel_velocities(w)
    sim.step(steps(sim, 0.5))
    names, pos, vel = sim.joint_states()
    assert len(names) == 38 and len(set(names)) == 38
    state = dict(zip(names, vel, strict=True))
    for n, target in zip(sim.wheel_names(), w, strict=True):
        assert state[f'{n}_rim_joint'] == pytest.approx(target, abs=0.05)
    # sideways at 45 deg: each wheel slides along its axle at 0.2 * cos 45 m/s; one roller spins
    for n in sim.wheel_names():
        spinning = [abs(state[f'{n}_roller_{k}_joint']) for k in range(8)]
        assert sorted(spinning)[-2] == 0.0
        assert max(spinning) == pytest.approx(0.2 * math.sqrt(0.5) / 0.010, rel=0.05)
    rollers = np.array(['_roller_' in n for n in names])
    assert np.all(np.abs(pos[rollers]) <= math.pi + 1e-9) and np.all(np.isfinite(vel))
    # rim angles are not wrapped (encoders): 0.5 s at |w| = 3.77 rad/s
    assert np.abs(pos[~rollers][:4]).max() > 1.5
    sim.set_wheel_velocities(np.zeros(4))


def test_scan_matches_the_walls(sim):
    sim.reset()
    sim.step(steps(sim, 0.2))
    ranges = sim.scan()
    x, y, yaw = sim.pose2d()
    t = sim.sensor_tf['sensor_lidar']
    origin = np.array([x, y]) + np.array([[math.cos(yaw), -math.sin(yaw)],
                                          [math.sin(yaw), math.cos(yaw)]]) @ t[:2, 3]
    n = sim.params.scan_beams
    angles = -math.pi + np.arange(n) * 2 * math.pi / n + yaw
    want = raycast_2d(world_footprints(sim.world, z=0.109), origin, angles, 5.0)
    hit = np.isfinite(want) & (want < 4.95)
    assert hit.sum() > 200
    np.testing.assert_allclose(ranges[hit], want[hit], atol=0.003)
    assert np.all(np.isinf(ranges[~np.isfinite(want)]))


def test_imu_gravity_and_yaw_rate(sim):
    sim.reset()
    sim.step(steps(sim, 0.2))
    sim.imu()
    sim.step(2)
    rest = sim.imu()
    np.testing.assert_allclose(rest.linear_acceleration, [0, 0, 9.81], atol=0.02)
    np.testing.assert_allclose(rest.angular_velocity, 0.0, atol=1e-3)
    sim.set_wheel_velocities(closed_form_joint_speeds(sim.wheel_names(), 0.0, 0.0, 0.8))
    sim.step(steps(sim, 1.0))
    spin = sim.imu()
    assert spin.angular_velocity[2] == pytest.approx(sim.ground_truth().angular_body[2],
                                                     abs=1e-3)
    assert spin.angular_velocity[2] == pytest.approx(0.8, abs=0.01)
    sim.set_wheel_velocities(np.zeros(4))


def test_reset_returns_to_spawn_and_keeps_time(sim):
    sim.set_wheel_velocities(closed_form_joint_speeds(sim.wheel_names(), 0.3, 0.1, 0.4))
    sim.step(steps(sim, 1.0))
    t = sim.time
    rim = sim.joint_states()[1][0]
    sim.reset()
    assert sim.time == t
    np.testing.assert_allclose(sim.pose2d(), SPAWN, atol=1e-3)
    assert sim.joint_states()[1][0] == pytest.approx(rim)
    np.testing.assert_allclose(sim.wheel_targets, 0.0)
    sim.step(steps(sim, 0.5))
    np.testing.assert_allclose(sim.pose2d(), SPAWN, atol=2e-3)


def test_reset_simulation_takes_time_back_to_zero(sim):
    """Gazebo's reset_simulation: the robot at the spawn and sim time from 0 again."""
    sim.set_wheel_velocities(closed_form_joint_speeds(sim.wheel_names(), 0.3, 0.0, 0.0))
    sim.step(steps(sim, 1.0))
    assert np.hypot(*(sim.pose2d()[:2] - SPAWN[:2])) > 0.1
    sim.reset(time_back=True)
    assert sim.time == 0.0
    sim.step(steps(sim, 0.5))
    assert sim.time == pytest.approx(0.5)
    np.testing.assert_allclose(sim.pose2d(), SPAWN, atol=2e-3)
    imu = sim.imu()
    assert np.all(np.isfinite(imu.linear_acceleration)) and np.all(np.isfinite(
        imu.angular_velocity))


def test_turret_follows_position_commands(sim):
    sim.reset()
    sim.set_turret_position('joint_1_link', 0.8)
    sim.set_turret_position('joint_2_link', 5.0)              # clipped to the upper limit
    sim.step(steps(sim, 1.5))
    names, pos, _ = sim.joint_states()
    state = dict(zip(names, pos, strict=True))
    assert state['joint_1_link'] == pytest.approx(0.8, abs=0.02)
    assert state['joint_2_link'] == pytest.approx(1.2, abs=0.02)
    sim.reset()


def test_camera_image():
    prm = SimParams(camera=True, camera_width=64, camera_height=48, x=2.0, y=3.0,
                    yaw=math.pi).validate()
    s = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(0))
    try:
        img = s.camera_image()
        assert img.shape == (48, 64, 3) and img.dtype == np.uint8
        assert img.std() > 1.0                                 # not a blank frame: wall + floor
        k = s.camera_matrix()
        assert k[0, 0] == pytest.approx(32 / math.tan(prm.camera_hfov / 2))
    finally:
        s.close()


@pytest.mark.parametrize('field, value', [('time_step', 0.5), ('scan_rate', 0.0),
                                          ('range_min', 6.0), ('imu_gyro_noise', -1.0),
                                          ('wheel_max_torque', 0.0), ('x', float('nan'))])
def test_params_validate_names_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        SimParams(**{field: value}).validate()

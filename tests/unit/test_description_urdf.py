"""omni_description: the xacro expands to the URDF of the report (names, joint origins, axes),
with physically valid inertials, and the shared geometry gives R = 0.156 m."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as p
import pytest
from scipy.spatial.transform import Rotation

from omni_description.description import robot_description
from omni_description.geometry import load_geometry
from omni_sim.robot_model import parse_urdf, simulation_urdf

# reference/original_repo.md: rim joint origins in base_link (xyz, rpy)
ORIGINAL_RIMS = {
    'front_left': ((0.11977, 0.12038, -0.0255), (1.5708, 0, -0.7854)),
    'front_right': ((0.11977, -0.12038, -0.0255), (1.5708, 0, -2.3562)),
    'rear_left': ((-0.11977, 0.12038, -0.0255), (1.5708, 0, 0.7854)),
    'rear_right': ((-0.11977, -0.12038, -0.0255), (1.5708, 0, 2.3562)),
}
SENSORS = {'sensor_lidar': (-0.0071105, 0, 0.04625), 'sensor_cam': (0.11939, 0.0017162, 0.089),
           'sensor_imu': (-0.10189, 0.00012301, 0.028139)}


@pytest.fixture(scope='module')
def urdf():
    return robot_description()


@pytest.fixture(scope='module')
def root(urdf):
    return ET.fromstring(urdf)


@pytest.fixture(scope='module')
def model(urdf):
    return parse_urdf(urdf)


def test_geometry_contact_radius():
    g = load_geometry()
    assert g.contact_radius == pytest.approx(0.156, abs=5e-4)
    assert g.contact_radius == pytest.approx(math.hypot(0.11977, 0.12038) - 0.0138, abs=1e-12)
    assert g.wheel_radius == 0.0375
    assert g.wheel_names == ['front_left', 'rear_left', 'rear_right', 'front_right']
    np.testing.assert_allclose(np.degrees(g.wheel_angles), [45, 135, 225, 315])


def test_names(root, model):
    links = {lk.get('name') for lk in root.findall('link')}
    wheels = ['front_left', 'front_right', 'rear_left', 'rear_right']
    for w in wheels:
        assert f'{w}_rim' in links
        assert model.joint(f'{w}_rim_joint').type == 'continuous'
        for k in range(8):
            j = model.joint(f'{w}_roller_{k}_joint')
            assert j.type == 'continuous' and j.parent == f'{w}_rim'
    for name in ('base_footprint', 'base_link', 'de_link', '1_link', '2_link', *SENSORS):
        assert name in links
    assert model.root == 'base_footprint'
    assert model.joint('joint_1_link').type == 'revolute'
    assert model.joint('joint_2_link').type == 'revolute'
    assert model.joint('joint_1_link').lower < 0 < model.joint('joint_1_link').upper
    assert len(model.movable_joints()) == 4 + 32 + 2


def test_rim_joint_origins_match_original(model):
    for w, (xyz, rpy) in ORIGINAL_RIMS.items():
        j = model.joint(f'{w}_rim_joint')
        np.testing.assert_allclose(j.origin[:3, 3], xyz, atol=1e-9)
        want = Rotation.from_euler('xyz', rpy).as_matrix()
        np.testing.assert_allclose(j.origin[:3, :3], want, atol=1e-4)
        np.testing.assert_allclose(j.axis, [0, 0, 1])


def test_axles_point_to_centre_and_drive_direction(model):
    """Positive spin drives the hub along (-sin g, cos g) at position angle g."""
    g = load_geometry()
    for name, gamma in zip(g.wheel_names, g.wheel_angles, strict=True):
        j = model.joint(f'{name}_rim_joint')
        axle = j.origin[:3, :3] @ j.axis
        np.testing.assert_allclose(axle, [-math.cos(gamma), -math.sin(gamma), 0], atol=1e-6)
        drive = np.cross(axle, [0, 0, 1]) * g.wheel_radius   # hub velocity per rad/s
        np.testing.assert_allclose(drive / g.wheel_radius, [-math.sin(gamma), math.cos(gamma), 0],
                                   atol=1e-6)


def test_wheels_touch_the_floor(model, root):
    g = load_geometry()
    for name in g.wheel_names:
        t = model.fixed_transform('base_footprint', f'{name}_rim')
        col = root.find(f"link[@name='{name}_rim']/collision")
        sphere = col.find('geometry/sphere')
        centre = t[:3, :3] @ [float(v) for v in col.find('origin').get('xyz').split()] + t[:3, 3]
        assert float(sphere.get('radius')) == pytest.approx(g.wheel_radius)
        assert centre[2] == pytest.approx(g.wheel_radius, abs=1e-9)
        assert math.hypot(centre[0], centre[1]) == pytest.approx(g.contact_radius, abs=2e-4)


def test_sensor_poses(model):
    for name, xyz in SENSORS.items():
        np.testing.assert_allclose(model.fixed_transform('base_link', name)[:3, 3], xyz)
    np.testing.assert_allclose(model.fixed_transform('base_footprint', 'base_link')[:3, 3],
                               [0, 0, load_geometry().base_link_height])


def _inertia(link):
    i = link.find('inertial/inertia')
    g = {k: float(i.get(k)) for k in ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')}
    return np.array([[g['ixx'], g['ixy'], g['ixz']], [g['ixy'], g['iyy'], g['iyz']],
                     [g['ixz'], g['iyz'], g['izz']]])


def test_inertials_physical(root):
    total = 0.0
    for link in root.findall('link'):
        if link.find('inertial') is None:
            assert link.get('name') == 'base_footprint'
            continue
        m = float(link.find('inertial/mass').get('value'))
        assert m > 0, link.get('name')
        total += m
        rpy = link.find('inertial/origin').get('rpy', '0 0 0')
        assert [float(v) for v in rpy.split()] == [0, 0, 0], link.get('name')
        ev = np.linalg.eigvalsh(_inertia(link))
        assert np.all(ev > 0), link.get('name')
        a, b, c = ev
        assert a + b >= c - 1e-15 and a + c >= b - 1e-15 and b + c >= a - 1e-15
    assert 1.5 < total < 3.5
    base = root.find("link[@name='base_link']")
    np.testing.assert_allclose(np.diag(_inertia(base)),
                               [1.2 / 12 * (0.25 ** 2 + 0.05 ** 2)] * 2 + [1.2 / 12 * 0.125])


def test_simulation_urdf_lumps_rollers(urdf, root):
    sim = ET.fromstring(simulation_urdf(urdf))
    links = {lk.get('name'): lk for lk in sim.findall('link')}
    assert 'base_footprint' not in links
    assert not [n for n in links if '_roller_' in n]
    mass = sum(float(lk.find('inertial/mass').get('value')) for lk in root.findall('link')
               if lk.find('inertial') is not None)
    sim_mass = sum(float(lk.find('inertial/mass').get('value')) for lk in links.values())
    assert sim_mass == pytest.approx(mass, rel=1e-9)
    rim = links['front_left_rim']
    com = [float(v) for v in rim.find('inertial/origin').get('xyz').split()]
    np.testing.assert_allclose(com, [0, 0, load_geometry().wheel_inset], atol=1e-6)
    inertia = _inertia(rim)
    # rim cylinder + 8 rollers at 0.0275 m: axial moment 0.1 r^2/2 + 8 (m d^2 + roller part)
    izz_min = 0.1 * 0.0355 ** 2 / 2 + 8 * 0.015 * 0.0275 ** 2
    assert izz_min < inertia[2, 2] < izz_min * 1.1
    np.testing.assert_allclose(inertia[:2, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(inertia[0, 0], inertia[1, 1], rtol=1e-6)


def test_pybullet_loads_it(urdf, tmp_path):
    path = tmp_path / 'omni.urdf'
    path.write_text(simulation_urdf(urdf))
    cid = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(path), flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=cid)
        names = {p.getJointInfo(body, i, physicsClientId=cid)[1].decode()
                 for i in range(p.getNumJoints(body, physicsClientId=cid))}
        assert {'front_left_rim_joint', 'joint_1_link', 'sensor_lidar_joint'} <= names
        assert p.getDynamicsInfo(body, -1, physicsClientId=cid)[0] == pytest.approx(1.2)
    finally:
        p.disconnect(cid)


def test_outline_spans_the_body_and_the_wheels():
    g = load_geometry()
    pts = g.outline(0.01)
    r = np.hypot(pts[:, 0], pts[:, 1])
    corner = (g.contact_radius + g.wheel_width / 2 + g.wheel_radius) / math.sqrt(2)  # a wheel's
    assert np.max(np.abs(pts), axis=0) == pytest.approx([corner, corner], abs=1e-9)
    wheel = math.hypot(g.contact_radius + g.wheel_width / 2, g.wheel_radius)
    assert r.max() == pytest.approx(max(wheel, math.sqrt(2) * g.body_half_size), abs=1e-9)
    assert np.any(np.isclose(np.abs(pts[:, 0]), g.body_half_size))

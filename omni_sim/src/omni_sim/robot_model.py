"""The robot's URDF as the simulator needs it (no rospy).

:func:`parse_urdf` reads joints and link inertials from the URDF text (the robot_description).
:func:`simulation_urdf` makes the model that pybullet loads:

- the root ``base_footprint`` (no inertial: pybullet would give it 1 kg) is dropped, so
  ``base_link`` becomes the multibody's base;
- the passive rollers (links whose joint name contains ``_roller_``) are dropped and their mass
  and inertia lumped into their rim (parallel-axis theorem, unrotated inertial frame kept): with
  the sphere + anisotropic-friction contact model they touch nothing, and 32 free joints would only
  cost solver time. The simulator animates their joints from the contact kinematics instead.

Lengths in metres, angles in radians.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

from omni_sim.sdf_world import pose_matrix

ROLLER_TAG = '_roller_'


@dataclass(frozen=True)
class Joint:
    name: str
    type: str            # 'fixed' | 'continuous' | 'revolute' | 'prismatic' | ...
    parent: str
    child: str
    origin: np.ndarray   # 4x4 parent <- child at zero joint position
    axis: np.ndarray     # (3,) in the child frame
    lower: float
    upper: float
    effort: float
    velocity: float

    @property
    def movable(self) -> bool:
        return self.type != 'fixed'


@dataclass(frozen=True)
class UrdfModel:
    name: str
    root: str
    joints: tuple[Joint, ...]

    def joint(self, name: str) -> Joint:
        for j in self.joints:
            if j.name == name:
                return j
        raise KeyError(f'URDF has no joint {name!r}')

    def parent_joint(self, link: str) -> Joint | None:
        for j in self.joints:
            if j.child == link:
                return j
        return None

    def fixed_transform(self, ancestor: str, link: str) -> np.ndarray:
        """4x4 ancestor <- link through joints at zero position (fixed chains, or the origin
        pose for movable ones)."""
        t = np.eye(4)
        cur = link
        while cur != ancestor:
            j = self.parent_joint(cur)
            if j is None:
                raise KeyError(f'{link!r} is not below {ancestor!r} in the URDF')
            t = j.origin @ t
            cur = j.parent
        return t

    def movable_joints(self) -> list[Joint]:
        return [j for j in self.joints if j.movable]


def _origin(el) -> np.ndarray:
    o = el.find('origin')
    if o is None:
        return np.eye(4)
    xyz = [float(v) for v in o.get('xyz', '0 0 0').split()]
    rpy = [float(v) for v in o.get('rpy', '0 0 0').split()]
    return pose_matrix(*xyz, *rpy)


def parse_urdf(text: str) -> UrdfModel:
    """Joints and their kinematic tree; ValueError for text that is not a URDF robot."""
    try:
        root = ET.fromstring(text)
    except ET.ParseError as e:
        raise ValueError(f'robot_description is not well-formed XML: {e}') from None
    if root.tag != 'robot':
        raise ValueError('robot_description: the root element must be <robot>')
    joints = []
    for j in root.findall('joint'):
        lim = j.find('limit')
        axis = j.find('axis')
        joints.append(Joint(
            name=j.get('name'), type=j.get('type'), parent=j.find('parent').get('link'),
            child=j.find('child').get('link'), origin=_origin(j),
            axis=np.array([float(v) for v in (axis.get('xyz') if axis is not None
                                              else '1 0 0').split()]),
            lower=float(lim.get('lower', '-inf')) if lim is not None else -np.inf,
            upper=float(lim.get('upper', 'inf')) if lim is not None else np.inf,
            effort=float(lim.get('effort', 'inf')) if lim is not None else np.inf,
            velocity=float(lim.get('velocity', 'inf')) if lim is not None else np.inf))
    children = {j.child for j in joints}
    roots = [lk.get('name') for lk in root.findall('link') if lk.get('name') not in children]
    if len(roots) != 1:
        raise ValueError(f'robot_description: expected one root link, found {roots}')
    return UrdfModel(root.get('name', ''), roots[0], tuple(joints))


def _inertial(link) -> tuple[float, np.ndarray, np.ndarray]:
    """mass [kg], COM (3,) and 3x3 inertia about the COM, both in the link frame."""
    ine = link.find('inertial')
    m = float(ine.find('mass').get('value'))
    t = _origin(ine)
    i = ine.find('inertia')
    g = {k: float(i.get(k, '0')) for k in ('ixx', 'ixy', 'ixz', 'iyy', 'iyz', 'izz')}
    tensor = np.array([[g['ixx'], g['ixy'], g['ixz']], [g['ixy'], g['iyy'], g['iyz']],
                       [g['ixz'], g['iyz'], g['izz']]])
    rot = t[:3, :3]
    return m, t[:3, 3].copy(), rot @ tensor @ rot.T


def _lump(parts) -> tuple[float, np.ndarray, np.ndarray]:
    """Combine (mass, com, inertia about com) expressed in one frame."""
    m = sum(p[0] for p in parts)
    com = sum(p[0] * p[1] for p in parts) / m
    inertia = np.zeros((3, 3))
    for mi, ci, ii in parts:
        d = ci - com
        inertia += ii + mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
    return m, com, inertia


def simulation_urdf(text: str) -> str:
    """The URDF text pybullet loads (see the module docstring)."""
    root = ET.fromstring(text)
    model = parse_urdf(text)
    links = {lk.get('name'): lk for lk in root.findall('link')}
    # Drop the root if it has no inertial (base_footprint): its child becomes the base.
    root_link = links[model.root]
    if root_link.find('inertial') is None:
        for j in root.findall('joint'):
            if j.find('parent').get('link') == model.root:
                if j.get('type') != 'fixed':
                    raise ValueError(f'root link {model.root!r} without inertial must have a '
                                     'fixed child joint')
                root.remove(j)
        root.remove(root_link)
    # Lump rollers into their parent links.
    rollers = [j for j in model.joints if ROLLER_TAG in j.name]
    by_parent: dict[str, list[Joint]] = {}
    for j in rollers:
        by_parent.setdefault(j.parent, []).append(j)
    for parent, js in by_parent.items():
        plink = links[parent]
        parts = [_inertial(plink)]
        for j in js:
            m, com, inertia = _inertial(links[j.child])
            rot = j.origin[:3, :3]
            parts.append((m, j.origin[:3, :3] @ com + j.origin[:3, 3], rot @ inertia @ rot.T))
        m, com, inertia = _lump(parts)
        ine = plink.find('inertial')
        org = ine.find('origin')
        if org is None:
            org = ET.SubElement(ine, 'origin')
        org.set('xyz', ' '.join(f'{v:.9g}' for v in com))
        org.set('rpy', '0 0 0')
        ine.find('mass').set('value', f'{m:.9g}')
        i = ine.find('inertia')
        for k, (a, b) in {'ixx': (0, 0), 'ixy': (0, 1), 'ixz': (0, 2), 'iyy': (1, 1),
                          'iyz': (1, 2), 'izz': (2, 2)}.items():
            i.set(k, f'{inertia[a, b]:.9g}')
    for j in root.findall('joint'):
        if ROLLER_TAG in j.get('name', ''):
            root.remove(links[j.find('child').get('link')])
            root.remove(j)
    return ET.tostring(root, encoding='unicode')

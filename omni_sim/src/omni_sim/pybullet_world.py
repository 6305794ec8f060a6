"""The SDF world's static primitives as pybullet bodies (no rospy).

Each :class:`omni_sim.sdf_world.Collision` becomes one fixed body (mass 0) of the same shape at
its world pose: boxes, cylinders and spheres as themselves, a plane as pybullet's infinite plane
for collisions with a thin tile of the SDF's size as its visual (pybullet has no plane visual).
Friction: the ground's is ``ground_friction``, every other shape's 0.5. Units SI (m).
"""
from __future__ import annotations

import pybullet as p

from omni_sim.rigid3d import quaternion_from_matrix
from omni_sim.sdf_world import Collision, World

OBSTACLE_FRICTION = 0.5
GROUND_RGBA = (0.8, 0.8, 0.8, 1)
OBSTACLE_RGBA = (0.7, 0.7, 0.7, 1)


def shape_arguments(c: Collision) -> tuple[dict, dict]:
    """Keyword arguments of pybullet's createCollisionShape and createVisualShape for ``c``."""
    if c.kind == 'box':
        kw = dict(shapeType=p.GEOM_BOX, halfExtents=[s / 2.0 for s in c.size])
    elif c.kind == 'cylinder':
        kw = dict(shapeType=p.GEOM_CYLINDER, radius=c.size[0], height=c.size[1])
    elif c.kind == 'sphere':
        kw = dict(shapeType=p.GEOM_SPHERE, radius=c.size[0])
    else:
        kw = dict(shapeType=p.GEOM_PLANE, planeNormal=list(c.size[:3]))
    vkw = dict(kw)
    if c.kind == 'cylinder':
        vkw['length'] = vkw.pop('height')
    elif c.kind == 'plane':
        vkw = dict(shapeType=p.GEOM_BOX, halfExtents=[c.size[3] / 2.0, c.size[4] / 2.0, 0.0005],
                   visualFramePosition=[0.0, 0.0, -0.0005])
    return kw, vkw


def build_world(cid: int, world: World, ground_friction: float) -> list[int]:
    """Create a fixed body per collision of ``world`` in client ``cid``; their body ids."""
    bodies = []
    for c in world.collisions:
        kw, vkw = shape_arguments(c)
        col = p.createCollisionShape(physicsClientId=cid, **kw)
        rgba = GROUND_RGBA if c.kind == 'plane' else OBSTACLE_RGBA
        vis = p.createVisualShape(physicsClientId=cid, rgbaColor=list(rgba), **vkw)
        b = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                              baseVisualShapeIndex=vis, basePosition=c.transform[:3, 3].tolist(),
                              baseOrientation=quaternion_from_matrix(c.transform[:3, :3]),
                              physicsClientId=cid)
        friction = ground_friction if c.kind == 'plane' else OBSTACLE_FRICTION
        p.changeDynamics(b, -1, lateralFriction=friction, physicsClientId=cid)
        bodies.append(b)
    return bodies

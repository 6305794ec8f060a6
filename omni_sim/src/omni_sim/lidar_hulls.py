"""What the robots' lidars see of each other: one ray-only body per robot (no rospy).

The robot's own collision shapes are its base plate (up to 0.089 m) and its wheel spheres, below
the lidar's plane (0.10 m): another robot's rays would pass over it. In a world of several robots
each gets a hull for the rays instead, a box of the body's 0.25 x 0.25 m outline from the floor
to ``HULL_TOP``: a fixed body whose collisions with every robot link are switched off
(``setCollisionFilterPair``; fixed bodies never collide with the walls), so it never touches
anything in the physics (robot-robot contacts are the real bodies'), while ray casts hit it.
:meth:`LidarHulls.update` puts each hull under its robot after every physics step; each robot's
lidar skips its own hull. Units SI (m).
"""
from __future__ import annotations

import pybullet as p

HULL_HALF = (0.125, 0.125)           # [m] half the body's outline in base_footprint
HULL_TOP = 0.14                      # [m] above the floor, over the lidar plane


class LidarHulls:
    """The hulls of ``robots`` (objects with ``robot``, the pybullet body, and
    ``ground_truth()``) in client ``cid``; ``body_of[robot body]`` is its hull."""

    def __init__(self, cid: int, robots):
        self.cid = cid
        self.robots = list(robots)
        half = [HULL_HALF[0], HULL_HALF[1], HULL_TOP / 2.0]
        col = p.createCollisionShape(p.GEOM_BOX, halfExtents=half,
                                     collisionFramePosition=[0.0, 0.0, HULL_TOP / 2.0],
                                     physicsClientId=cid)
        self.body_of = {}
        for r in self.robots:
            hull = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                                     physicsClientId=cid)
            self.body_of[r.robot] = hull
        for r in self.robots:
            links = range(-1, p.getNumJoints(r.robot, physicsClientId=cid))
            for hull in self.body_of.values():
                for link in links:
                    p.setCollisionFilterPair(r.robot, hull, link, -1, 0, physicsClientId=cid)
        self.update()

    def update(self) -> None:
        """Every hull at its robot's base_footprint (floor level, the robot's heading)."""
        for r in self.robots:
            gt = r.ground_truth()
            position = [float(gt.position[0]), float(gt.position[1]), 0.0]
            p.resetBasePositionAndOrientation(self.body_of[r.robot], position,
                                              [float(v) for v in gt.quaternion],
                                              physicsClientId=self.cid)

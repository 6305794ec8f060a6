"""The world's actors as kinematic pybullet bodies (no rospy).

Each :class:`omni_sim.actors.Actor` becomes one fixed body (mass 0): an upright cylinder of
``Actor.body_size`` (a person, 0.25 m x 1.7 m, times the skin's scale; the skin itself is never
loaded) standing on the actor's pose, coloured apart from the walls. :meth:`ActorBodies.update`
puts every body at its pose of a sim time with ``resetBasePositionAndOrientation`` (the
simulator calls it before each physics step, for the time that step ends at), so the lidar's ray
casts, the camera and the robot's contacts see the actors where they are. A teleported fixed
body has no velocity: a robot in its way is pushed out of the overlap by the solver's
penetration recovery, not by an impulse of the walker's speed. Units SI (m, s).
"""
from __future__ import annotations

import numpy as np
import pybullet as p

from omni_sim.actor_motion import ActorMotion
from omni_sim.actors import Actor

ACTOR_RGBA = (0.85, 0.45, 0.2, 1.0)
ACTOR_FRICTION = 0.5


class ActorBodies:
    """The bodies of a world's actors in pybullet client ``cid``; ``names[body]`` is the
    actor's name (robot-actor contacts are reported by it)."""

    def __init__(self, cid: int, actors: tuple[Actor, ...]):
        self.cid = cid
        self.motions = [ActorMotion(a) for a in actors]
        # sim time [s] each actor's script started playing; None: waiting (auto_start false)
        self.play_start = {a.name: (0.0 if a.script.auto_start else None) for a in actors}
        self.bodies = [self._build(a) for a in actors]
        self.names = {b: a.name for b, a in zip(self.bodies, actors, strict=True)}
        self.update(0.0)

    def _build(self, actor: Actor) -> int:
        radius, height = actor.body_size
        frame = [0.0, 0.0, height / 2.0]          # the cylinder stands on the actor's pose
        col = p.createCollisionShape(p.GEOM_CYLINDER, radius=radius, height=height,
                                     collisionFramePosition=frame, physicsClientId=self.cid)
        vis = p.createVisualShape(p.GEOM_CYLINDER, radius=radius, length=height,
                                  visualFramePosition=frame, rgbaColor=list(ACTOR_RGBA),
                                  physicsClientId=self.cid)
        body = p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=col,
                                 baseVisualShapeIndex=vis, physicsClientId=self.cid)
        p.changeDynamics(body, -1, lateralFriction=ACTOR_FRICTION, physicsClientId=self.cid)
        return body

    def update(self, t: float) -> None:
        """Every actor's body at its pose of sim time ``t`` [s]."""
        for body, m in zip(self.bodies, self.motions, strict=True):
            pos, quat = m.pose_at(t, self.play_start[m.actor.name])
            p.resetBasePositionAndOrientation(body, pos, quat, physicsClientId=self.cid)

    def start(self, name: str, t: float) -> None:
        """Play actor ``name``'s script from sim time ``t`` [s] (what Gazebo's Actor::Play does
        for an actor with auto_start false)."""
        if name not in self.play_start:
            raise KeyError(f'no actor named {name!r}')
        self.play_start[name] = t

    def poses(self) -> tuple[list[str], np.ndarray, np.ndarray]:
        """(names, positions (n, 3) [m], quaternions (n, 4) x, y, z, w) of the actors in the
        world frame, where the last update put them: the ground truth Gazebo's
        /gazebo/model_states gives for its actors."""
        states = [p.getBasePositionAndOrientation(b, physicsClientId=self.cid)
                  for b in self.bodies]
        return ([self.names[b] for b in self.bodies],
                np.array([s[0] for s in states], dtype=float).reshape(-1, 3),
                np.array([s[1] for s in states], dtype=float).reshape(-1, 4))

    def touching(self, body: int) -> list[str]:
        """Names of the actors in contact with ``body`` (e.g. the robot) after the last step."""
        return sorted(self.names[b] for b in self.bodies
                      if p.getContactPoints(bodyA=body, bodyB=b, physicsClientId=self.cid))

"""omni_sim.actor_bodies in the simulator, headless: an actor's cylinder is where its script
says at every step (the lidar's ranges against an exact ray cast to that circle), it touches
the robot when it walks into it (reported by the actor's name) and pushes it away, it waits
for a start when auto_start is false, and a world without actors builds none."""
import math

import numpy as np
import pybullet as p
import pytest

from omni_description.description import robot_description
from omni_sim.actor_motion import ActorMotion
from omni_sim.params import SimParams
from omni_sim.sdf_world import Circle, load_world, parse_world, raycast_2d
from omni_sim.sim_core import OmniSim

GROUND = ('<model name="ground"><static>true</static><link name="l"><collision name="c">'
          '<geometry><plane><normal>0 0 1</normal><size>20 20</size></plane></geometry>'
          '</collision></link></model>')


def actor(name, start, end, seconds, auto_start=True):
    """A walker from ``start`` to ``end`` (x, y) and back, ``seconds`` each way, tension 1."""
    (x0, y0), (x1, y1) = start, end
    return (f'<actor name="{name}"><pose>{x0} {y0} 0 0 0 0</pose><script>'
            f'<auto_start>{str(auto_start).lower()}</auto_start>'
            f'<trajectory id="0" type="walk" tension="1">'
            f'<waypoint><time>0</time><pose>{x0} {y0} 0 0 0 0</pose></waypoint>'
            f'<waypoint><time>{seconds}</time><pose>{x1} {y1} 0 0 0 0</pose></waypoint>'
            f'<waypoint><time>{2 * seconds}</time><pose>{x0} {y0} 0 0 0 0</pose></waypoint>'
            f'</trajectory></script></actor>')


def make_sim(actors: str) -> OmniSim:
    world = parse_world(f'<sdf version="1.6"><world name="w">{GROUND}{actors}</world></sdf>',
                        'actors.world')
    prm = SimParams(range_noise=0.0).validate()
    return OmniSim(robot_description(), world, prm, np.random.default_rng(0))


@pytest.fixture(scope='module')
def crossing():
    """'across' walks 3 m ahead of the robot from y = -2 to y = 2 and back (4 s each way);
    'into' walks from 2 m behind it through its spawn (0, 0); 'idle' waits (auto_start false)."""
    sim = make_sim(actor('across', (3.0, -2.0), (3.0, 2.0), 4.0)
                   + actor('into', (-2.0, 0.0), (0.5, 0.0), 5.0)
                   + actor('idle', (0.0, 4.0), (2.0, 4.0), 1.0, auto_start=False))
    yield sim
    sim.close()


def lidar_origin(sim):
    x, y, yaw = sim.pose2d()
    t = sim.sensor_tf['sensor_lidar'][:2, 3]
    return np.array([x + math.cos(yaw) * t[0] - math.sin(yaw) * t[1],
                     y + math.sin(yaw) * t[0] + math.cos(yaw) * t[1]]), yaw


def test_the_lidar_sees_the_actor_where_its_script_puts_it(crossing):
    sim = crossing
    motion = ActorMotion(next(a for a in sim.world.actors if a.name == 'across'))
    n = sim.params.scan_beams
    for t_end in (1.0, 2.0, 3.0):
        sim.step(int(round((t_end - sim.time) / sim.params.time_step)))
        centre = np.asarray(motion.pose_at(sim.time)[0])
        origin, yaw = lidar_origin(sim)
        angles = -math.pi + np.arange(n) * 2 * math.pi / n + yaw
        want = raycast_2d([Circle(centre[0], centre[1], 0.25)], origin, angles, 5.0)
        ranges = sim.scan()
        seen = np.isfinite(want)
        assert seen.sum() >= 5
        np.testing.assert_allclose(ranges[seen], want[seen], atol=0.01)


def test_a_walker_into_the_robot_is_a_contact_by_its_name(crossing):
    sim = crossing
    before = sim.pose2d()
    touched = []
    while sim.time < 5.0:
        sim.step(10)
        touched.extend(sim.actor_contacts())
    assert set(touched) == {'into'}
    assert sim.pose2d()[0] > before[0] + 0.2      # pushed out of the walker's way (+x)


def test_auto_start_false_waits_at_its_pose_until_started(crossing):
    sim = crossing
    body = sim.actors.bodies[2]
    assert np.allclose(p.getBasePositionAndOrientation(body, physicsClientId=sim.cid)[0],
                       (0.0, 4.0, 0.0))
    sim.actors.start('idle', sim.time)
    sim.step(int(round(1.0 / sim.params.time_step)))
    assert np.allclose(p.getBasePositionAndOrientation(body, physicsClientId=sim.cid)[0],
                       (2.0, 4.0, 0.0), atol=1e-9)
    with pytest.raises(KeyError):
        sim.actors.start('nobody', 0.0)


def test_a_world_without_actors_has_no_actor_bodies():
    prm = SimParams().validate()
    sim = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(0))
    try:
        assert sim.actors is None and sim.actor_contacts() == []
    finally:
        sim.close()


def test_actor_poses_are_the_scripts_poses_and_published_with_contacts(crossing):
    """~actors carries every actor's pose of the script at the step's time (the ground truth
    of /gazebo/model_states), ~actor_contacts the names touching the robot while any does."""
    from omni_sim.sim_node import SensorPublisher
    sim = crossing
    sent = {}

    class Recorder:
        def __init__(self, topic):
            self.topic = topic

        def publish(self, msg):
            sent.setdefault(self.topic, []).append(msg)

    pub = SensorPublisher(sim.params, sim, lambda topic, cls: Recorder(topic))
    every = sim.params.steps_per(sim.params.actor_rate)
    for k in range(1, 4 * every + 1):
        sim.step()
        pub.publish_due(k)
    names, pos, quat = sim.actors.poses()
    assert names == ['across', 'into', 'idle']
    for name, xyz, q in zip(names, pos, quat, strict=True):
        motion = ActorMotion(next(a for a in sim.world.actors if a.name == name))
        want_pos, want_q = motion.pose_at(sim.time, sim.actors.play_start[name])
        np.testing.assert_allclose(xyz, want_pos, atol=1e-9)
        assert abs(abs(float(np.dot(q, want_q))) - 1.0) < 1e-9
    msgs = sent['~actors']
    assert len(msgs) == 4 and msgs[-1].header.frame_id == 'world'
    last = msgs[-1].poses
    np.testing.assert_allclose([[q.position.x, q.position.y] for q in last], pos[:, :2])
    contacts = [m.data for m in sent.get('~actor_contacts', [])]
    assert all(set(c.split(',')) <= set(names) for c in contacts)
    assert bool(contacts) == bool(sim.actor_contacts())

"""omni_sim.sim_node.SensorPublisher's schedule: the rims' and the turret's joint states at
~joint_state_rate, the passive rollers' in messages of their own at ~roller_joint_rate (0:
never), so that robot_state_publisher sends their 32 frames on /tf at that rate only."""
from collections import defaultdict

import numpy as np
import pytest

from omni_description.description import robot_description
from omni_sim.params import SimParams
from omni_sim.sdf_world import load_world
from omni_sim.sim_core import OmniSim
from omni_sim.sim_node import SensorPublisher


class Recorder:
    def __init__(self, sent, topic):
        self.sent, self.topic = sent, topic

    def publish(self, msg):
        self.sent[self.topic].append(msg)


class CountingRecorder(Recorder):
    """A rospy.Publisher's get_num_connections: nobody listens to the topics in ``unheard``."""

    def __init__(self, sent, topic, unheard):
        super().__init__(sent, topic)
        self.unheard = unheard

    def get_num_connections(self):
        return 0 if self.topic in self.unheard else 1


def run(roller_rate: float, seconds: float = 2.0, unheard=None):
    prm = SimParams(x=2.0, y=3.0, roller_joint_rate=roller_rate).validate()
    sim = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(0))
    sent = defaultdict(list)
    try:
        if unheard is None:
            pub = SensorPublisher(prm, sim, lambda topic, cls: Recorder(sent, topic))
        else:
            pub = SensorPublisher(prm, sim,
                                  lambda topic, cls: CountingRecorder(sent, topic, unheard))
        for k in range(int(round(seconds / prm.time_step))):
            sim.step()
            pub.publish_due(k + 1)
        if unheard is not None:
            return sent
        return sim.movable_names, sent['/omni_car/joint_states']
    finally:
        sim.close()


def test_rollers_apart_at_their_own_rate():
    names, msgs = run(5.0)
    rollers = [m for m in msgs if all('_roller_' in n for n in m.name)]
    others = [m for m in msgs if not any('_roller_' in n for n in m.name)]
    assert len(rollers) + len(others) == len(msgs)        # never mixed in one message
    assert len(others) == pytest.approx(2.0 * SimParams().joint_state_rate, abs=1)   # for 2 s
    assert len(rollers) == pytest.approx(10, abs=1)        # 5 Hz
    assert len(rollers[0].name) == 32
    assert sorted(rollers[0].name + others[0].name) == sorted(names)   # every movable joint
    assert all(len(m.position) == len(m.velocity) == len(m.name) for m in msgs)
    assert {m.header.stamp for m in rollers} <= {m.header.stamp for m in others}


def test_roller_rate_not_a_multiple_of_the_joint_state_period_is_kept():
    """3 Hz is 67 physics steps, not a multiple of the rims' period: still 3 messages a second."""
    _, msgs = run(3.0)
    rollers = [m for m in msgs if all('_roller_' in n for n in m.name)]
    assert len(rollers) == pytest.approx(6, abs=1)


def test_roller_rate_zero_never_sends_them():
    _, msgs = run(0.0, seconds=0.5)
    assert msgs and not any('_roller_' in n for m in msgs for n in m.name)


def test_roller_rate_above_the_physics_rate_is_refused():
    with pytest.raises(ValueError, match='roller_joint_rate'):
        SimParams(roller_joint_rate=1000.0).validate()


def test_a_topic_nobody_listens_to_is_not_sent():
    sent = run(5.0, seconds=0.5, unheard={'/ground_truth/odom', '/scan'})
    assert not sent['/ground_truth/odom'] and not sent['/scan']
    assert len(sent['/omni_car/imu/data']) == pytest.approx(0.5 * SimParams().imu_rate, abs=1)
    assert len(sent['/clock']) == pytest.approx(0.5 * SimParams().clock_rate, abs=1)
    everything = run(5.0, seconds=0.5, unheard=set())
    assert len(everything['/ground_truth/odom']) == pytest.approx(50, abs=1)
    assert len(everything['/scan']) == pytest.approx(3, abs=1)             # 5 Hz

"""Several robots in one omni_sim world (omni_sim.fleet, sim_robot, lidar_hulls): the ~robots
parameter and its errors; each lidar sees the other robots (at the distance of the closed form)
and never itself; the ray-only hulls move nothing; robot-robot contacts are counted per pair;
each robot's topics under /<name>, its frames <name>/..., one /clock."""
import json
import math
from collections import defaultdict

import numpy as np
import pytest

from omni_description.description import robot_description
from omni_sim.fleet import RobotSpec, robots_from_param
from omni_sim.lidar_hulls import HULL_HALF
from omni_sim.params import SimParams
from omni_sim.sdf_world import load_world
from omni_sim.sim_core import OmniSim
from omni_sim.sim_node import SensorPublisher

# The maze's south-east corridor: free from x 1.11 to 5.77 at y 0.4 (Wall_53, Wall_27).
FACING = (RobotSpec('robot1', 2.0, 0.4, 0.0), RobotSpec('robot2', 3.5, 0.4, math.pi))
QUIET = dict(range_noise=0.0, imu_gyro_noise=0.0, imu_accel_noise=0.0,
             imu_orientation_noise=0.0)


def make(robots=FACING, **kw) -> OmniSim:
    prm = SimParams(**{**QUIET, **kw}).validate()
    return OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(0),
                   robots)


@pytest.fixture
def fleet():
    sim = make()
    yield sim
    sim.close()


def test_robots_parameter_is_read_and_checked():
    assert robots_from_param([]) == () and robots_from_param(None) == ()
    got = robots_from_param([{'name': 'robot1', 'x': 1, 'y': -2.5, 'yaw': 0.5},
                             {'name': 'robot2'}])
    assert got == (RobotSpec('robot1', 1.0, -2.5, 0.5), RobotSpec('robot2', 0.0, 0.0, 0.0))
    for bad, match in (([{'name': 'r1'}, {'name': 'r1'}], "'r1' is given twice"),
                       ([{'name': '1robot'}], r'~robots\[0\].name'),
                       ([{'name': 'robot1', 'z': 1}], "unknown field 'z'"),
                       ([{'name': 'robot1', 'x': 'a'}], r'~robots\[0\].x'),
                       ([{'name': 'robot1', 'yaw': float('nan')}], r'~robots\[0\].yaw'),
                       ({'name': 'robot1'}, 'a list'), (['robot1'], 'mapping')):
        with pytest.raises(ValueError, match=match):
            robots_from_param(bad)


def test_one_robot_by_default_has_no_hull_and_todays_names():
    sim = make(robots=(), x=2.0, y=0.4)
    try:
        assert len(sim.robots) == 1 and sim.robots[0].name == '' and sim.hulls is None
        assert sim.robot_contact_steps == {}
        np.testing.assert_allclose(sim.pose2d()[:2], [2.0, 0.4], atol=1e-6)
    finally:
        sim.close()


def test_each_lidar_sees_the_other_robot_not_itself(fleet):
    fleet.step(20)
    ahead = fleet.params.scan_beams // 2              # beam 0 rad: straight ahead
    for me, other in ((0, 1), (1, 0)):
        r = fleet.robots[me]
        x, y, yaw = r.pose2d()
        lidar = r.sensor_tf['sensor_lidar'][:2, 3]
        lx = x + math.cos(yaw) * lidar[0] - math.sin(yaw) * lidar[1]
        ox = fleet.robots[other].pose2d()[0]
        want = abs(ox - lx) - HULL_HALF[0]            # the other's near face, head-on
        assert r.scan()[ahead] == pytest.approx(want, abs=0.01)
    alone = make(robots=FACING[:1])                    # the same robot with nobody ahead
    try:
        alone.step(20)
        ranges, lone = fleet.robots[0].scan(), alone.robots[0].scan()
        behind = np.r_[0:60, 300:360]                 # its own hull never seen: as alone
        np.testing.assert_allclose(ranges[behind], lone[behind], atol=1e-9)
        assert lone[ahead] > 3.0                       # the wall, 3.8 m away
    finally:
        alone.close()


def test_hulls_move_nothing_and_contacts_are_counted_per_pair(fleet):
    fleet.step(200)
    for r, s in zip(fleet.robots, FACING, strict=True):
        np.testing.assert_allclose(r.pose2d()[:2], [s.x, s.y], atol=1e-4)
    assert fleet.robot_contact_steps == {('robot1', 'robot2'): 0}
    speed = 10.0                                       # [rad/s] rims: robot1 drives ahead
    names = fleet.robots[0].wheel_names()
    sign = {'front_left': -1, 'rear_left': -1, 'front_right': 1, 'rear_right': 1}
    fleet.robots[0].set_wheel_velocities([speed * sign[n] for n in names])
    before = fleet.robots[0].pose2d()[0]
    fleet.step(int(6.0 / fleet.params.time_step))
    assert fleet.robots[0].pose2d()[0] > before + 0.5, 'robot1 did not drive ahead'
    assert fleet.robot_contact_steps[('robot1', 'robot2')] > 0


def test_topics_under_each_name_frames_prefixed_one_clock(fleet):
    sent = defaultdict(list)

    class Recorder:
        def __init__(self, topic):
            self.topic = topic

        def publish(self, msg):
            sent[self.topic].append(msg)

    pubs = [SensorPublisher(fleet.params, fleet, lambda t, c: Recorder(t), r)
            for r in fleet.robots]
    for k in range(1, int(0.5 / fleet.params.time_step) + 1):
        fleet.step()
        for pub in pubs:
            pub.publish_due(k)
    for name in ('robot1', 'robot2'):
        assert sent[f'/{name}/scan'][-1].header.frame_id == f'{name}/sensor_lidar'
        assert sent[f'/{name}/omni_car/imu/data'][-1].header.frame_id == f'{name}/sensor_imu'
        gt = sent[f'/{name}/ground_truth/odom'][-1]
        assert (gt.header.frame_id, gt.child_frame_id) == ('world', f'{name}/base_footprint')
        assert sent[f'/{name}/omni_car/joint_states']
    assert not any(t in sent for t in ('/scan', '/omni_car/joint_states', '/ground_truth/odom'))
    assert len(sent['/clock']) == pytest.approx(0.5 * fleet.params.clock_rate, abs=1)
    assert json.loads(sent['~robot_contacts'][-1].data) == {'robot1,robot2': 0}
    assert len(sent['~robot_contacts']) == 1           # sent again only when a count grows

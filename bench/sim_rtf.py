"""Real-time factor of the simulator, headless, robot driving a circle in the maze.

Runs the node's own loop body (omni_sim.sim_node.SensorPublisher + OmniSim) with the lidar at
10 Hz, IMU, joint states, ground truth and /clock at 100 Hz; every message is built and
serialised exactly as rospy would before sending (no master, no subscriber: the TCP send and
the subscribers' cost are not included). Also the core alone (physics + lidar, no messages).
"rtf" is sim time over wall time; "rtf_cpu" over this process's CPU time (what the loop would
reach on an idle core: the machine is shared, so wall-time figures vary with the load).
Prints one JSON line: {"rtf": ..., "rtf_cpu": ..., "rtf_core_only": ..., ...}.
    .venv/bin/python bench/sim_rtf.py [sim_seconds]
"""
import io
import json
import sys
import time

import numpy as np

from omni_description.description import robot_description
from omni_kinematics.kinematics import default_drive
from omni_sim.params import SimParams
from omni_sim.sdf_world import load_world
from omni_sim.sim_core import OmniSim
from omni_sim.sim_node import SensorPublisher


class SerialisingStub:
    """Stands in for rospy.Publisher: serialises each message, counts bytes."""

    def __init__(self, topic, msg_class):
        self.topic = topic
        self.bytes = 0
        self.count = 0

    def publish(self, msg):
        buf = io.BytesIO()
        msg.serialize(buf)
        self.bytes += buf.tell()
        self.count += 1


def run(sim_seconds: float, publish: bool) -> dict:
    prm = SimParams(x=2.0, y=3.0, scan_rate=10.0, real_time_factor=0.0).validate()
    sim = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(0))
    kin, mapping = default_drive()
    w = mapping.to_joints(kin.inverse(0.3, 0.0, 0.5))            # joint order
    by_name = dict(zip(mapping.joint_names, w, strict=True))
    sim.set_wheel_velocities([by_name[n] for n in sim.wheel_names()])
    stubs = []

    def make_pub(topic, cls):
        stubs.append(SerialisingStub(topic, cls))
        return stubs[-1]

    sensors = SensorPublisher(prm, sim, make_pub)
    every_scan = prm.steps_per(prm.scan_rate)
    n = int(round(sim_seconds / prm.time_step))
    t0, c0 = time.perf_counter(), time.process_time()
    for k in range(1, n + 1):
        sim.step()
        if publish:
            sensors.publish_due(k)
        elif k % every_scan == 0:
            sim.scan()
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    pose = sim.pose2d()
    sim.close()
    return {'rtf': sim_seconds / wall, 'rtf_cpu': sim_seconds / cpu, 'wall_s': wall,
            'end_pose': pose.round(3).tolist(), 'messages': {s.topic: s.count for s in stubs}}


def main():
    sim_seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
    full = run(sim_seconds, publish=True)
    core = run(sim_seconds, publish=False)
    print(json.dumps({'rtf': round(full['rtf'], 2), 'rtf_cpu': round(full['rtf_cpu'], 2),
                      'rtf_core_only': round(core['rtf'], 2),
                      'rtf_core_only_cpu': round(core['rtf_cpu'], 2),
                      'sim_seconds': sim_seconds, 'time_step': SimParams().time_step,
                      'scan_rate_hz': 10.0, 'messages': full['messages'],
                      'end_pose': full['end_pose']}))


if __name__ == '__main__':
    main()

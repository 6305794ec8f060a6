"""Drive accuracy of the simulated robot: the four motions of the sim_drive rostest, headless.

From rest at (2, 3) in the maze, 3 s each: 0.3 m/s forward, 0.3 m/s sideways, 0.3 m/s at 45 deg,
1 rad/s rotation. Wheel speeds from omni_kinematics (the IK that omni_ik runs), applied to the
core directly (no ROS: no message latency, no command timeout). Errors against the commanded
motion: displacement in % of v * 3 s (for the rotation the drift, in metres),
heading in degrees (for the rotation: turned angle minus 3 rad).
Prints one JSON line: {"max_disp_err_pct": ..., "max_heading_err_deg": ..., "motions": {...}}.
    .venv/bin/python bench/drive_accuracy.py
"""
import json
import math

import numpy as np

from omni_common.se2 import wrap_angle
from omni_description.description import robot_description
from omni_kinematics.kinematics import default_drive
from omni_sim.params import SimParams
from omni_sim.sdf_world import load_world
from omni_sim.sim_core import OmniSim

DURATION = 3.0
MOTIONS = {'forward': (0.3, 0.0, 0.0), 'sideways': (0.0, 0.3, 0.0),
           'diagonal': (0.3 / math.sqrt(2), 0.3 / math.sqrt(2), 0.0), 'rotation': (0.0, 0.0, 1.0)}


def main():
    prm = SimParams(x=2.0, y=3.0).validate()
    sim = OmniSim(robot_description(), load_world(prm.world), prm, np.random.default_rng(0))
    kin, mapping = default_drive()
    out = {}
    for name, (vx, vy, wz) in MOTIONS.items():
        sim.reset()
        sim.step(int(round(0.5 / prm.time_step)))
        p0 = sim.pose2d()
        w = dict(zip(mapping.joint_names, mapping.to_joints(kin.inverse(vx, vy, wz)),
                     strict=True))
        sim.set_wheel_velocities([w[n] for n in sim.wheel_names()])
        sim.step(int(round(DURATION / prm.time_step)))
        p1 = sim.pose2d()
        sim.set_wheel_velocities(np.zeros(4))
        d = p1[:2] - p0[:2]
        turned = wrap_angle(p1[2] - p0[2])
        if wz == 0.0:
            want = np.array([vx, vy]) * DURATION
            disp_err = 100.0 * np.linalg.norm(d - want) / np.linalg.norm(want)
            head_err = math.degrees(abs(turned))
            out[name] = {'disp_err_pct': round(disp_err, 3), 'heading_err_deg': round(head_err, 3),
                         'displacement_m': d.round(4).tolist()}
        else:
            head_err = math.degrees(abs(wrap_angle(turned - wz * DURATION)))
            out[name] = {'heading_err_deg': round(head_err, 3),
                         'turned_deg': round(math.degrees(turned), 3),
                         'drift_m': round(float(np.linalg.norm(d)), 5)}
    sim.close()
    print(json.dumps({
        'max_disp_err_pct': max(m['disp_err_pct'] for m in out.values() if 'disp_err_pct' in m),
        'max_heading_err_deg': max(m['heading_err_deg'] for m in out.values()),
        'motions': out}))


if __name__ == '__main__':
    main()

"""Drive accuracy of the simulated robot: the four motions of the sim_drive rostest, headless.

From rest at (2, 3) in the maze, 3 s each: 0.3 m/s forward, 0.3 m/s sideways, 0.3 m/s at 45 deg,
1 rad/s rotation. Wheel speeds from omni_kinematics (the IK that omni_ik runs), applied to the
core directly (no ROS: no message latency, no command timeout). Errors against the commanded
motion: displacement in % of v * 3 s (for the rotation the drift, in metres),
heading in degrees (for the rotation: turned angle minus 3 rad).
Prints one JSON line: {"max_disp_err_pct": ..., "max_heading_err_deg": ..., "motions": {...}}.

``--yaws N``: the same four motions from N spawn headings over 0..90 degrees (the X is symmetric
under 90 degrees), in a world of nothing but the ground plane, with the simulator's friction
model and, as the baseline, pybullet's default cone friction; prints a line per heading and a
summary with each model's worst errors (the cone's grip depends on the heading: see
omni_sim.sim_core).
    .venv/bin/python bench/drive_accuracy.py [--yaws 13]
"""
import argparse
import json
import math
import tempfile
from pathlib import Path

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
GROUND_ONLY = """<?xml version="1.0"?>
<sdf version="1.6"><world name="ground_only"><model name="ground_plane"><static>true</static>
<link name="link"><collision name="collision"><geometry><plane><normal>0 0 1</normal>
<size>100 100</size></plane></geometry></collision></link></model></world></sdf>
"""


def motions(prm: SimParams) -> dict:
    """The four motions from rest at the spawn pose; errors in the start's body frame."""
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
        c, s = math.cos(p0[2]), math.sin(p0[2])
        d = np.array([[c, s], [-s, c]]) @ (p1[:2] - p0[:2])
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
    return out


def worst(out: dict) -> dict:
    return {'max_disp_err_pct': max(m['disp_err_pct'] for m in out.values()
                                    if 'disp_err_pct' in m),
            'max_heading_err_deg': max(m['heading_err_deg'] for m in out.values())}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--yaws', type=int, default=0, help='spawn headings over 0..90 deg')
    ns = ap.parse_args()
    if ns.yaws <= 0:
        out = motions(SimParams(x=2.0, y=3.0).validate())
        print(json.dumps({**worst(out), 'motions': out}))
        return
    with tempfile.TemporaryDirectory() as tmp:
        world = Path(tmp) / 'ground_only.world'
        world.write_text(GROUND_ONLY)
        summary = {}
        for cone in (False, True):
            label = 'cone_friction' if cone else 'simulator'
            rows = []
            for yaw in np.linspace(0.0, 90.0, ns.yaws):
                prm = SimParams(world=str(world), yaw=math.radians(yaw),
                                cone_friction=cone).validate()
                w = worst(motions(prm))
                rows.append(w)
                print(json.dumps({'model': label, 'yaw_deg': round(float(yaw), 2), **w}),
                      flush=True)
            summary[label] = {k: max(r[k] for r in rows) for k in rows[0]}
        print(json.dumps({'summary': True, 'yaws': ns.yaws, **summary}))


if __name__ == '__main__':
    main()

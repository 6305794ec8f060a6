"""A generated warehouse as a Gazebo SDF world file, and the ``make_warehouse`` CLI (no rospy).

:func:`to_sdf` writes one static model of boxes (walls and shelves, ``wall_height`` and
``shelf_height`` high) and cylinders (pillars) on a ground plane; :func:`write` generates the
world of a seed (:func:`omni_sim.warehouse.generate`) and writes it.

CLI: ``rosrun omni_sim make_warehouse SIZE --seed N -o FILE`` writes the SDF and prints one JSON
line with the spawn pose (``x``, ``y``, ``yaw``) and the layout's counts.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from omni_sim import warehouse

HEADER = """<?xml version="1.0" ?>
<!--
  {name}: a generated warehouse (omni_sim.warehouse, seed {seed}), {size:g} x {size:g} m centred
  on the origin: outer walls, {rooms} rooms along the north wall, {shelves} shelf boxes, {pillars}
  pillars. Spawn: x {sx}, y {sy}, yaw {syaw}.
-->
<sdf version="1.6">
  <world name="default">
    <light name="sun" type="directional">
      <cast_shadows>true</cast_shadows>
      <pose>0 0 10 0 0 0</pose>
      <diffuse>0.8 0.8 0.8 1</diffuse>
      <specular>0.2 0.2 0.2 1</specular>
      <direction>-0.5 0.1 -0.9</direction>
    </light>
    <physics name="default_physics" default="true" type="ode">
      <max_step_size>0.001</max_step_size>
      <real_time_factor>1</real_time_factor>
      <real_time_update_rate>1000</real_time_update_rate>
    </physics>
    <model name="ground_plane">
      <static>true</static>
      <link name="link">
        <collision name="collision">
          <geometry><plane><normal>0 0 1</normal><size>{plane} {plane}</size></plane></geometry>
          <surface><friction><ode><mu>100</mu><mu2>50</mu2></ode></friction></surface>
        </collision>
      </link>
    </model>
    <model name="warehouse">
      <static>true</static>
"""
LINK = """      <link name="{name}">
        <pose>{x:.4f} {y:.4f} {z:.4f} 0 0 0</pose>
        <collision name="collision"><geometry>{geom}</geometry></collision>
        <visual name="visual"><geometry>{geom}</geometry></visual>
      </link>
"""
FOOTER = """    </model>
  </world>
</sdf>
"""


def to_sdf(w: warehouse.Warehouse, name: str = 'warehouse', seed=None) -> str:
    p = w.params
    out = [HEADER.format(name=name, seed=seed, size=w.size, rooms=w.rooms,
                         shelves=len(w.shelves), pillars=len(w.pillars), sx=w.spawn[0],
                         sy=w.spawn[1], syaw=w.spawn[2], plane=int(max(100, w.size + 20)))]
    for b in w.boxes:
        hz = p.wall_height if b.kind == 'wall' else p.shelf_height
        geom = f'<box><size>{b.sx:.4f} {b.sy:.4f} {hz:g}</size></box>'
        out.append(LINK.format(name=b.name, x=b.cx, y=b.cy, z=hz / 2.0, geom=geom))
    for c in w.pillars:
        geom = (f'<cylinder><radius>{c.radius:g}</radius><length>{p.wall_height:g}</length>'
                f'</cylinder>')
        out.append(LINK.format(name=c.name, x=c.cx, y=c.cy, z=p.wall_height / 2.0, geom=geom))
    out.append(FOOTER)
    return ''.join(out)


def summary(w: warehouse.Warehouse, path: str, seed: int) -> dict:
    return {'world': path, 'size_m': w.size, 'seed': seed, 'x': w.spawn[0], 'y': w.spawn[1],
            'yaw': w.spawn[2], 'rooms': w.rooms, 'doors': len(w.doors),
            'shelves': len(w.shelves), 'pillars': len(w.pillars), 'attempts': w.attempts}


def write(size: float, seed: int, path: str | Path,
          params: warehouse.WarehouseParams | None = None) -> dict:
    """Generate the world of ``seed``, write its SDF to ``path``; returns :func:`summary`."""
    w = warehouse.generate(size, np.random.default_rng(seed), params)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(to_sdf(w, path.stem, seed))
    return summary(w, str(path), seed)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='make_warehouse',
                                 description=warehouse.__doc__.splitlines()[0])
    ap.add_argument('size', type=float, help='side of the square [m], e.g. 10, 30, 60, 100')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('-o', '--output', required=True, help='the .world file to write')
    ns = ap.parse_args(argv)
    try:
        print(json.dumps(write(ns.size, ns.seed, ns.output)))
    except (ValueError, RuntimeError) as err:
        print(f'make_warehouse: {err}', file=sys.stderr)
        return 1
    return 0


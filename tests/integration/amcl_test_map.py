#!/usr/bin/env python3
"""Test helper: the maze's walls rasterised from the SDF, served as map_server would.

Until the SLAM's maps/maze.yaml exists, the AMCL rostests use this ground-truth map: every cell
whose centre lies within half a cell of a wall footprint (omni_sim.sdf_world) is occupied, every
other cell inside the bounding box free. The map is in the world frame (the maze map frame).
It is written to ``~out_dir`` in map_server's format (PGM 0 occupied / 254 free, YAML) for
inspection, published latched on /map and /map_metadata, and served on static_map.

~world (str): the SDF world; ~resolution (float, 0.05 m); ~out_dir (str, a temp dir).
"""
import os
import tempfile

import numpy as np
import rospy
from nav_msgs.msg import MapMetaData, OccupancyGrid
from nav_msgs.srv import GetMap, GetMapResponse

from omni_sim.sdf_world import distance_to_walls, load_world, world_footprints

MARGIN = 0.5  # [m] free border around the walls' bounding box


def rasterise(world_path: str, res: float):
    shapes = world_footprints(load_world(world_path))
    pts = np.concatenate([r.corners() for r in shapes if hasattr(r, "corners")])
    lo = np.floor((pts.min(axis=0) - MARGIN) / res) * res
    hi = pts.max(axis=0) + MARGIN
    w, h = (np.ceil((hi - lo) / res)).astype(int)
    cx = lo[0] + (np.arange(w) + 0.5) * res
    cy = lo[1] + (np.arange(h) + 0.5) * res
    gx, gy = np.meshgrid(cx, cy)
    d = np.concatenate([distance_to_walls(shapes, np.c_[gx.ravel()[k:k + 20000],
                                                         gy.ravel()[k:k + 20000]])
                        for k in range(0, gx.size, 20000)])
    data = np.where(d.reshape(h, w) <= res / 2.0, 100, 0).astype(np.int8)
    return data, (float(lo[0]), float(lo[1]))


def write_map_files(data, res, origin, out_dir, name="maze_truth"):
    pgm = np.where(data[::-1] == 100, 0, 254).astype(np.uint8)
    with open(os.path.join(out_dir, name + ".pgm"), "wb") as f:
        f.write(b"P5\n%d %d\n255\n" % (pgm.shape[1], pgm.shape[0]))
        f.write(pgm.tobytes())
    with open(os.path.join(out_dir, name + ".yaml"), "w") as f:
        f.write(f"image: {name}.pgm\nresolution: {res}\norigin: [{origin[0]}, {origin[1]}, 0.0]\n"
                "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")


def main():
    rospy.init_node("amcl_test_map")
    world = rospy.get_param("~world")
    res = float(rospy.get_param("~resolution", 0.05))
    out_dir = rospy.get_param("~out_dir", "") or tempfile.mkdtemp(prefix="amcl_test_map_")
    data, origin = rasterise(world, res)
    write_map_files(data, res, origin, out_dir)
    msg = OccupancyGrid()
    msg.header.frame_id = "map"
    msg.header.stamp = rospy.Time.now()
    msg.info = MapMetaData(map_load_time=msg.header.stamp, resolution=res,
                           width=data.shape[1], height=data.shape[0])
    msg.info.origin.position.x, msg.info.origin.position.y = origin
    msg.info.origin.orientation.w = 1.0
    msg.data = data.ravel().tolist()
    rospy.Publisher("map_metadata", MapMetaData, queue_size=1, latch=True).publish(msg.info)
    rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True).publish(msg)
    rospy.Service("static_map", GetMap, lambda _req: GetMapResponse(map=msg))
    rospy.loginfo("amcl_test_map: %d x %d cells at %.2f m, files in %s", data.shape[1],
                  data.shape[0], res, out_dir)
    rospy.spin()


if __name__ == "__main__":
    main()

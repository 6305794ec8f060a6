"""map_saver: save the next map received on ``map`` as map_server files.

Usage: ``rosrun map_server map_saver [-f PATH] [--occ 65] [--free 25] [map:=topic]`` (or
``rosrun omni_slam map_saver ...``, the same node)

Subscribed: ``map`` (nav_msgs/OccupancyGrid). Writes PATH.pgm (0 occupied for values >= occ,
254 free for 0 <= value <= free, 205 otherwise) and PATH.yaml, then exits with status 0 (1 if the
files cannot be written, 2 on bad arguments).
"""
from __future__ import annotations

import argparse
import sys

from omni_slam.map_io import MapFileError, save_map


def parse_args(args: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="map_saver", description="save a map to PGM + YAML")
    ap.add_argument("-f", dest="path", default="map", help="output path without extension")
    ap.add_argument("--occ", type=int, default=65, help="occupied threshold [0..100]")
    ap.add_argument("--free", type=int, default=25, help="free threshold [0..100]")
    ns = ap.parse_args(args)
    if not (0 <= ns.free < ns.occ <= 100):
        ap.error("thresholds must satisfy 0 <= free < occ <= 100")
    return ns


def main(argv=None) -> int:
    import rospy
    from nav_msgs.msg import OccupancyGrid

    from omni_common.conversions import grid_from_msg
    from omni_common.node import init
    ns = parse_args(rospy.myargv(sys.argv if argv is None else argv)[1:])
    init("map_saver", anonymous=True)
    rospy.loginfo("map_saver: waiting for the map")
    try:
        msg = rospy.wait_for_message("map", OccupancyGrid)
    except rospy.ROSInterruptException:
        return 1
    data, resolution, origin = grid_from_msg(msg)
    try:
        pgm, yml = save_map(ns.path, data, resolution, origin, ns.occ, ns.free)
    except MapFileError as e:
        rospy.logfatal(f"map_saver: {e}")
        return 1
    rospy.loginfo(f"map_saver: {data.shape[1]} x {data.shape[0]} map written to {pgm} and {yml}")
    return 0

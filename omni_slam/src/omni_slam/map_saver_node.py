"""map_saver: save the next map received on ``map`` as map_server files.

Usage: ``rosrun map_server map_saver [-f PATH] [--occ 65] [--free 25] [map:=topic]`` (or
``rosrun omni_slam map_saver ...``, the same node)

ROS API: docs/slam.md#ros-api-map_saver, generated from ``API`` below. Writes PATH.pgm (0 occupied
for values >= occ, 254 free for 0 <= value <= free, 205 otherwise) and PATH.yaml, then exits with
status 0 (1 if the files cannot be written, 2 on bad arguments). PATH is relative to the current
directory, whose folder must exist: map_saver creates no directories and refuses a path into a
missing one at once, before waiting for a map. Existing files are replaced, and the log says so (a
warning naming each); each file is written under a temporary name and renamed, so an interrupted
save leaves the old map whole. A malformed map message (data that does not fill width x height, a
resolution that is not positive) is dropped with a warning and map_saver waits for the next.
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from omni_common.api import NodeApi, Topic
from omni_slam.io.map_files import MapFileError, map_paths, save_map

API = NodeApi(
    name="map_saver", page="docs/slam.md",
    summary="Saves the next map received as map_server files (-f PATH, --occ, --free on the "
            "command line; no parameters).",
    subscribes=(Topic("map", "nav_msgs/OccupancyGrid", "the next map, then the node exits",
                      computed="rospy.wait_for_message('map'), not a Subscriber"),))


def parse_args(args: list[str]) -> argparse.Namespace:
    ap = argparse.ArgumentParser(prog="map_saver", description="save a map to PGM + YAML")
    ap.add_argument("-f", dest="path", default="map", help="output path without extension")
    ap.add_argument("--occ", type=int, default=65, help="occupied threshold [0..100]")
    ap.add_argument("--free", type=int, default=25, help="free threshold [0..100]")
    ns = ap.parse_args(args)
    if not (0 <= ns.free < ns.occ <= 100):
        ap.error("thresholds must satisfy 0 <= free < occ <= 100")
    return ns


def check_target(path) -> tuple[Path, Path]:
    """The PGM and YAML paths for ``path``; MapFileError when their directory does not exist
    or is not writable, or when one of them is a directory."""
    pgm, yml = map_paths(path)
    folder = pgm.parent
    if not folder.is_dir():
        raise MapFileError(f"{path}: directory {folder.resolve()} does not exist (map_saver "
                           f"creates none)")
    for target in (pgm, yml):
        if target.is_dir():
            raise MapFileError(f"{target}: is a directory")
    if not os.access(folder, os.W_OK):
        raise MapFileError(f"{path}: directory {folder.resolve()} is not writable")
    return pgm, yml


def main(argv=None) -> int:
    import rospy

    from omni_common.conversions import OccupancyGridArray, grid_from_msg
    from omni_common.node import init
    ns = parse_args(rospy.myargv(sys.argv if argv is None else argv)[1:])
    try:  # before contacting the master: a bad path fails at once, with or without one
        pgm, yml = check_target(ns.path)
    except MapFileError as e:
        print(f"map_saver: {e}", file=sys.stderr)
        return 1
    init("map_saver", anonymous=True)
    rospy.loginfo("map_saver: waiting for the map")
    while True:
        try:
            msg = rospy.wait_for_message("map", OccupancyGridArray)
        except rospy.ROSInterruptException:
            return 1
        try:
            data, resolution, origin = grid_from_msg(msg)
            break
        except ValueError as e:
            rospy.logwarn(f"map_saver: dropped a malformed map ({e}); waiting for the next")
    for existing in (p for p in (pgm, yml) if p.exists()):
        rospy.logwarn(f"map_saver: overwriting {existing.resolve()}")
    try:
        pgm, yml = save_map(ns.path, data, resolution, origin, ns.occ, ns.free)
    except MapFileError as e:
        rospy.logfatal(f"map_saver: {e}")
        return 1
    rospy.loginfo(f"map_saver: {data.shape[1]} x {data.shape[0]} map written to {pgm} and {yml}")
    return 0

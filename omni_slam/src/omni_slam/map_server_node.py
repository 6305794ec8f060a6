"""map_server: serve a map file (map_server's YAML + image format) to the ROS graph.

Usage: ``rosrun map_server map_server PATH.yaml`` (or ``rosrun omni_slam map_server PATH.yaml``)

ROS API: docs/slam.md#ros-api-map_server, generated from ``API`` below. A bad ``~frame_id`` is
fatal (exit 1). A missing or malformed file logs an error naming the file and exits with status 1.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass

from omni_common.api import NodeApi, ParamSet, Topic
from omni_common.node import init, read_params
from omni_common.params import Params, frame
from omni_slam.io.map_files import MapFileError, load_map

USAGE = "usage: map_server PATH.yaml"


@dataclass(frozen=True)
class MapServerParams(Params):
    """The node's ``~<name>`` parameters."""

    frame_id: str = frame("map", doc="the published map's frame")


API = NodeApi(
    name="map_server", page="docs/slam.md",
    summary="Serves a map file (map_server's YAML and image) to the ROS graph; its path is the "
            "command line's one argument.",
    params=(ParamSet(MapServerParams),),
    publishes=(Topic("map", "nav_msgs/OccupancyGrid", "the map (latched)"),
               Topic("map_metadata", "nav_msgs/MapMetaData", "its metadata (latched)")),
    services=(Topic("static_map", "nav_msgs/GetMap", "the map"),))


def main(argv=None) -> int:
    import rospy
    from nav_msgs.msg import MapMetaData, OccupancyGrid
    from nav_msgs.srv import GetMap, GetMapResponse

    from omni_common.conversions import grid_to_msg
    args = rospy.myargv(sys.argv if argv is None else argv)[1:]
    if len(args) != 1:
        print(USAGE, file=sys.stderr)
        return 2
    try:  # before contacting the master: a bad file fails at once, with or without one
        m = load_map(args[0])
    except MapFileError as e:
        print(f"map_server: {e}", file=sys.stderr)
        return 1
    init("map_server")
    params = read_params(MapServerParams)
    msg = grid_to_msg(m.data.clip(-128, 127), m.resolution, m.origin, params.frame_id,
                      rospy.Time.now())
    rospy.Service("static_map", GetMap, lambda _req: GetMapResponse(map=msg))
    rospy.Publisher("map_metadata", MapMetaData, queue_size=1, latch=True).publish(msg.info)
    rospy.Publisher("map", OccupancyGrid, queue_size=1, latch=True).publish(msg)
    rospy.loginfo(f"map_server: {m.width} x {m.height} map at {m.resolution:.3f} m/cell "
                  f"from {args[0]}")
    rospy.spin()
    return 0

"""
What a steered boat's real track swept, from its recording: the boat node's ``record_path``.

Reads ``/boat/odom`` (every pose the boat published), the last ``/coverage_grid`` and the last
``/map`` of a rosbag2 directory, and prints:

- the swept coverage of the track: the tool (a segment of the coverage grid's cell, the tool
  width, across the heading) swept between each two published poses
  (``sailing.swept_area``), over the grid's navigable water reachable from the first pose;
- the track's lowest clearance: the least distance of a published pose from the map's land;
- how many poses, and the time their stamps span (the clock of the ROS graph, not boat time).

The poses are those the boat published (at its ``rate_hz``), so on curves the swept area is
that of the chords between them.

    .venv/bin/python tools/track_sweep.py out/run/bag
"""

import sys

from lake_coverage.geometry import map_to_grid, points_to_cells
from lake_coverage.messages import occupancy_grid_to_lake_map, quaternion_to_yaw
from lake_coverage.recording import read_bag
from lake_coverage.sailing import LandClearance, sweepable_water, swept_area
from nav_msgs.msg import OccupancyGrid, Odometry
import numpy as np
from rclpy.serialization import deserialize_message


def read_track(path):
    """Return (poses N x 3 in the map frame, the last /coverage_grid, the last /map)."""
    poses, stamps, grid, lake = [], [], None, None
    for topic, _kind, data, _time_ns in read_bag(path):
        if topic == '/boat/odom':
            message = deserialize_message(data, Odometry)
            pose = message.pose.pose
            poses.append((pose.position.x, pose.position.y, quaternion_to_yaw(pose.orientation)))
            stamps.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)
        elif topic == '/coverage_grid':
            grid = deserialize_message(data, OccupancyGrid)
        elif topic == '/map':
            lake = deserialize_message(data, OccupancyGrid)
    if not poses or grid is None or lake is None:
        raise SystemExit(f'{path}: needs /boat/odom, /coverage_grid and /map; it has '
                         f'{len(poses)} poses, grid {grid is not None}, map {lake is not None}')
    return np.array(poses), np.array(stamps), grid, lake


def main(path):
    """Print the figures of one recording."""
    poses, stamps, grid_message, map_message = read_track(path)
    grid = occupancy_grid_to_lake_map(grid_message)
    lake_map = occupancy_grid_to_lake_map(map_message)
    tool_width = grid.resolution
    navigable = grid.water
    (column, row), = points_to_cells(poses[:1, :2], grid).tolist()
    water = sweepable_water(navigable, (column, row), tool_width)
    on_grid = np.column_stack([map_to_grid(poses[:, :2], grid.origin),
                               poses[:, 2] - grid.origin[2]])
    swept, _ = swept_area(on_grid, tool_width, water)
    land = LandClearance(lake_map.water, lake_map.resolution)
    clearance = land.point_distances(map_to_grid(poses[:, :2], lake_map.origin)).min()
    print(f'{path}: {len(poses)} poses stamped over {stamps[-1] - stamps[0]:,.1f} s; '
          f'the track swept {swept / water.area:.2%} ({swept:,.1f} of {water.area:,.1f} m2, '
          f'tool {tool_width:g} m); lowest clearance of a pose {clearance:.3f} m')


if __name__ == '__main__':
    if len(sys.argv) != 2:
        raise SystemExit('usage: track_sweep.py BAG_DIRECTORY')
    main(sys.argv[1])

"""
What a steered boat's real track swept, from its recording: the boat node's ``record_path``.

Reads ``/boat/odom`` (every pose the boat published), ``/coverage_grid`` and ``/map`` of a
rosbag2 directory, and prints:

- the swept coverage of the track: the tool (a segment of the coverage grid's cell, the tool
  width, across the heading) swept between each two published poses
  (``sailing.swept_area``), over the grid's navigable water reachable from the first pose;
- the track's lowest clearance: the least distance from the map's land of the polyline through
  the published poses (``sailing.LandClearance.distances``), not only of the poses;
- how many poses, and the time their stamps span (the clock of the ROS graph, not boat time).

The poses are those the boat published (at its ``rate_hz``), so on curves the swept area and
the clearance are those of the chords between them.

A recording that holds two different maps or coverage grids caught another graph's messages
(a test run on the same ROS domain, say): it is refused, with what it holds, rather than
measured against whichever came last.  ``--map YAML`` measures the clearance against a map file
instead of the recorded ``/map``.

    .venv/bin/python tools/track_sweep.py out/run/bag [--map config/maps/demo_lake.yaml]
"""

import argparse

from lake_coverage.errors import MapLoadError
from lake_coverage.geometry import map_to_grid, points_to_cells
from lake_coverage.maps import load_map
from lake_coverage.messages import occupancy_grid_to_lake_map, quaternion_to_yaw
from lake_coverage.recording import read_bag, RecordingError
from lake_coverage.sailing import LandClearance, sweepable_water, swept_area
from nav_msgs.msg import OccupancyGrid, Odometry
import numpy as np
from rclpy.serialization import deserialize_message


def _grid_key(message):
    """Return what tells one OccupancyGrid from another: its size, placement and cells."""
    info = message.info
    origin = info.origin.position
    return (info.width, info.height, round(info.resolution, 9), round(origin.x, 9),
            round(origin.y, 9), np.asarray(message.data, dtype=np.int8).tobytes())


def _describe(messages, begin_ns):
    """Return the grids of ``messages`` in words: size, resolution, when first recorded."""
    return '; '.join(f'{message.info.width} x {message.info.height} cells of '
                     f'{message.info.resolution:g} m, first {(time_ns - begin_ns) / 1e9:,.1f} s '
                     f'into the recording' for message, time_ns in messages)


def read_track(path, with_map=True):
    """
    Return (poses N x 3 in the map frame, their stamps, the /coverage_grid, the /map or None).

    :param with_map: False reads no /map (the caller has the map from a file).
    :raises SystemExit: when a topic is missing, or two different grids share one.
    """
    poses, stamps = [], []
    grids = {'/coverage_grid': {}, **({'/map': {}} if with_map else {})}
    begin_ns = None
    for topic, _kind, data, time_ns in read_bag(path):
        begin_ns = time_ns if begin_ns is None else begin_ns
        if topic == '/boat/odom':
            message = deserialize_message(data, Odometry)
            pose = message.pose.pose
            poses.append((pose.position.x, pose.position.y, quaternion_to_yaw(pose.orientation)))
            stamps.append(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)
        elif topic in grids:
            message = deserialize_message(data, OccupancyGrid)
            grids[topic].setdefault(_grid_key(message), (message, time_ns))
    for topic, distinct in grids.items():
        if len(distinct) > 1:
            raise SystemExit(f'{path}: {len(distinct)} different {topic} messages '
                             f'({_describe(distinct.values(), begin_ns)}); the recording caught '
                             f"another graph's messages: record on a ROS domain of its own"
                             + (', or pass --map YAML' if topic == '/map' else ''))
    grid = next(iter(grids['/coverage_grid'].values()), (None,))[0]
    lake = next(iter(grids.get('/map', {}).values()), (None,))[0]
    if not poses or grid is None:
        raise SystemExit(f'{path}: needs /boat/odom and /coverage_grid; it has {len(poses)} '
                         f'poses, grid {grid is not None}')
    return np.array(poses), np.array(stamps), grid, lake


def main(path, map_path=None):
    """Print the figures of one recording, its clearance from ``map_path``'s land if given."""
    try:
        poses, stamps, grid_message, map_message = read_track(path, with_map=map_path is None)
    except RecordingError as error:
        raise SystemExit(str(error))
    if map_path is not None:
        try:
            lake_map = load_map(map_path)
        except MapLoadError as error:
            raise SystemExit(f'{map_path}: {error}')
    elif map_message is None:
        raise SystemExit(f'{path}: has no /map; pass --map YAML')
    else:
        lake_map = occupancy_grid_to_lake_map(map_message)
    grid = occupancy_grid_to_lake_map(grid_message)
    tool_width = grid.resolution
    navigable = grid.water
    (column, row), = points_to_cells(poses[:1, :2], grid).tolist()
    water = sweepable_water(navigable, (column, row), tool_width)
    on_grid = np.column_stack([map_to_grid(poses[:, :2], grid.origin),
                               poses[:, 2] - grid.origin[2]])
    swept, _ = swept_area(on_grid, tool_width, water)
    land = LandClearance(lake_map.water, lake_map.resolution, lake_map.shore)
    clearance = land.distances(map_to_grid(poses[:, :2], lake_map.origin)).min() \
        if len(poses) > 1 else land.point_distances(map_to_grid(poses[:, :2],
                                                                lake_map.origin)).min()
    print(f'{path}: {len(poses)} poses stamped over {stamps[-1] - stamps[0]:,.1f} s; '
          f'the track swept {swept / water.area:.2%} ({swept:,.1f} of {water.area:,.1f} m2, '
          f'tool {tool_width:g} m); lowest clearance of the track {clearance:.3f} m from the '
          f'land of {map_path or "the recorded /map"}')


if __name__ == '__main__':
    parser = argparse.ArgumentParser(description="What a steered boat's recorded track swept.")
    parser.add_argument('bag', help="the rosbag2 directory of the boat node's record_path")
    parser.add_argument('--map', dest='map_path', help='a map YAML to measure the clearance '
                        'against, instead of the recorded /map')
    arguments = parser.parse_args()
    main(arguments.bag, arguments.map_path)

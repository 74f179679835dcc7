"""
Grid cells <-> map-frame metres, for a LakeMap's resolution and origin (x, y, yaw).

Cell (x, y) covers [x, x + 1) x [y, y + 1) in grid units; its centre is at (x + 0.5, y + 0.5)
cells from the origin, rotated by the origin's yaw, as in nav_msgs/OccupancyGrid.
"""

import math

import numpy as np


def cell_centres(cells, lake_map):
    """Return float array (N, 2): map-frame metres of the centres of (x, y) cells."""
    cells = np.asarray(cells, dtype=np.float64).reshape(-1, 2)
    return grid_to_map((cells + 0.5) * lake_map.resolution, lake_map.origin)


def cell_centre(x, y, lake_map):
    """Return the map-frame (x, y) metres of cell (x, y)'s centre: ``cell_centres`` of one."""
    origin_x, origin_y, yaw = lake_map.origin
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    grid_x, grid_y = (x + 0.5) * lake_map.resolution, (y + 0.5) * lake_map.resolution
    return (origin_x + cos_yaw * grid_x - sin_yaw * grid_y,
            origin_y + sin_yaw * grid_x + cos_yaw * grid_y)


def feet_on_segments(point, starts, ends):
    """
    Return the nearest point of each segment to ``point``, and its distance: (K, 2), (K,).

    The segments run from ``starts`` to ``ends`` (K, 2); a segment of no length has its start
    for the nearest point.  Any one frame, metres.
    """
    point = np.asarray(point, dtype=np.float64)
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
    pieces = np.asarray(ends, dtype=np.float64).reshape(-1, 2) - starts
    squared = (pieces * pieces).sum(axis=1)
    along = np.divide(((point - starts) * pieces).sum(axis=1), squared,
                      out=np.zeros(len(pieces)), where=squared > 0)
    feet = starts + np.clip(along, 0.0, 1.0)[:, None] * pieces
    return feet, np.hypot(*(feet - point).T)


def distances_to_segments(points, starts, ends):
    """
    Return each point's distance to the nearest of the segments: (P,) for points (P, 2).

    The segments run from ``starts`` to ``ends`` (K >= 1, 2); ``feet_on_segments`` for many
    points at once, with the same arithmetic, so the distances are the same to the bit.  It
    takes P x K x 2 floats: callers with many of both take the points a few at a time.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 1, 2)
    starts = np.asarray(starts, dtype=np.float64).reshape(1, -1, 2)
    pieces = np.asarray(ends, dtype=np.float64).reshape(1, -1, 2) - starts
    squared = (pieces * pieces).sum(axis=2)
    along = np.divide(((points - starts) * pieces).sum(axis=2), squared,
                      out=np.zeros((len(points), pieces.shape[1])), where=squared > 0)
    feet = starts + np.clip(along, 0.0, 1.0)[:, :, None] * pieces
    offsets = feet - points
    return np.hypot(offsets[..., 0], offsets[..., 1]).min(axis=1)


def map_point_to_grid(x, y, origin):
    """Return the grid metres (x, y) of one map-frame point: ``map_to_grid`` of one."""
    origin_x, origin_y, yaw = origin
    dx, dy = x - origin_x, y - origin_y
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    return cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy


def map_to_grid(points, origin):
    """Return float array (N, 2): grid metres of map-frame points, for an origin (x, y, yaw)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    origin_x, origin_y, yaw = origin
    dx, dy = points[:, 0] - origin_x, points[:, 1] - origin_y
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    return np.column_stack([cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy])


def grid_to_map(points, origin):
    """Return float array (N, 2): map-frame metres of grid-metre points (map_to_grid inverted)."""
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    origin_x, origin_y, yaw = origin
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    return np.column_stack([origin_x + cos_yaw * points[:, 0] - sin_yaw * points[:, 1],
                            origin_y + sin_yaw * points[:, 0] + cos_yaw * points[:, 1]])


def points_to_cells(points, lake_map):
    """Return int array (N, 2): the (x, y) cell containing each map-frame point (metres)."""
    local = map_to_grid(points, lake_map.origin)
    return np.floor(local / lake_map.resolution).astype(np.int64)


def on_water(points, lake_map):
    """
    Tell which map-frame points (N x 2 metres) lie in a water cell of ``lake_map``: bool (N,).

    A point off the map is not on water.
    """
    cells = points_to_cells(points, lake_map)
    height, width = lake_map.occupancy.shape
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < width) & (cells[:, 1] >= 0) & \
        (cells[:, 1] < height)
    water = np.zeros(len(cells), dtype=bool)
    water[inside] = lake_map.water[cells[inside, 1], cells[inside, 0]]
    return water


def centres_on_water(grid_map, lake_map):
    """Return bool [y, x] over ``grid_map``'s cells: whose centre is ``lake_map``'s water."""
    if grid_map.occupancy.shape == lake_map.occupancy.shape and \
            grid_map.resolution == lake_map.resolution and \
            tuple(grid_map.origin) == tuple(lake_map.origin):
        # One grid: each centre is in its own cell.  No arrays of every centre (hundreds of
        # megabytes on the largest lakes).
        return lake_map.water.copy()
    height, width = grid_map.occupancy.shape
    ys, xs = np.indices((height, width))
    centres = cell_centres(np.column_stack([xs.ravel(), ys.ravel()]), grid_map)
    return on_water(centres, lake_map).reshape(height, width)


def travel_headings(points):
    """
    Return the yaw (radians) of travel at each point of a polyline, shape (N,).

    A point's heading is that of the segment leaving it; the last point keeps the heading of the
    segment that reached it.  Zero-length segments take the heading of the next real one.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    headings = np.zeros(len(points))
    if len(points) < 2:
        return headings
    steps = np.diff(points, axis=0)
    moving = np.hypot(steps[:, 0], steps[:, 1]) > 0
    segment_yaw = np.arctan2(steps[:, 1], steps[:, 0])
    if moving.any():
        # Carry each real heading back over the zero-length segments before it.
        index = np.where(moving, np.arange(len(steps)), len(steps))
        next_moving = np.minimum.accumulate(index[::-1])[::-1]
        last_moving = np.flatnonzero(moving)[-1]
        next_moving = np.where(next_moving == len(steps), last_moving, next_moving)
        segment_yaw = segment_yaw[next_moving]
    headings[:-1] = segment_yaw
    headings[-1] = segment_yaw[-1]
    return headings


def without_repeated_poses(poses):
    """
    Return the poses (K x 3: x, y, yaw) of ``poses`` without those that repeat the one before.

    A pose at the point of the one before with its heading (within 1e-9 m and rad) adds a piece
    of no length and no turn: no pivot, which turns, and no straight run, which moves.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    steps = np.diff(poses, axis=0)
    repeats = (np.abs(steps[:, :2]) <= 1e-9).all(axis=1) & \
        (np.abs(wrap_angle(steps[:, 2])) <= 1e-9)
    return poses[np.concatenate([[True], ~repeats])]


def wrap_angle(angle):
    """Return ``angle`` (radians, a number or an array) wrapped into [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def line_cells(start, end):
    """
    Return the cells (x, y) a straight step sequence passes from ``start`` to ``end``.

    Both ends included.  For the horizontal, vertical and diagonal segments of an 8-connected
    route this is exactly the cells of the route; other directions are rounded per step.
    """
    (x0, y0), (x1, y1) = start, end
    count = max(abs(x1 - x0), abs(y1 - y0))
    if count == 0:
        return np.array([[x0, y0]], dtype=np.int64)
    fractions = np.arange(count + 1) / count
    xs = np.rint(x0 + fractions * (x1 - x0)).astype(np.int64)
    ys = np.rint(y0 + fractions * (y1 - y0)).astype(np.int64)
    return np.column_stack([xs, ys])

"""The one place that converts between core types and ROS 2 messages."""

import array
import importlib
import math

from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import cell_centres, travel_headings
from lake_coverage.maps import LakeMap
from lake_coverage.route import merge_consecutive_duplicates, waypoints_of
from nav_msgs.msg import GridCells, OccupancyGrid, Odometry, Path
import numpy as np
from sensor_msgs.msg import NavSatFix, NavSatStatus


def message_type_name(message_class):
    """Return the ROS 2 type name of a generated message class: ``nav_msgs/msg/Path``."""
    return f'{message_class.__module__.split(".")[0]}/msg/{message_class.__name__}'


def message_class(type_name):
    """
    Return the rclpy class of a ROS 2 message type name such as ``nav_msgs/msg/Path``.

    :raises ValueError: when the name is not ``package/msg/Type`` or the type is not installed.
    """
    package, kind, name = (type_name.split('/') + ['', '', ''])[:3]
    if kind != 'msg' or not package or not name or type_name.count('/') != 2:
        raise ValueError(f'{type_name!r} is not a message type name (package/msg/Type)')
    try:
        return getattr(importlib.import_module(f'{package}.msg'), name)
    except (ImportError, AttributeError):
        raise ValueError(f'message type {type_name} is not installed') from None


def yaw_to_quaternion(yaw):
    """Return the Quaternion of a rotation by ``yaw`` radians about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def quaternion_to_yaw(quaternion):
    """Return the rotation about z (radians) of a Quaternion."""
    q = quaternion
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def lake_map_to_occupancy_grid(lake_map, frame_id, stamp):
    """Return the nav_msgs/OccupancyGrid of a LakeMap (row-major, row 0 at the bottom)."""
    message = OccupancyGrid()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.info.map_load_time = stamp
    message.info.resolution = float(lake_map.resolution)
    message.info.width = lake_map.width
    message.info.height = lake_map.height
    message.info.origin = Pose()
    message.info.origin.position.x, message.info.origin.position.y, yaw = lake_map.origin
    message.info.origin.orientation = yaw_to_quaternion(yaw)
    message.data = array.array('b', lake_map.occupancy.astype(np.int8).tobytes())
    return message


def occupancy_grid_to_lake_map(message):
    """
    Return the LakeMap of a nav_msgs/OccupancyGrid.

    :raises PlanningInputError: naming what is wrong: a zero size, a data length that is not
        width * height, values outside -1..100, or a resolution that is not a positive number.
    """
    info = message.info
    width, height = int(info.width), int(info.height)
    if width == 0 or height == 0:
        raise PlanningInputError(f'map has zero size ({width} x {height} cells)')
    if len(message.data) != width * height:
        raise PlanningInputError(
            f'map data has {len(message.data)} values, but width * height is '
            f'{width} * {height} = {width * height}')
    resolution = float(info.resolution)
    if not (math.isfinite(resolution) and resolution > 0):
        raise PlanningInputError(f'map resolution must be a positive number, got {resolution}')
    # The message's data is an array.array('b'); read it without a copy.
    data = np.frombuffer(message.data, dtype=np.int8)
    bad = (data < -1) | (data > 100)
    if bad.any():
        index = int(np.flatnonzero(bad)[0])
        raise PlanningInputError(
            f'map has {int(bad.sum())} values outside -1..100, the first {int(data[index])} at '
            f'cell ({index % width}, {index // width})')
    position = info.origin.position
    origin = (position.x, position.y, quaternion_to_yaw(info.origin.orientation))
    if not all(math.isfinite(v) for v in origin):
        raise PlanningInputError(f'map origin must be finite, got {origin}')
    return LakeMap(data.reshape(height, width).copy(), resolution, origin)


#: How the planner publishes a route: its waypoints, every cell, or the sailed path's poses.
PATH_MODES = ('waypoints', 'cells', 'sailed')


def route_to_path(cells, lake_map, frame_id, stamp, path_mode='cells'):
    """
    Return the nav_msgs/Path of a route, poses at cell centres facing the direction of travel.

    :param path_mode: 'cells' for one pose per route point (consecutive duplicates merged),
        'waypoints' for the first and last points and the points where the heading changes;
        straight 8-connected lines between waypoints give back every cell of the route.
    """
    if path_mode not in PATH_MODES[:2]:
        raise ValueError(f'path_mode must be waypoints or cells, got {path_mode!r}')
    route = merge_consecutive_duplicates(cells) if path_mode == 'cells' else waypoints_of(cells)
    points = cell_centres(route, lake_map)
    headings = travel_headings(points)
    message = Path()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.poses = [pose_stamped(x, y, yaw, frame_id, stamp)
                     for (x, y), yaw in zip(points.tolist(), headings.tolist())]
    return message


def poses_to_path(poses, frame_id, stamp):
    """Return the nav_msgs/Path of (x, y, yaw) poses (metres, radians), in order."""
    message = Path()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.poses = [pose_stamped(x, y, yaw, frame_id, stamp) for x, y, yaw in poses.tolist()]
    return message


def path_to_poses(message):
    """Return float array (N, 3) of the map-frame x, y (metres) and yaw (radians) of a Path."""
    return np.array([[pose.pose.position.x, pose.pose.position.y,
                      quaternion_to_yaw(pose.pose.orientation)] for pose in message.poses],
                    dtype=np.float64).reshape(-1, 3)


def odometry(x, y, yaw, velocity, yaw_rate, frame_id, stamp, child_frame_id='base_link'):
    """
    Return a nav_msgs/Odometry at (x, y, yaw), moving at ``velocity`` over the ground.

    :param velocity: (vx, vy) in the map frame, m/s; the twist holds it in the boat's frame,
        as REP 105 has it.
    :param yaw_rate: rad/s.
    """
    message = Odometry()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.child_frame_id = child_frame_id
    message.pose.pose = pose_stamped(x, y, yaw, frame_id, stamp).pose
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    message.twist.twist.linear.x = float(cos_yaw * velocity[0] + sin_yaw * velocity[1])
    message.twist.twist.linear.y = float(-sin_yaw * velocity[0] + cos_yaw * velocity[1])
    message.twist.twist.angular.z = float(yaw_rate)
    return message


def path_to_points(message):
    """Return float array (N, 2) of the map-frame positions of a nav_msgs/Path, metres."""
    return np.array([[pose.pose.position.x, pose.pose.position.y] for pose in message.poses],
                    dtype=np.float64).reshape(-1, 2)


def pose_stamped(x, y, yaw, frame_id, stamp):
    """Return a geometry_msgs/PoseStamped at (x, y) metres facing ``yaw`` radians."""
    message = PoseStamped()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.pose.position.x = float(x)
    message.pose.position.y = float(y)
    message.pose.orientation = yaw_to_quaternion(yaw)
    return message


def visited_grid_cells(cells, lake_map, frame_id, stamp):
    """Return nav_msgs/GridCells holding the centres of the given (x, y) cells."""
    message = GridCells()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.cell_width = float(lake_map.resolution)
    message.cell_height = float(lake_map.resolution)
    message.cells = [Point(x=x, y=y, z=0.0) for x, y in cell_centres(cells, lake_map).tolist()]
    return message


def visit_count_grid(visit_counts, lake_map, frame_id, stamp):
    """Return an OccupancyGrid of visit counts: -1 off the water, else the count capped at 100."""
    values = np.where(lake_map.water, np.minimum(visit_counts, 100), -1).astype(np.int8)
    counts_map = LakeMap(values, lake_map.resolution, lake_map.origin)
    return lake_map_to_occupancy_grid(counts_map, frame_id, stamp)


def navsat_fix(latitude, longitude, frame_id, stamp, fixed=True):
    """
    Return a sensor_msgs/NavSatFix at (latitude, longitude), degrees, at altitude 0.

    ``fixed=False`` makes a NO_FIX message (its position is then meaningless, NaN by custom).
    """
    message = NavSatFix()
    message.header.frame_id = frame_id
    message.header.stamp = stamp
    message.status.status = NavSatStatus.STATUS_FIX if fixed else NavSatStatus.STATUS_NO_FIX
    message.status.service = NavSatStatus.SERVICE_GPS
    message.latitude, message.longitude, message.altitude = float(latitude), float(longitude), 0.0
    message.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
    return message

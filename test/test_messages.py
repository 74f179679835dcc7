"""Conversions between core types and ROS 2 messages (no ROS graph needed)."""

import math

from builtin_interfaces.msg import Time
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import cell_centres
from lake_coverage.maps import LakeMap
from lake_coverage.messages import (
    lake_map_to_occupancy_grid, occupancy_grid_to_lake_map, path_to_points, quaternion_to_yaw,
    route_to_path, visit_count_grid)
from lake_coverage.planning import plan_coverage
import numpy as np
import pytest

STAMP = Time(sec=12, nanosec=34)


def test_occupancy_grid_round_trip():
    lake_map = LakeMap(np.array([[0, 100, -1], [0, 0, 42]], dtype=np.int8), 0.25,
                       (3.0, -1.0, 0.5))
    message = lake_map_to_occupancy_grid(lake_map, 'lake', STAMP)
    assert (message.info.width, message.info.height) == (3, 2)
    assert list(message.data) == [0, 100, -1, 0, 0, 42]
    assert message.header.frame_id == 'lake'
    back = occupancy_grid_to_lake_map(message)
    assert back.occupancy.tolist() == lake_map.occupancy.tolist()
    assert back.origin == pytest.approx(lake_map.origin)
    assert back.resolution == 0.25


def good_message():
    return lake_map_to_occupancy_grid(LakeMap(np.zeros((2, 2), dtype=np.int8), 1.0), 'map',
                                      STAMP)


@pytest.mark.parametrize('change, message', [
    (lambda m: setattr(m, 'data', [0, 0, 0]), 'map data has 3 values, but width * height is '
                                              '2 * 2 = 4'),
    (lambda m: setattr(m.info, 'width', 0), 'map has zero size (0 x 2 cells)'),
    (lambda m: setattr(m, 'data', [0, 0, 0, -7]), 'values outside -1..100, the first -7 at '
                                                  'cell (1, 1)'),
    (lambda m: setattr(m.info, 'resolution', math.nan), 'resolution must be a positive number'),
    (lambda m: setattr(m.info, 'resolution', 0.0), 'resolution must be a positive number'),
])
def test_bad_grids_are_refused_with_the_reason(change, message):
    grid = good_message()
    change(grid)
    with pytest.raises(PlanningInputError) as raised:
        occupancy_grid_to_lake_map(grid)
    assert message in str(raised.value)


def test_path_has_one_pose_per_route_point_at_cell_centres(paper_lake):
    route = plan_coverage(paper_lake, 'zigzag_turn')
    path = route_to_path(route.cells, paper_lake, 'map', STAMP)
    assert len(path.poses) == len(route.cells)
    assert np.allclose(path_to_points(path), cell_centres(route.cells, paper_lake))
    first, second = route.cells[0], route.cells[1]
    expected = math.atan2(second[1] - first[1], second[0] - first[0])
    assert quaternion_to_yaw(path.poses[0].pose.orientation) == pytest.approx(expected)
    assert path.header.frame_id == 'map' and path.poses[0].header.stamp == STAMP


def test_visit_count_grid_caps_at_100_and_marks_land():
    lake_map = LakeMap(np.array([[0, 100, 0]], dtype=np.int8), 1.0)
    counts = np.array([[3, 0, 250]])
    assert list(visit_count_grid(counts, lake_map, 'map', STAMP).data) == [3, -1, 100]

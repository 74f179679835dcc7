"""Route metrics: the paper's published figures and exact values on hand-made routes."""

import math

from conftest import published_route
from lake_coverage.route import (
    cells_between_waypoints, heading_changes, measure_route, merge_consecutive_duplicates,
    route_problems, waypoints_of)
import numpy as np
import pytest


def test_published_optimised_route_repeats_21_2_percent(paper_lake, paper_data):
    cells = published_route(paper_data, 'published_after_optimization')
    metrics = measure_route(cells, paper_lake.water, paper_lake.resolution)
    assert (metrics.revisits, metrics.distinct_cells) == (7, 33)
    assert metrics.repetition_rate == pytest.approx(7 / 33)
    assert round(metrics.repetition_rate * 100, 1) == 21.2
    assert metrics.coverage == 1.0


def test_published_route_before_optimisation_repeats_63_6_percent(paper_lake, paper_data):
    cells = published_route(paper_data, 'published_before_optimization')
    assert len(cells) == 68
    metrics = measure_route(cells, paper_lake.water, paper_lake.resolution)
    assert metrics.route_points == 54
    assert (metrics.revisits, metrics.distinct_cells) == (21, 33)
    assert round(metrics.repetition_rate * 100, 1) == 63.6
    assert metrics.path_length_m == 53.0


def test_published_optimised_route_slips_between_obstacles_once(paper_lake, paper_data):
    cells = published_route(paper_data, 'published_after_optimization')
    problems = route_problems(cells, paper_lake.water, 8)
    # Paper cells (2, 2) -> (3, 3) are grid cells (2, 2) -> (3, 1).
    assert problems == ['step (2, 2) -> (3, 1) slips between two obstacles']


def test_metrics_of_a_u_turn_route():
    water = np.ones((2, 3), dtype=bool)
    cells = [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1)]
    metrics = measure_route(cells, water, resolution=0.5, planning_time_s=0.25)
    assert metrics.path_length_m == 2.5
    assert metrics.turns == 2
    assert metrics.turning_angle_deg == pytest.approx(180.0)
    assert metrics.repetition_rate == 0.0
    assert metrics.coverage == 1.0
    assert metrics.planning_time_s == 0.25


def test_diagonal_steps_count_sqrt2_and_45_degree_turns():
    water = np.ones((3, 3), dtype=bool)
    metrics = measure_route([(0, 0), (1, 1), (2, 1)], water, resolution=2.0)
    assert metrics.path_length_m == pytest.approx(2.0 * (math.sqrt(2) + 1))
    assert metrics.turns == 1
    assert metrics.turning_angle_deg == pytest.approx(45.0)


def test_reversal_is_a_180_degree_turn():
    assert heading_changes([(0, 0), (1, 0), (0, 0)]).tolist() == [180.0]


def test_revisits_and_partial_coverage():
    water = np.ones((1, 4), dtype=bool)
    metrics = measure_route([(0, 0), (1, 0), (1, 0), (0, 0), (1, 0)], water, 1.0)
    assert metrics.route_points == 4
    assert metrics.revisits == 2
    assert metrics.repetition_rate == 1.0
    assert metrics.coverage == 0.5


def test_unreachable_water_is_counted_from_the_start():
    water = np.array([[True, True, False, True]])
    metrics = measure_route([(0, 0), (1, 0)], water, 1.0)
    assert metrics.reachable_water_cells == 2
    assert metrics.unreachable_water_cells == 1


def test_merge_keeps_order_and_drops_only_consecutive_repeats():
    merged = merge_consecutive_duplicates([(0, 0), (0, 0), (1, 0), (0, 0), (0, 0)])
    assert merged.tolist() == [[0, 0], [1, 0], [0, 0]]


def test_route_problems_name_each_fault():
    water = np.array([[True, True, False], [True, False, True]])
    assert route_problems([(0, 0), (1, 0)], water, 4) == []
    assert route_problems([(0, 0), (2, 0)], water, 4) == [
        'cell (2, 0) is not water', 'step (0, 0) -> (2, 0) is not a move to a neighbour']
    assert route_problems([(0, 1), (1, 0)], water, 4) == [
        'step (0, 1) -> (1, 0) is not a move to a neighbour']
    assert route_problems([(1, 0), (2, 1)], water, 8) == [
        'step (1, 0) -> (2, 1) slips between two obstacles']


def test_waypoints_keep_the_turns_and_give_back_the_route():
    cells = [(0, 0), (1, 0), (2, 0), (3, 1), (4, 2), (4, 2), (4, 3), (3, 3), (2, 3)]
    waypoints = waypoints_of(cells)
    assert waypoints.tolist() == [[0, 0], [2, 0], [4, 2], [4, 3], [2, 3]]
    assert cells_between_waypoints(waypoints).tolist() == \
        merge_consecutive_duplicates(cells).tolist()


def test_waypoints_of_short_routes():
    assert waypoints_of([(3, 3)]).tolist() == [[3, 3]]
    assert waypoints_of([(3, 3), (4, 4)]).tolist() == [[3, 3], [4, 4]]
    assert cells_between_waypoints([(1, 1)]).tolist() == [[1, 1]]

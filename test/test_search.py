"""A* and nearest-goal search on small grids with exact expected paths."""

import math

from lake_coverage.search import astar, heuristic, nearest_path, step_is_allowed, steps_for
import numpy as np
import pytest


def grid(rows):
    """Build a water grid from strings, first string the top row; '.' water, '#' land."""
    return np.array([[ch == '.' for ch in row] for row in reversed(rows)])


def path_length(path):
    return sum(math.hypot(x1 - x0, y1 - y0) for (x0, y0), (x1, y1) in zip(path, path[1:]))


def test_four_connected_detour_around_a_wall():
    water = grid(['...',
                  '.#.',
                  '...'])
    path = astar(water, (0, 1), (2, 1), 4)
    assert path[0] == (0, 1) and path[-1] == (2, 1)
    assert len(path) == 5
    assert all(abs(x1 - x0) + abs(y1 - y0) == 1 for (x0, y0), (x1, y1) in zip(path, path[1:]))


def test_eight_connected_cuts_the_corner_of_one_obstacle():
    water = grid(['...',
                  '.#.',
                  '...'])
    path = astar(water, (0, 1), (2, 1), 8)
    assert len(path) == 3
    assert path_length(path) == pytest.approx(2 * math.sqrt(2))


def test_diagonal_never_slips_between_corner_touching_obstacles():
    water = grid(['.#',
                  '#.'])
    assert not step_is_allowed(water, 0, 1, 1, -1)
    assert astar(water, (0, 1), (1, 0), 8) is None


def test_unreachable_goal_gives_none():
    water = grid(['.#.'])
    assert astar(water, (0, 0), (2, 0), 4) is None


def test_astar_finds_the_optimal_length_on_an_open_grid():
    water = np.ones((6, 9), dtype=bool)
    path = astar(water, (0, 0), (8, 3), 8)
    assert path_length(path) == pytest.approx(5 + 3 * math.sqrt(2))
    assert len(astar(water, (0, 0), (8, 3), 4)) == 12


def test_heuristics_are_manhattan_and_octile():
    assert heuristic(4, 0, 0, 3, 4) == 7
    assert heuristic(8, 0, 0, 3, 4) == pytest.approx(4 + 3 * (math.sqrt(2) - 1))


def test_nearest_path_stops_at_the_closest_goal():
    water = grid(['.....'])
    path = nearest_path(water, (2, 0), lambda x, y: x in (0, 4) and x != 2, 4)
    assert path == [(2, 0), (1, 0), (0, 0)] or path == [(2, 0), (3, 0), (4, 0)]
    assert len(path) == 3


def test_bad_connectivity_is_refused():
    with pytest.raises(ValueError, match='connectivity must be 4 or 8'):
        steps_for(6)

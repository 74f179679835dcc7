"""A* and nearest-goal search on small grids with exact expected paths."""

import math

from lake_coverage.search import (
    _exit_length, astar, heuristic, shortest_path, step_is_allowed, steps_for, WaterGraph)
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


def test_bad_connectivity_is_refused():
    with pytest.raises(ValueError, match='connectivity must be 4 or 8'):
        steps_for(6)


def test_water_graph_finds_the_nearest_goal_by_path_not_by_distance():
    water = grid(['.....',
                  '.###.',
                  '.#.#.',
                  '.....'])
    graph = WaterGraph(water, 4)
    goals = np.zeros_like(water)
    goals[1, 2] = True          # just below the start, but behind the wall: 7 steps round
    goals[3, 4] = True          # the far corner: 4 steps straight along the top
    path = graph.nearest_path((0, 3), goals)
    assert path == [(0, 3), (1, 3), (2, 3), (3, 3), (4, 3)]


def test_water_graph_paths_are_valid_and_as_short_as_astar():
    generator = np.random.default_rng(5)
    water = generator.random((30, 40)) > 0.3
    for connectivity in (4, 8):
        graph = WaterGraph(water, connectivity)
        ys, xs = np.nonzero(water)
        start = (int(xs[0]), int(ys[0]))
        goals = np.zeros_like(water)
        goals[int(ys[-1]), int(xs[-1])] = True
        path = graph.nearest_path(start, goals)
        reference = astar(water, start, (int(xs[-1]), int(ys[-1])), connectivity)
        if reference is None:
            assert path is None
            continue
        assert path[0] == start and path[-1] == reference[-1]
        assert path_length(path) == pytest.approx(path_length(reference))
        for (x0, y0), (x1, y1) in zip(path, path[1:]):
            assert step_is_allowed(water, x0, y0, x1 - x0, y1 - y0)


def test_water_graph_says_none_when_no_goal_is_reachable():
    water = grid(['..#..'])
    goals = np.zeros_like(water)
    goals[0, 4] = True
    assert WaterGraph(water, 8).nearest_path((0, 0), goals) is None


def test_shortest_path_is_as_short_as_astar_and_valid_on_random_grids():
    generator = np.random.default_rng(11)
    for trial in range(20):
        water = generator.random((40, 60)) > 0.35
        ys, xs = np.nonzero(water)
        first, last = generator.integers(len(xs), size=2)
        start, goal = (int(xs[first]), int(ys[first])), (int(xs[last]), int(ys[last]))
        for connectivity in (4, 8):
            path = shortest_path(water, start, goal, connectivity)
            reference = astar(water, start, goal, connectivity)
            if reference is None:
                assert path is None
                continue
            assert path[0] == start and path[-1] == goal
            assert path_length(path) == pytest.approx(path_length(reference))
            for (x0, y0), (x1, y1) in zip(path, path[1:]):
                assert max(abs(x1 - x0), abs(y1 - y0)) == 1
                assert step_is_allowed(water, x0, y0, x1 - x0, y1 - y0)


def test_shortest_path_is_as_short_as_astar_across_large_grids_of_few_obstacles():
    # Long paths past few obstacles: accepted in windows smaller than the lake, by the bound on
    # the way out of the window, and still as short as A* over the whole grid.
    generator = np.random.default_rng(5)
    for trial in range(12):
        water = np.ones((150, 200), dtype=bool)
        for x, y, size in generator.integers(0, [200, 150, 30], size=(8, 3)):
            water[y:y + size, x:x + 3] = False
        ys, xs = np.nonzero(water)
        first, last = generator.integers(len(xs), size=2)
        start, goal = (int(xs[first]), int(ys[first])), (int(xs[last]), int(ys[last]))
        windows = []
        path = shortest_path(water, start, goal, 8, check=lambda: windows.append(1))
        reference = astar(water, start, goal, 8)
        assert path_length(path) == pytest.approx(path_length(reference))
        assert path[0] == start and path[-1] == goal and len(windows) >= 1


def test_a_straight_way_across_open_water_is_proved_shortest_in_the_first_window():
    water = np.ones((60, 200), dtype=bool)
    windows = []
    path = shortest_path(water, (50, 30), (150, 30), 8, check=lambda: windows.append(1))
    # The first window reaches 16 cells round the two: leaving it takes at least
    # hypot(100, 33) = 105.3 cells, more than the 100 of the straight way.
    assert path_length(path) == 100.0 and len(windows) == 1


def test_the_way_out_of_a_window_is_bounded_by_the_goal_mirrored_in_its_open_sides():
    # Window x in [3, 11), y in [2, 9) of a 20 x 20 grid; start (5, 5), goal (8, 5).  Mirrored
    # in x = 2.5 and x = 10.5 the goal is 8 away; in y = 1.5 and y = 8.5, sqrt(3^2 + 7^2).
    assert _exit_length((5, 5), (8, 5), (3, 11, 2, 9), (20, 20)) == math.hypot(3, 7)
    # The grid's own edges are no way out: with y from 0 to its height 9, only the x sides.
    assert _exit_length((5, 5), (8, 5), (3, 11, 0, 9), (20, 9)) == 8.0
    assert _exit_length((5, 5), (8, 5), (0, 20, 0, 20), (20, 20)) == math.inf


def test_shortest_path_widens_its_window_for_a_long_way_round():
    # A wall 100 cells long between two cells 2 apart: the path must leave any small window.
    water = np.ones((120, 5), dtype=bool)
    water[0:110, 2] = False
    path = shortest_path(water, (1, 0), (3, 0), 4)
    assert path is not None
    assert len(path) - 1 == 2 * 110 + 2
    diagonal = shortest_path(water, (1, 0), (3, 0), 8)
    assert path_length(diagonal) == pytest.approx(path_length(astar(water, (1, 0), (3, 0), 8)))


def test_shortest_path_says_none_when_the_goal_is_cut_off():
    water = grid(['..#..'])
    assert shortest_path(water, (0, 0), (4, 0), 8) is None


def test_a_path_from_a_cell_to_itself_is_the_cell():
    water = grid(['.#'])
    assert shortest_path(water, (0, 0), (0, 0), 8) == [(0, 0)]
    assert shortest_path(water, (1, 0), (1, 0), 8) is None
    assert shortest_path(water, np.array([0, 0]), np.array([0, 0]), 8) == [(0, 0)]


@pytest.mark.parametrize('connectivity', [4, 8])
def test_the_water_graph_has_the_moves_allowed_moves_yields_in_order(connectivity):
    # Built row by row in place, the matrix must equal one converted from the moves'
    # coordinates, entry for entry and in the same order (the order breaks Dijkstra's ties).
    from lake_coverage.search import allowed_moves
    from scipy.sparse import csr_matrix
    rng = np.random.default_rng(7)
    for height, width in [(1, 1), (1, 9), (7, 1), (13, 17), (31, 8)]:
        water = rng.random((height, width)) < 0.7
        sources, targets, costs = [], [], []
        for dx, dy, (ys, xs), _there, allowed in allowed_moves(water, connectivity):
            rows, columns = np.nonzero(allowed)
            source = (rows + ys.start) * width + columns + xs.start
            sources.append(source)
            targets.append(source + dy * width + dx)
            costs.append(np.full(len(source), math.sqrt(2) if dx and dy else 1.0))
        expected = csr_matrix((np.concatenate(costs), (np.concatenate(sources),
                                                       np.concatenate(targets))),
                              shape=(height * width, height * width))
        matrix = WaterGraph(water, connectivity).matrix
        assert matrix.indptr.tolist() == expected.indptr.tolist()
        assert matrix.indices.tolist() == expected.indices.tolist()
        assert matrix.data.tolist() == expected.data.tolist()


def test_a_path_within_a_limit_is_found_only_if_it_is_no_longer():
    water = grid(['.....',
                  '.###.',
                  '.....'])
    graph = WaterGraph(water, 4)
    # From the left end of the bottom row to the right end of the top row: 6 steps.
    assert graph.path_within((0, 0), (4, 2), 5.5) is None
    path = graph.path_within((0, 0), (4, 2), 6.0)
    assert len(path) == 7 and path[0] == (0, 0) and path[-1] == (4, 2)
    assert all(abs(x1 - x0) + abs(y1 - y0) == 1 and water[y1, x1]
               for (x0, y0), (x1, y1) in zip(path, path[1:]))

"""The forced-revisit lower bound, on small maps with exact expected values."""

from lake_coverage.bounds import forced_revisits, move_degrees, pendant_cells
from lake_coverage.maps import LakeMap
from lake_coverage.planners import PLANNERS
from lake_coverage.planning import plan_coverage
import numpy as np
import pytest


def grid(rows):
    """Build a water grid from strings, first string the top row; '.' water, '#' land."""
    return np.array([[ch == '.' for ch in row] for row in reversed(rows)])


# A 3 x 3 pond with three straight dead-end channels one cell wide.  The channel cell next to
# the pond also touches two pond cells diagonally, so 4, 2 and 1 cells hang off it.
POND_WITH_CHANNELS = grid(['####.##',
                           '####.##',
                           '####.##',
                           '####.##',
                           '####.##',
                           '###...#',
                           '......#',
                           '###...#',
                           '####.##',
                           '####.##',
                           '#######'])


def test_move_degrees_count_allowed_moves_only():
    water = grid(['..#',
                  '.#.'])
    degrees = move_degrees(water, 8)
    # (2, 0) touches (1, 1) only at a corner between two land cells: no move.
    assert degrees.tolist() == [[2, 0, 0], [2, 2, 0]]
    assert move_degrees(water, 4).tolist() == [[1, 0, 0], [2, 1, 0]]


def test_pendant_cells_are_the_dead_end_channels():
    pruned = pendant_cells(POND_WITH_CHANNELS, 8)
    ys, xs = np.nonzero(pruned)
    assert sorted(zip(xs.tolist(), ys.tolist())) == sorted(
        [(4, y) for y in range(7, 11)] + [(0, 4), (1, 4)] + [(4, 1)])


def test_forced_revisits_are_all_but_the_two_largest_dead_ends():
    # 4 + 2 + 1 cells hang off the pond; the route may start in one and end in another.
    assert forced_revisits(POND_WITH_CHANNELS, 8) == 1


def test_a_staircase_channel_costs_nothing_it_can_be_left_by_its_other_side():
    water = grid(['##..',
                  '#..#',
                  '..##'])
    assert forced_revisits(water, 8) == 0


def test_water_that_is_itself_a_tree_has_bound_zero():
    assert forced_revisits(grid(['.....']), 8) == 0
    assert forced_revisits(grid(['.']), 4) == 0


@pytest.mark.parametrize('planner', sorted(PLANNERS))
def test_no_planner_beats_the_bound(planner):
    occupancy = np.where(POND_WITH_CHANNELS, 0, 100).astype(np.int8)
    route = plan_coverage(LakeMap(occupancy, 1.0), planner, (3, 3), 8)
    assert route.metrics.coverage == 1.0
    assert route.metrics.revisits >= forced_revisits(POND_WITH_CHANNELS, 8)

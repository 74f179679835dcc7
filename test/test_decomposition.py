"""Boustrophedon cells of small grids, with exact expected segments, links and cells."""

from lake_coverage.decomposition import (
    cell_neighbours, decompose, row_segments, segment_links, split_at)
import numpy as np


def grid(rows):
    """Build a water grid from strings, first string the top row; '.' water, '#' land."""
    return np.array([[ch == '.' for ch in row] for row in reversed(rows)])


def test_row_segments_are_the_runs_of_water_along_each_row():
    water = grid(['..#..',
                  '#....'])
    rows, first, last = row_segments(water)
    assert rows.tolist() == [0, 1, 1]
    assert first.tolist() == [1, 0, 3]
    assert last.tolist() == [4, 1, 4]


def test_segments_that_only_touch_at_a_corner_are_not_linked():
    water = grid(['..#',
                  '##.'])
    rows, first, last = row_segments(water)
    lower, upper = segment_links(rows, first, last, water.shape[1])
    assert lower.tolist() == [] and upper.tolist() == []


def test_overlapping_segments_are_linked_one_pair_each():
    water = grid(['.#.',
                  '...'])
    rows, first, last = row_segments(water)
    lower, upper = segment_links(rows, first, last, water.shape[1])
    assert list(zip(lower.tolist(), upper.tolist())) == [(0, 1), (0, 2)]


def test_an_island_makes_four_cells_below_beside_and_above_it():
    water = grid(['.....',
                  '.#...',
                  '.##..',
                  '.....'])
    decomposition = decompose(water)
    assert len(decomposition.cells) == 4
    sizes = sorted(len(members) for members in decomposition.cells)
    # Below: one lane; left and right of the island: two lanes each; above: one lane.
    assert sizes == [1, 1, 2, 2]
    neighbours = cell_neighbours(decomposition)
    below = decomposition.cell_at(0, 0)
    above = decomposition.cell_at(0, 3)
    left, right = decomposition.cell_at(0, 1), decomposition.cell_at(4, 1)
    assert neighbours[below] == {left, right}
    assert neighbours[above] == {left, right}


def test_an_open_rectangle_is_one_cell_of_one_lane_per_row():
    decomposition = decompose(np.ones((4, 6), dtype=bool))
    assert decomposition.cells == [[0, 1, 2, 3]]


def test_split_at_makes_the_start_lane_an_end_of_the_larger_part():
    decomposition = decompose(np.ones((5, 3), dtype=bool))
    split = split_at(decomposition, 0, 1)
    assert sorted(split.cells) == [[0], [1, 2, 3, 4]]
    assert split.cell_at(0, 1) == split.cell_at(2, 4)
    assert split.cell_at(0, 0) != split.cell_at(0, 1)
    # A start on an end lane already needs no split.
    assert split_at(decomposition, 0, 4).cells == decomposition.cells

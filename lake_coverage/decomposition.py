"""
Boustrophedon cell decomposition of a water grid.

The water is cut into row segments (maximal runs along a lane).  Segments in neighbouring rows
that overlap along x are linked; a chain of segments in which each links to exactly one above
and one below is a *cell* (Choset's boustrophedon cell), which one zigzag sweeps.
"""

from dataclasses import dataclass

from lake_coverage.arrays import ragged_ranges
import numpy as np


def row_segments(reachable):
    """
    Return the maximal runs of True along each row of a bool [y, x] grid.

    :returns: int arrays (rows, first, last), one entry per run, sorted by row then by first
        column; ``first`` and ``last`` are both inside the run.
    """
    height, width = reachable.shape
    padded = np.zeros((height, width + 2), dtype=np.int8)
    padded[:, 1:-1] = reachable
    edges = np.diff(padded, axis=1)
    rows, first = np.nonzero(edges == 1)
    _, after_last = np.nonzero(edges == -1)
    return rows.astype(np.int64), first.astype(np.int64), after_last.astype(np.int64) - 1


def segment_links(rows, first, last, width):
    """
    Return the pairs (lower, upper) of segments in consecutive rows that overlap along x.

    Two such segments are joined by straight steps; segments that only touch at a corner are
    not, because a diagonal step between them would slip between two obstacles.
    """
    key = np.int64(width + 1)
    first_key = rows * key + first
    last_key = rows * key + last
    above = (rows + 1) * key
    lowest = np.searchsorted(last_key, above + first, side='left')
    highest = np.searchsorted(first_key, above + last, side='right')
    counts = np.maximum(highest - lowest, 0)
    lower, offsets = ragged_ranges(counts)
    upper = np.repeat(lowest, counts) + offsets
    return lower, upper


@dataclass(frozen=True)
class CellDecomposition:
    """
    The boustrophedon cells of a bool [y, x] grid.

    :ivar rows, first, last: int arrays, one entry per row segment: its row and its first and
        last column (both inside), sorted by row then column.
    :ivar cell_of: int array, the cell of each segment.
    :ivar cells: for each cell, the list of its segment indices from bottom to top.
    :ivar lower, upper: int arrays of linked segment pairs; ``upper`` is one row above.
    """

    rows: np.ndarray
    first: np.ndarray
    last: np.ndarray
    cell_of: np.ndarray
    cells: list
    lower: np.ndarray
    upper: np.ndarray

    def cell_at(self, x, y):
        """Return the cell holding grid cell (x, y), which must be in one of the segments."""
        row_start = np.searchsorted(self.rows, y, side='left')
        row_end = np.searchsorted(self.rows, y, side='right')
        in_row = np.arange(row_start, row_end)
        segment = in_row[(self.first[in_row] <= x) & (self.last[in_row] >= x)][0]
        return int(self.cell_of[segment])


def decompose(reachable):
    """Cut a bool [y, x] grid into its boustrophedon cells (a CellDecomposition)."""
    rows, first, last = row_segments(reachable)
    lower, upper = segment_links(rows, first, last, reachable.shape[1])
    count = len(rows)
    up_degree = np.bincount(lower, minlength=count)
    down_degree = np.bincount(upper, minlength=count)
    continues = (up_degree[lower] == 1) & (down_degree[upper] == 1)
    next_up = np.full(count, -1, dtype=np.int64)
    next_up[lower[continues]] = upper[continues]
    has_below = np.zeros(count, dtype=bool)
    has_below[upper[continues]] = True
    cell_of = np.full(count, -1, dtype=np.int64)
    cells = []
    next_up_list = next_up.tolist()
    for head in np.flatnonzero(~has_below).tolist():
        members = []
        segment = head
        while segment != -1:
            members.append(segment)
            segment = next_up_list[segment]
        cell_of[members] = len(cells)
        cells.append(members)
    return CellDecomposition(rows, first, last, cell_of, cells, lower, upper)


def split_at(decomposition, x, y):
    """
    Return a decomposition whose cell holding (x, y) is split at (x, y)'s lane.

    That lane becomes an end lane of the part holding more lanes, so a route starting at
    (x, y), at an end of its lane, begins at a corner of a cell.
    """
    cell = decomposition.cell_at(x, y)
    members = decomposition.cells[cell]
    rows = [int(decomposition.rows[segment]) for segment in members]
    position = rows.index(y)
    below, above = members[:position], members[position + 1:]
    if not below and not above:
        return decomposition
    # The start's lane goes with the longer side; the other side becomes a cell of its own.
    if len(above) >= len(below):
        kept, other = members[position:], below
    else:
        kept, other = members[:position + 1], above
    if not other:
        return decomposition
    cells = list(decomposition.cells)
    cells[cell] = kept
    cells.append(other)
    cell_of = decomposition.cell_of.copy()
    cell_of[other] = len(cells) - 1
    return CellDecomposition(decomposition.rows, decomposition.first, decomposition.last,
                             cell_of, cells, decomposition.lower, decomposition.upper)


def cell_neighbours(decomposition):
    """Return, for each cell, the set of cells it meets (linked across a row boundary)."""
    neighbours = [set() for _ in decomposition.cells]
    lower_cell = decomposition.cell_of[decomposition.lower].tolist()
    upper_cell = decomposition.cell_of[decomposition.upper].tolist()
    for lower, upper in zip(lower_cell, upper_cell):
        if lower != upper:
            neighbours[lower].add(upper)
            neighbours[upper].add(lower)
    return neighbours

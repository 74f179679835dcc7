"""
Shortest paths on a water grid: A* between two cells, and Dijkstra to the nearest goal.

Cells are (x, y) tuples on a boolean grid indexed ``[y, x]``.  Steps go to the 4 or 8
neighbours; a straight step costs 1 cell and a diagonal one sqrt(2).  A diagonal step is allowed
only when at least one of the two cells it passes between is water, so a route never slips
between two obstacles that touch at a corner.
"""

import heapq
import math

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

SQRT2 = math.sqrt(2.0)

# North, east, south, west, then the diagonals.  The order breaks ties between equally short
# paths, so it is part of the contract: it is the one that reproduces the paper's detours.
ORTHOGONAL_STEPS = ((0, 1), (1, 0), (0, -1), (-1, 0))
DIAGONAL_STEPS = ((1, 1), (1, -1), (-1, -1), (-1, 1))


def steps_for(connectivity):
    """Return the (dx, dy) moves of a 4- or 8-connected grid."""
    if connectivity == 4:
        return ORTHOGONAL_STEPS
    if connectivity == 8:
        return ORTHOGONAL_STEPS + DIAGONAL_STEPS
    raise ValueError(f'connectivity must be 4 or 8, got {connectivity!r}')


def step_is_allowed(water, x, y, dx, dy):
    """Tell whether the boat may move from water cell (x, y) to (x + dx, y + dy)."""
    height, width = water.shape
    nx, ny = x + dx, y + dy
    if not (0 <= nx < width and 0 <= ny < height) or not water[ny, nx]:
        return False
    if dx and dy:
        return bool(water[y, nx] or water[ny, x])
    return True


def heuristic(connectivity, x, y, goal_x, goal_y):
    """Admissible distance estimate in cells: Manhattan for 4, octile for 8 neighbours."""
    ax, ay = abs(goal_x - x), abs(goal_y - y)
    if connectivity == 4:
        return ax + ay
    return max(ax, ay) + (SQRT2 - 1.0) * min(ax, ay)


def _neighbours(water, x, y, steps):
    for dx, dy in steps:
        if step_is_allowed(water, x, y, dx, dy):
            yield x + dx, y + dy, (SQRT2 if dx and dy else 1.0)


def _trace(parents, cell):
    path = [cell]
    while parents[cell] is not None:
        cell = parents[cell]
        path.append(cell)
    path.reverse()
    return path


#: How many frontier cells a search takes between two calls of its ``check`` callback.
CHECK_EVERY = 4096


def astar(water, start, goal, connectivity=4, check=None):
    """
    Return a shortest path from ``start`` to ``goal`` as a list of cells, both included.

    Returns None when the goal cannot be reached.  Among equally short paths the one found first
    in the order of ``steps_for`` wins (first in, first out among equal estimates).  ``check``,
    when given, is called every CHECK_EVERY cells and may raise to abandon the search.
    """
    steps = steps_for(connectivity)
    start = tuple(start)
    goal = tuple(goal)
    goal_x, goal_y = goal
    best = {start: 0.0}
    parents = {start: None}
    closed = set()
    counter = 0
    frontier = [(heuristic(connectivity, *start, goal_x, goal_y), counter, start)]
    taken = 0
    while frontier:
        _, _, cell = heapq.heappop(frontier)
        if cell in closed:
            continue
        taken += 1
        if check is not None and taken % CHECK_EVERY == 0:
            check()
        if cell == goal:
            return _trace(parents, cell)
        closed.add(cell)
        cost = best[cell]
        for nx, ny, step_cost in _neighbours(water, cell[0], cell[1], steps):
            neighbour = (nx, ny)
            new_cost = cost + step_cost
            if neighbour not in closed and new_cost < best.get(neighbour, math.inf) - 1e-9:
                best[neighbour] = new_cost
                parents[neighbour] = cell
                counter += 1
                estimate = new_cost + heuristic(connectivity, nx, ny, goal_x, goal_y)
                heapq.heappush(frontier, (estimate, counter, neighbour))
    return None


def allowed_moves(water, connectivity):
    """
    Yield every allowed move of a bool [y, x] water grid, one direction at a time, vectorised.

    Each item is (dx, dy, here, there, allowed): ``here`` and ``there`` are (ys, xs) slices
    of the grid such that cell ``[here]`` moves by (dx, dy) to cell ``[there]``, and
    ``allowed`` is the bool grid, shaped like those slices, of the moves ``step_is_allowed``
    permits.
    """
    height, width = water.shape
    for dx, dy in steps_for(connectivity):
        # Cells (x, y) whose neighbour (x + dx, y + dy) lies inside the grid.
        xs = slice(max(0, -dx), width - max(0, dx))
        ys = slice(max(0, -dy), height - max(0, dy))
        moved_xs = slice(max(0, dx), width - max(0, -dx))
        moved_ys = slice(max(0, dy), height - max(0, -dy))
        allowed = water[ys, xs] & water[moved_ys, moved_xs]
        if dx and dy:
            allowed &= water[ys, moved_xs] | water[moved_ys, xs]
        yield dx, dy, (ys, xs), (moved_ys, moved_xs), allowed


class WaterGraph:
    """
    The allowed moves of a water grid as a sparse graph, for many nearest-goal searches.

    Built once (vectorised over every cell); each search runs scipy's Dijkstra in C within a
    distance limit that grows fourfold until a goal is inside it, so a search costs about the
    size of the region it has to explore, not of the lake.
    """

    FIRST_LIMIT = 64.0

    def __init__(self, water, connectivity=4):
        water = np.asarray(water, dtype=bool)
        self.shape = water.shape
        height, width = water.shape
        # 32-bit indices where they fit: scipy's graph routines take them without a copy.
        kind = np.int32 if height * width < 2 ** 31 else np.int64
        # The rows of the sparse matrix are built in place, not converted from coordinates:
        # each cell's moves in the order of their targets' indices, which is the order the
        # conversion sorted them into.
        moves = sorted(allowed_moves(water, connectivity), key=lambda move: move[1] * width
                       + move[0])
        allowed = np.zeros((height, width, len(moves)), dtype=bool)
        for direction, (_dx, _dy, (ys, xs), _there, move_allowed) in enumerate(moves):
            allowed[ys, xs, direction] = move_allowed
        cell_and_direction = np.flatnonzero(allowed).astype(kind)
        cells, directions = np.divmod(cell_and_direction, kind(len(moves)))
        offsets = np.array([dy * width + dx for dx, dy, *_ in moves], dtype=kind)
        costs = np.array([SQRT2 if dx and dy else 1.0 for dx, dy, *_ in moves])
        row_starts = np.zeros(height * width + 1, dtype=kind)
        np.cumsum(allowed.sum(axis=2, dtype=kind).ravel(), out=row_starts[1:])
        self.matrix = csr_matrix((costs[directions], cells + offsets[directions], row_starts),
                                 shape=(height * width, height * width))

    def path_within(self, start, goal, limit):
        """
        Return a shortest path from ``start`` to ``goal`` if it is at most ``limit`` long.

        One Dijkstra search, which explores no further than ``limit``; None when the goal is
        not reached within it.
        """
        width = self.shape[1]
        start_index, goal_index = start[1] * width + start[0], goal[1] * width + goal[0]
        distances, predecessors = dijkstra(self.matrix, indices=start_index,
                                           return_predecessors=True, limit=limit)
        if not np.isfinite(distances[goal_index]):
            return None
        return self._cells_back(predecessors, start_index, goal_index)

    def _cells_back(self, predecessors, start_index, goal_index):
        """Return the (x, y) cells from the start to the goal along Dijkstra's predecessors."""
        width = self.shape[1]
        path = [goal_index]
        while path[-1] != start_index:
            path.append(int(predecessors[path[-1]]))
        return [(cell % width, cell // width) for cell in reversed(path)]

    def nearest_path(self, start, goals, check=None):
        """
        Return a shortest path from ``start`` to the nearest cell of the bool grid ``goals``.

        The start itself never counts as a goal; among equally near goals the one with the
        lowest index (y * width + x) wins.  None when no goal can be reached.
        """
        height, width = self.shape
        start_index = start[1] * width + start[0]
        goal_flat = np.asarray(goals, dtype=bool).ravel().copy()
        goal_flat[start_index] = False
        if not goal_flat.any():
            return None
        limit = self.FIRST_LIMIT
        explored_before = -1
        while True:
            if check is not None:
                check()
            distances, predecessors = dijkstra(self.matrix, indices=start_index,
                                               return_predecessors=True, limit=limit)
            reached = np.flatnonzero(goal_flat & np.isfinite(distances))
            if len(reached):
                goal = int(reached[np.argmin(distances[reached])])
                return self._cells_back(predecessors, start_index, goal)
            explored = int(np.isfinite(distances).sum())
            if explored == explored_before:
                return None  # The limit grew and nothing more was reached: no goal is reachable.
            explored_before = explored
            limit *= 4.0


def shortest_path(water, start, goal, connectivity=4, check=None):
    """
    Return a shortest path from ``start`` to ``goal`` as a list of cells, both included.

    scipy's Dijkstra runs on the allowed moves inside a window around the two cells, widened
    by a margin that doubles until the path found is provably shortest: a path that left the
    window would cross one of its open sides (``_exit_length``), so a path found inside it no
    longer than the shortest way out and on to the goal is shortest over the whole grid.  Each
    window's search stops at that length.  The cost is therefore about the area the path's length
    spans, not the lake's.  A path from a water cell to itself is that cell; None when
    ``goal`` cannot be reached.  ``check``, when given, is called before each window's search
    and may raise to abandon it.
    """
    water = np.asarray(water, dtype=bool)
    height, width = water.shape
    (start_x, start_y), (goal_x, goal_y) = start, goal
    if (start_x, start_y) == (goal_x, goal_y):
        return [(start_x, start_y)] if water[start_y, start_x] else None
    margin = 16
    while True:
        if check is not None:
            check()
        low_x = max(0, min(start_x, goal_x) - margin)
        high_x = min(width, max(start_x, goal_x) + margin + 1)
        low_y = max(0, min(start_y, goal_y) - margin)
        high_y = min(height, max(start_y, goal_y) + margin + 1)
        whole_grid = low_x == 0 and low_y == 0 and high_x == width and high_y == height
        exit_length = math.inf if whole_grid else _exit_length(
            start, goal, (low_x, high_x, low_y, high_y), (width, height))
        # Only a path no longer than the way out of the window is accepted, so the search
        # goes no further (a hair more, for the sums' rounding; the path is measured below).
        path = WaterGraph(water[low_y:high_y, low_x:high_x], connectivity).path_within(
            (start_x - low_x, start_y - low_y), (goal_x - low_x, goal_y - low_y),
            exit_length * (1.0 + 1e-9))
        if path is not None:
            steps = np.diff(np.asarray(path), axis=0)
            if whole_grid or float(np.hypot(steps[:, 0], steps[:, 1]).sum()) <= exit_length:
                return [(x + low_x, y + low_y) for x, y in path]
        elif whole_grid:
            return None
        margin *= 2


def _exit_length(start, goal, window, shape):
    """
    Return a lower bound on the length of a path from ``start`` to ``goal`` that leaves a window.

    Such a path steps from a cell of the window (x in [low_x, high_x), y in [low_y, high_y))
    to one outside, so it crosses one of the window's sides that are not the grid's edge: the
    line half a cell beyond its outer cells' centres.  No path through a point of a line is
    shorter than the straight way from ``start`` to the goal mirrored in it, and a grid path is
    no shorter than the straight line through its cells' centres.  The bound is at least twice
    the window's margin around the two cells, so it accepts every path the margin did.
    """
    (start_x, start_y), (goal_x, goal_y) = start, goal
    low_x, high_x, low_y, high_y = window
    width, height = shape
    bounds = [math.inf]
    if low_x > 0:
        bounds.append(math.hypot(start_x + goal_x - 2 * (low_x - 0.5), start_y - goal_y))
    if high_x < width:
        bounds.append(math.hypot(2 * (high_x - 0.5) - start_x - goal_x, start_y - goal_y))
    if low_y > 0:
        bounds.append(math.hypot(start_x - goal_x, start_y + goal_y - 2 * (low_y - 0.5)))
    if high_y < height:
        bounds.append(math.hypot(start_x - goal_x, 2 * (high_y - 0.5) - start_y - goal_y))
    return min(bounds)

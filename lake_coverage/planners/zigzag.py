"""The seed paper's section 5 planner: zigzag lanes with A* detours behind obstacles."""

from lake_coverage.planners.base import CoveragePlanner
from lake_coverage.search import astar, WaterGraph
import numpy as np


class _Sweep:
    """The boat's progress through one plan: position, lane directions and what is covered."""

    def __init__(self, problem):
        self.problem = problem
        self.reachable = problem.reachable
        self.connectivity = problem.connectivity
        self.height, self.width = self.reachable.shape
        self.covered = np.zeros_like(self.reachable)
        self.uncovered_per_lane = self.reachable.sum(axis=1)
        self.remaining = int(self.uncovered_per_lane.sum())
        self.route = []
        self._graph = None
        self.x, self.y = problem.start
        row = self.reachable[self.y]
        # Sweep first towards the side with more water, along the lane and across lanes.
        self.dx = 1 if row[self.x + 1:].sum() >= row[:self.x].sum() else -1
        below = self.reachable[:self.y].sum()
        above = self.reachable[self.y + 1:].sum()
        self.dy = -1 if below > above else 1
        self.visit(self.x, self.y)

    def visit(self, x, y):
        self.x, self.y = x, y
        self.route.append((x, y))
        if not self.covered[y, x]:
            self.covered[y, x] = True
            self.uncovered_per_lane[y] -= 1
            self.remaining -= 1

    def follow(self, path):
        """Move along ``path`` (whose first cell is the current one)."""
        for x, y in path[1:]:
            self.visit(x, y)

    def lane_cells_ahead(self):
        """Column indices of the current lane strictly ahead of the boat, nearest first."""
        if self.dx > 0:
            return np.arange(self.x + 1, self.width)
        return np.arange(self.x - 1, -1, -1)

    def uncovered_ahead(self):
        ahead = self.lane_cells_ahead()
        row = self.y
        return bool(np.any(self.reachable[row, ahead] & ~self.covered[row, ahead]))

    def first_water_behind_obstacle(self):
        ahead = self.lane_cells_ahead()
        water = np.flatnonzero(self.reachable[self.y, ahead])
        return int(ahead[water[0]]), self.y

    def is_uncovered(self, x, y):
        return bool(self.reachable[y, x] and not self.covered[y, x])

    def path_to_nearest(self, goals):
        """Shortest path from the boat to the nearest cell of the bool grid ``goals``."""
        if self._graph is None:
            self._graph = WaterGraph(self.reachable, self.connectivity)
        return self._graph.nearest_path((self.x, self.y), goals, self.problem.check_stop)


class ZigzagPlanner(CoveragePlanner):
    """
    Zigzag (boustrophedon) lanes along x; A* to the cell behind each obstacle.

    The steps of the paper's section 5:

    1. Sweep the lane (a grid row) in a straight line.
    2. At the map boundary, turn 180 degrees onto the next lane and sweep it the other way.
    3. At an obstacle, if the lane still has uncovered water beyond it, plan the shortest path
       (A*) to the first water cell behind the obstacle in the direction of travel, and go on
       sweeping the lane from there (4).
    5. Repeat until every reachable water cell is covered.

    What the paper leaves open and this planner decides: when the next lane's cell beside the
    boat is not water, or the lanes in the sweep direction are all covered, the boat takes the
    shortest path to the nearest uncovered cell (of the next lane with uncovered water, else of
    the whole lake), and there it sweeps on, reversing the lane direction where uncovered water
    lies that way.
    """

    name = 'zigzag'
    summary = 'paper section 5: zigzag lanes, A* to the cell behind each obstacle (4-connected)'
    default_connectivity = 4

    def plan(self, problem):
        sweep = _Sweep(problem)
        # Each pass of the loop covers a cell or moves the boat on monotonically along a lane
        # or across lanes, so this bound is never reached by a correct planner.
        passes_left = 8 * sweep.remaining + 16
        while sweep.remaining > 0:
            problem.check_stop()
            passes_left -= 1
            if passes_left < 0:
                raise RuntimeError(f'{self.name} made no progress at {(sweep.x, sweep.y)}')
            self._sweep_lane(sweep)
            if sweep.remaining == 0:
                break
            if sweep.uncovered_ahead():
                self._pass_obstacle(sweep)
            else:
                self._change_lane(sweep)
        return sweep.route

    @staticmethod
    def _sweep_lane(sweep):
        while sweep.remaining > 0:
            next_x = sweep.x + sweep.dx
            if not (0 <= next_x < sweep.width and sweep.reachable[sweep.y, next_x]):
                return
            sweep.visit(next_x, sweep.y)

    def _pass_obstacle(self, sweep):
        target = sweep.first_water_behind_obstacle()
        path = astar(sweep.reachable, (sweep.x, sweep.y), target, sweep.connectivity,
                     sweep.problem.check_stop)
        sweep.follow(path)

    def _change_lane(self, sweep):
        next_lane = self._next_lane_with_uncovered_water(sweep)
        if next_lane == sweep.y + sweep.dy and sweep.reachable[next_lane, sweep.x]:
            sweep.visit(sweep.x, next_lane)
            sweep.dx = -sweep.dx
            return
        uncovered = sweep.reachable & ~sweep.covered
        if next_lane is None:
            sweep.dy = -sweep.dy
            path = sweep.path_to_nearest(uncovered)
        else:
            in_lane = np.zeros_like(uncovered)
            in_lane[next_lane] = uncovered[next_lane]
            path = sweep.path_to_nearest(in_lane)
        sweep.follow(path)
        sweep.dx = -sweep.dx
        if not sweep.uncovered_ahead():
            sweep.dx = -sweep.dx

    @staticmethod
    def _next_lane_with_uncovered_water(sweep):
        lane = sweep.y + sweep.dy
        while 0 <= lane < sweep.height:
            if sweep.uncovered_per_lane[lane] > 0:
                return lane
            lane += sweep.dy
        return None

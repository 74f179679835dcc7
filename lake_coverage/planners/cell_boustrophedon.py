"""
cell_boustrophedon: boustrophedon cells in a tour that keeps transits short, lanes either way.

1. Rocks (land of at most ``MAX_ROCK_CELLS`` cells with water all round) are filled in, so
   they do not split lanes; the lanes are later sailed round them.
2. The water is cut into boustrophedon cells (``lake_coverage.decomposition``); the cell
   holding the start is split at the start's lane, so the route begins at a cell's corner.
3. Each cell may be swept through (one zigzag) or out and back (along one half of each lane
   and back along the other), entered at any corner, optionally sailing back along its
   shortest lane once to end on the other side (``planners.cell_tour.CellSweeps``).
4. The order of the cells and the way into each is a tour built greedily and improved by
   local search, to keep the cells sailed twice few (``planners.cell_tour.CellTour``).
5. Steps 1 to 4 are done with lanes along x and along y, each with a second tour that also
   charges for every lane sailed; the route is sailed (``planners.route_builder``) for the
   one of the four tours with the fewest expected revisits plus ``LANE_WORTH`` per lane
   (or the problem's ``lane_worth``: ``sailed_plan`` prices a lane by the boat's time).
   A problem with ``lanes_along_x`` weighs only the two along x (``sailed_plan`` asks for it
   to sail along the lanes ``auto`` estimated).

A lake of at most ``EXACT_SEARCH_CELLS`` cells whose route still revisits then gets a bounded
exact search for a route that visits every cell once (``planners.exact_search``): the paper's
lake has one.
"""

from lake_coverage.decomposition import cell_neighbours, decompose, split_at
from lake_coverage.planners.base import CoveragePlanner
from lake_coverage.planners.cell_tour import CellSweeps, CellTour
from lake_coverage.planners.exact_search import exact_route
from lake_coverage.planners.route_builder import pass_ends, RouteBuilder
import numpy as np
from scipy import ndimage

#: Lakes with at most this many reachable cells whose route revisits get an exact search for a
#: route that visits every cell once.
EXACT_SEARCH_CELLS = 100
#: Land bodies of at most this many cells, with water all round, are rocks: lanes are sailed
#: round them instead of being split into cells by them.
MAX_ROCK_CELLS = 12
#: What the second tour of each orientation charges per lane sailed, in revisits: it favours
#: sweeping a cell through over out and back, which doubles its lanes.
FRUGAL_LANE_COST = 1.0
#: What the choice between the tours charges per lane sailed, in revisits.  A lane is about
#: two turns, so a revisit is worth about seven turns; chosen by one sweep over the benchmark.
LANE_WORTH = 0.3


def fill_rocks(reachable, max_cells):
    """
    Return ``reachable`` with every rock filled in.

    A rock is land of at most ``max_cells`` cells that water surrounds (it does not touch the
    map's edge).  Lanes are planned on the filled grid and sailed round the rocks on the real
    one.
    """
    land = ~reachable
    labels, count = ndimage.label(land, structure=np.ones((3, 3), dtype=bool))
    if count == 0:
        return reachable
    sizes = np.bincount(labels.ravel())
    small = sizes <= max_cells
    small[0] = False
    edge = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
    small[edge] = False
    return reachable | small[labels]


class LanePlan:
    """
    The plan with lanes along x on ``reachable`` (which may be the transposed grid).

    :param sweeps: the CellSweeps of an earlier plan on the same grid, to reuse; None to
        decompose the grid.
    :param lane_cost: what the tour search charges per lane sailed, in revisits (0: revisits
        only).
    """

    def __init__(self, problem, reachable, start, sweeps=None, lane_cost=0.0):
        self.problem = problem
        self.reachable = reachable
        self.start = start
        if sweeps is None:
            # Rocks are sailed round inside the lanes instead of splitting them into cells.
            decomposition = split_at(decompose(fill_rocks(reachable, MAX_ROCK_CELLS)), *start)
            sweeps = CellSweeps(decomposition, reachable)
        decomposition = sweeps.decomposition
        self.decomposition = decomposition
        self.sweeps = sweeps
        tour = CellTour(sweeps, start, lane_cost)
        order, modes = tour.greedy(cell_neighbours(decomposition),
                                   decomposition.cell_at(*start))
        self.order, self.modes = tour.improve(order, modes, check=problem.check_stop)
        self.cost = tour.expected_revisits(self.order, self.modes)
        self.lanes = int(tour.lane_passes[self.order, self.modes].sum())

    def expected_cost(self):
        """Return (expected revisits, lanes sailed): revisits, then turns to break ties."""
        return self.cost, self.lanes

    def route(self):
        """Sail the tour: each cell's passes, and shortest paths between cells."""
        problem, reachable = self.problem, self.reachable
        builder = RouteBuilder(problem, reachable, self.start)
        for cell, mode in zip(self.order.tolist(), self.modes.tolist()):
            problem.check_stop()
            passes, _ = self.sweeps.passes(cell, mode % CellSweeps.VARIANTS)
            piece = RouteBuilder(problem, reachable, pass_ends(passes[0])[0])
            for lanes, rightwards, turn_back_at in passes:
                piece.zigzag(lanes, rightwards, turn_back_at)
            cells = piece.cells()
            if mode >= CellSweeps.VARIANTS:
                cells = cells[::-1]
            builder.move_to((int(cells[0, 0]), int(cells[0, 1])))
            builder.append(cells[1:, 0], cells[1:, 1])
        return builder.cells()


class CellBoustrophedonPlanner(CoveragePlanner):
    """
    Boustrophedon cells, each swept through or out and back, in a locally optimised tour.

    Lanes run along whichever axis gives the cheaper tour, revisits and lanes both counted.
    See the module docstring.
    """

    name = 'cell_boustrophedon'
    summary = ('boustrophedon cells in a locally optimised tour, through or out and back, '
               'lanes along x or y (8-connected)')
    default_connectivity = 8
    prices_lanes = True

    def plan(self, problem):
        lane_plan, transposed = self.choose_lanes(problem)
        route = lane_plan.route()
        if transposed:
            route = route[:, ::-1]
        cells = int(problem.reachable.sum())
        if len(route) > cells and cells <= EXACT_SEARCH_CELLS:
            # The route revisits: on a small lake, search for one that visits every cell once.
            exact = exact_route(problem.reachable, problem.start, problem.connectivity)
            if exact is not None:
                return exact
        return route

    @staticmethod
    def choose_lanes(problem):
        """
        Return (LanePlan, transposed): of four tours, the one expected to cost least.

        Lanes along x and lanes along y (on the transposed grid, then ``transposed`` is
        True), each with a tour of revisits only and one that also charges
        ``FRUGAL_LANE_COST`` per lane.  The cheapest in expected revisits plus
        ``problem.lane_worth`` (``LANE_WORTH`` when None) per lane sailed wins.  Only its
        route is ever built.  With ``problem.lanes_along_x`` only the two tours along x are
        weighed.
        """
        start = problem.start
        plans = []
        orientations = ((problem.reachable, start, False),
                        (problem.reachable.T, start[::-1], True))
        for reachable, plan_start, transposed in orientations[:1 if problem.lanes_along_x
                                                              else 2]:
            revisits_only = LanePlan(problem, reachable, plan_start)
            frugal = LanePlan(problem, reachable, plan_start, revisits_only.sweeps,
                              FRUGAL_LANE_COST)
            plans += [(revisits_only, transposed), (frugal, transposed)]
        worth = LANE_WORTH if problem.lane_worth is None else problem.lane_worth
        return min(plans, key=lambda plan: (plan[0].cost + worth * plan[0].lanes, plan[0].cost))

    def cell_grid(self, problem):
        """Return int [y, x]: the cell of each reachable cell in the chosen plan, -1 elsewhere."""
        lane_plan, transposed = self.choose_lanes(problem)
        decomposition = lane_plan.decomposition
        grid = np.full(lane_plan.reachable.shape, -1, dtype=np.int64)
        lengths = decomposition.last - decomposition.first + 1
        rows = np.repeat(decomposition.rows, lengths)
        columns = (np.repeat(decomposition.first - np.cumsum(lengths) + lengths, lengths)
                   + np.arange(int(lengths.sum())))
        grid[rows, columns] = np.repeat(decomposition.cell_of, lengths)
        grid[~lane_plan.reachable] = -1
        return grid.T if transposed else grid

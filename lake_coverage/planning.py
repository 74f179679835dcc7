"""The planning pipeline: map -> coverage grid -> problem -> planner -> measured route."""

import time

from lake_coverage.coverage_grid import build_coverage_grid, require_sweepable
from lake_coverage.errors import PlanningInputError
from lake_coverage.planners import DEFAULT_PLANNER, get_planner
from lake_coverage.preparation import check_start, prepare_problem
from lake_coverage.route import as_cell_array, CoverageRoute, measure_route, measure_sweep
import numpy as np


def plan_coverage(lake_map, planner_name=DEFAULT_PLANNER, start=None, connectivity=None,
                  should_stop=None, boat=None, refuse_isolated_start=False, lanes_along_x=False,
                  lane_worth=None):
    """
    Plan a coverage route over a LakeMap and measure it.

    The route runs over the coverage grid of ``boat`` (``coverage_grid.build_coverage_grid``):
    its cells are coverage cells, the tool width wide.  With the default boat they are the
    map's own cells.

    :param lake_map: the LakeMap to cover.
    :param planner_name: a name registered in ``lake_coverage.planners``.
    :param start: (x, y) map cell, or None for ``preparation.default_start`` on the coverage
        grid.  The route starts in the coverage cell that holds the map cell's centre.
    :param connectivity: 4 or 8, or None for the planner's own default.
    :param should_stop: optional callable; planning raises PlanningCancelled soon after it
        returns True.
    :param boat: a ``coverage_grid.BoatGeometry``, or None for the map's resolution.
    :param refuse_isolated_start: raise PlanningInputError when the start's coverage cell has
        no navigable neighbour although other cells are navigable.
    :param lanes_along_x: sweep lanes along the grid's x axis, where the planner would choose
        (``preparation.CoverageProblem.lanes_along_x``).
    :param lane_worth: revisits a lane sailed costs, for a planner that weighs lanes
        (``preparation.CoverageProblem.lane_worth``); None for the planner's own.
    :raises ValueError: for an unknown planner name.
    :raises PlanningInputError: for a map without water, a start outside the map, on land or
        within the clearance of land, or a bad boat geometry.
    """
    planner = get_planner(planner_name)
    connectivity = planner.default_connectivity if connectivity is None else connectivity
    preparing = time.perf_counter()
    grid = build_coverage_grid(lake_map, boat)
    require_sweepable(grid, lake_map.water)
    coverage_start = None if start is None else _coverage_start(lake_map, grid, start)
    problem = prepare_problem(grid.navigable, coverage_start, connectivity, should_stop,
                              lanes_along_x, lane_worth)
    preparation_time_s = time.perf_counter() - preparing
    if refuse_isolated_start and problem.reachable.sum() == 1 and grid.navigable.sum() > 1:
        raise PlanningInputError(
            f'start cell {tuple(start) if start else problem.start} is cut off from the water: '
            f'no other coverage cell can be reached from it')
    began = time.perf_counter()
    cells = as_cell_array(planner.plan(problem))
    elapsed = time.perf_counter() - began
    metrics = measure_route(cells, problem.water, grid.boat.tool_width_m, elapsed)
    unreachable_y, unreachable_x = np.nonzero(problem.unreachable)
    return CoverageRoute(
        planner=planner.name,
        start=problem.start,
        connectivity=connectivity,
        cells=cells,
        metrics=metrics,
        unreachable_cells=np.column_stack([unreachable_x, unreachable_y]).astype(np.int64),
        grid=grid,
        sweep=measure_sweep(metrics, grid),
        preparation_time_s=preparation_time_s,
    )


def _coverage_start(lake_map, grid, start):
    """Return the coverage cell of a map-cell start, checking it on both grids."""
    start = check_start(lake_map.water, start)
    x, y = cell = grid.coverage_cell_of(start)
    rows, columns = grid.navigable.shape
    if not (0 <= x < columns and 0 <= y < rows and grid.navigable[y, x]):
        raise PlanningInputError(
            f'start {start} is water, but not sweepable: it is within {grid.boat.clearance_m:g} '
            f'm (half the hull width plus the safety margin) of land or the map edge, or no '
            f'{grid.boat.tool_width_m:g} m tool cell of such water holds it')
    return cell

"""The planning pipeline: map -> problem -> planner -> measured route."""

import time

from lake_coverage.planners import DEFAULT_PLANNER, get_planner
from lake_coverage.preparation import prepare_problem
from lake_coverage.route import as_cell_array, CoverageRoute, measure_route
import numpy as np


def plan_coverage(lake_map, planner_name=DEFAULT_PLANNER, start=None, connectivity=None,
                  should_stop=None):
    """
    Plan a coverage route over a LakeMap and measure it.

    :param lake_map: the LakeMap to cover.
    :param planner_name: a name registered in ``lake_coverage.planners``.
    :param start: (x, y) grid cell, or None for ``preparation.default_start``.
    :param connectivity: 4 or 8, or None for the planner's own default.
    :param should_stop: optional callable; planning raises PlanningCancelled soon after it
        returns True.
    :raises ValueError: for an unknown planner name.
    :raises PlanningInputError: for a map without water or a start outside the map or on land.
    """
    planner = get_planner(planner_name)
    connectivity = planner.default_connectivity if connectivity is None else connectivity
    problem = prepare_problem(lake_map.water, start, connectivity, should_stop)
    began = time.perf_counter()
    cells = as_cell_array(planner.plan(problem))
    elapsed = time.perf_counter() - began
    metrics = measure_route(cells, problem.water, lake_map.resolution, elapsed)
    unreachable_y, unreachable_x = np.nonzero(problem.unreachable)
    return CoverageRoute(
        planner=planner.name,
        start=problem.start,
        connectivity=connectivity,
        cells=cells,
        metrics=metrics,
        unreachable_cells=np.column_stack([unreachable_x, unreachable_y]).astype(np.int64),
    )

"""The tour over boustrophedon cells: exact ways for an order, small tours, the lane trade."""

import itertools

from lake_coverage import benchmark
from lake_coverage.decomposition import decompose, split_at
from lake_coverage.planners import cell_boustrophedon
from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner, LanePlan
from lake_coverage.planners.cell_tour import CellSweeps, CellTour
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import prepare_problem
import numpy as np
import pytest


def suite_lake(name):
    return next(spec for spec in benchmark.SUITE if spec.name == name).build()


def island_lake():
    """Return a 14 x 10 lake with a 4 x 3 island: cells below, beside (two) and above it."""
    water = np.ones((10, 14), dtype=bool)
    water[4:7, 5:9] = False
    return water


def exhaustive_cost(tour, order):
    """Return the cheapest cost of ``order`` over every combination of modes (brute force)."""
    modes = np.meshgrid(*[np.arange(tour.mode_count)] * len(order), indexing='ij')
    modes = [mode.ravel() for mode in modes]
    first, first_mode = order[0], modes[0]
    cost = tour.distance(tour.start[0], tour.start[1], tour.entry_x[first, first_mode],
                         tour.entry_y[first, first_mode]) + tour.extra[first, first_mode]
    for (previous, previous_mode), (cell, mode) in zip(zip(order[:-1], modes[:-1]),
                                                       zip(order[1:], modes[1:])):
        cost = cost + tour.distance(tour.exit_x[previous, previous_mode],
                                    tour.exit_y[previous, previous_mode],
                                    tour.entry_x[cell, mode], tour.entry_y[cell, mode])
        cost = cost + tour.extra[cell, mode]
    return float(cost.min())


def test_best_modes_for_an_order_are_the_exhaustive_optimum():
    water = island_lake()
    start = (0, 9)
    decomposition = split_at(decompose(water), *start)
    tour = CellTour(CellSweeps(decomposition, water), start)
    assert tour.count >= 4
    for order in ([0, 1, 2], [0, 2, 1], [0, 3, 1]):
        order = np.asarray(order)
        modes, cost = tour.best_modes_for(order)
        assert cost == exhaustive_cost(tour, order)
        assert tour.cost(order, modes) == cost


def test_a_tour_of_three_cells_reaches_the_optimum_local_search_missed(monkeypatch):
    lake = suite_lake('pond-50')
    problem = prepare_problem(lake.water, None, 8)
    plan = LanePlan(problem, problem.reachable, problem.start)
    tour = CellTour(plan.sweeps, problem.start)
    assert tour.count == 3
    optimum = min(exhaustive_cost(tour, np.asarray([plan.order[0], *rest]))
                  for rest in itertools.permutations(plan.order[1:].tolist()))
    assert tour.cost(plan.order, plan.modes) == optimum == 15.0
    # Local search alone stops at a tour that sweeps the big cell out and back.
    for name in ('EXHAUSTIVE_CELLS', 'SMALL_TOUR_CELLS', 'EXACT_MODES_CELLS'):
        monkeypatch.setattr(CellTour, name, 0)
    local = LanePlan(problem, problem.reachable, problem.start)
    assert local.cost == 19.0


def test_single_cell_moves_with_the_best_ways_never_make_a_tour_worse(monkeypatch):
    lake = suite_lake('channel-80')
    problem = prepare_problem(lake.water, None, 8)
    plan = LanePlan(problem, problem.reachable, problem.start)
    assert CellTour.EXHAUSTIVE_CELLS < len(plan.order) <= CellTour.SMALL_TOUR_CELLS
    monkeypatch.setattr(CellTour, 'SMALL_TOUR_CELLS', 0)
    without_moves = LanePlan(problem, problem.reachable, problem.start, plan.sweeps)
    assert plan.cost <= without_moves.cost


def test_the_lane_trade_takes_the_frugal_tour_where_lanes_cost_more_than_revisits():
    lake = suite_lake('bay-64')
    problem = prepare_problem(lake.water, None, 8)
    chosen, transposed = CellBoustrophedonPlanner.choose_lanes(problem)
    revisits_only = LanePlan(problem, problem.reachable, problem.start)
    frugal = LanePlan(problem, problem.reachable, problem.start, revisits_only.sweeps,
                      cell_boustrophedon.FRUGAL_LANE_COST)
    # The frugal tour sweeps the big cell through: 9 more revisits expected, 41 fewer lanes.
    assert (revisits_only.cost, revisits_only.lanes) == (29.0, 98)
    assert (frugal.cost, frugal.lanes) == (38.0, 57)
    assert not transposed and (chosen.cost, chosen.lanes) == (38.0, 57)
    ours = plan_coverage(lake).metrics
    theirs = plan_coverage(lake, 'zigzag_turn').metrics
    assert ours.turns < theirs.turns
    assert ours.repetition_rate < theirs.repetition_rate


@pytest.mark.parametrize('lane_cost', [0.0, 1.0])
def test_expected_revisits_leave_the_lane_cost_out(lane_cost):
    water = island_lake()
    start = (0, 9)
    sweeps = CellSweeps(split_at(decompose(water), *start), water)
    plain, charged = CellTour(sweeps, start), CellTour(sweeps, start, lane_cost)
    order = np.arange(plain.count)
    modes = np.zeros(plain.count, dtype=np.int64)
    assert charged.expected_revisits(order, modes) == plain.cost(order, modes)
    assert charged.cost(order, modes) == plain.cost(order, modes) + \
        lane_cost * plain.lane_passes[order, modes].sum()

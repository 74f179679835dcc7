"""The tour over boustrophedon cells: exact ways for an order, small tours, the lane trade."""

from dataclasses import replace
import itertools
from types import SimpleNamespace

from conftest import example_count
from hypothesis import given, settings, strategies as st
from lake_coverage import benchmark
from lake_coverage.decomposition import decompose, split_at
from lake_coverage.planners import cell_boustrophedon, route_builder
from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner, LanePlan
from lake_coverage.planners.cell_tour import _lane_change_cost, CellSweeps, CellTour
from lake_coverage.planners.route_builder import pass_ends, RouteBuilder
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import prepare_problem
import numpy as np
import pytest
from scipy import ndimage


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


def test_a_problems_price_of_a_lane_chooses_among_the_four_tours():
    # rocky-pond-50: at the planner's 0.3 a lane, the tour of revisits only along x; at 8 (the
    # default boat's come-about), a frugal tour of fewer lanes and more revisits.
    water = suite_lake('rocky-pond-50').water
    ways = {}
    for worth in (None, 8.0):
        problem = replace(prepare_problem(water, None, 8), lane_worth=worth)
        ways[worth] = CellBoustrophedonPlanner.choose_lanes(problem)
        tours = []
        for reachable, start, transposed in ((problem.reachable, problem.start, False),
                                             (problem.reachable.T, problem.start[::-1], True)):
            revisits_only = LanePlan(problem, reachable, start)
            tours += [(revisits_only, transposed),
                      (LanePlan(problem, reachable, start, revisits_only.sweeps,
                                cell_boustrophedon.FRUGAL_LANE_COST), transposed)]
        price = cell_boustrophedon.LANE_WORTH if worth is None else worth
        best = min(tour.cost + price * tour.lanes for tour, _ in tours)
        chosen, _ = ways[worth]
        assert chosen.cost + price * chosen.lanes == best
    (own, own_transposed), (timed, timed_transposed) = ways[None], ways[8.0]
    assert (own.cost, own.lanes, own_transposed) != (timed.cost, timed.lanes, timed_transposed)
    assert timed.lanes < own.lanes and timed.cost > own.cost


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


def random_tour(seed, count):
    """Return a CellTour over ``count`` cells of random ways, on a 40 x 40 grid, and a tour."""
    rng = np.random.default_rng(seed)
    shape = (count, CellSweeps.VARIANTS)
    sweeps = SimpleNamespace(
        entry_x=rng.integers(0, 40, shape), entry_y=rng.integers(0, 40, shape),
        exit_x=rng.integers(0, 40, shape), exit_y=rng.integers(0, 40, shape),
        extra=rng.integers(0, 5, shape).astype(np.float64),
        lane_passes=rng.integers(1, 9, shape))
    tour = CellTour(sweeps, (0, 0))
    order = np.concatenate([[0], rng.permutation(np.arange(1, count))]).astype(np.int64)
    return tour, order, rng.integers(0, tour.mode_count, count)


def chebyshev(a, b):
    return max(abs(int(a[0]) - int(b[0])), abs(int(a[1]) - int(b[1])))


def two_opt_one_by_one(tour, order, modes):
    """2-opt by its definition: for each i in turn, the best reversal of order[i + 1 .. j]."""
    order, modes = order.tolist(), modes.tolist()
    count = len(order)
    for index in range(count - 1):
        def entry(position, mode):
            return tour.entry_x[order[position], mode], tour.entry_y[order[position], mode]

        def exit_(position, mode):
            return tour.exit_x[order[position], mode], tour.exit_y[order[position], mode]

        def back(position):
            return tour.reversed_mode[order[position], modes[position]]

        best_gain, best_end = -np.inf, None
        for end in range(index + 1, count):
            gain = chebyshev(exit_(index, modes[index]), entry(index + 1, modes[index + 1])) \
                - chebyshev(exit_(index, modes[index]), entry(end, back(end)))
            if end + 1 < count:
                gain += chebyshev(exit_(end, modes[end]), entry(end + 1, modes[end + 1])) \
                    - chebyshev(exit_(index + 1, back(index + 1)), entry(end + 1, modes[end + 1]))
            if gain > best_gain:
                best_gain, best_end = gain, end
        if best_gain > 0.5:
            stretch = slice(index + 1, best_end + 1)
            modes[stretch] = [back(position) for position in range(index + 1, best_end + 1)][::-1]
            order[stretch] = order[stretch][::-1]
    return np.array(order), np.array(modes)


def or_opt_one_by_one(tour, order, modes, length):
    """Or-opt by its definition: each stretch in turn to its best place, either way round."""
    order, modes = order.tolist(), modes.tolist()
    index = 1
    while index + length <= len(order):
        count = len(order)
        entries = [(tour.entry_x[c, m], tour.entry_y[c, m]) for c, m in zip(order, modes)]
        exits = [(tour.exit_x[c, m], tour.exit_y[c, m]) for c, m in zip(order, modes)]
        tail, after = index + length - 1, index + length
        bridge = chebyshev(exits[index - 1], entries[after]) if after < count else 0
        saving = chebyshev(exits[index - 1], entries[index]) - bridge + (
            chebyshev(exits[tail], entries[after]) if after < count else 0)
        head_back = tour.reversed_mode[order[index], modes[index]]
        tail_back = tour.reversed_mode[order[tail], modes[tail]]
        ways = [(entries[index], exits[tail]),
                ((tour.entry_x[order[tail], tail_back], tour.entry_y[order[tail], tail_back]),
                 (tour.exit_x[order[index], head_back], tour.exit_y[order[index], head_back]))]
        best = None
        for place in range(count):
            if index <= place <= tail:
                continue
            # The cell that follows ``place`` once the stretch is taken out, if any.
            following = after if place == index - 1 else place + 1
            costs = []
            for way_in, way_out in ways:
                cost = chebyshev(exits[place], way_in)
                if following < count:
                    cost += chebyshev(way_out, entries[following]) - (
                        bridge if place == index - 1 else chebyshev(exits[place],
                                                                    entries[place + 1]))
                costs.append(cost)
            if best is None or min(costs) < best[0]:
                best = (min(costs), place, costs[1] < costs[0])
        if saving - best[0] > 0.5:
            _, place, flipped = best
            cells, cell_modes = order[index:after], modes[index:after]
            if flipped:
                cell_modes = [tour.reversed_mode[c, m] for c, m in zip(cells, cell_modes)][::-1]
                cells = cells[::-1]
            kept_order, kept_modes = order[:index] + order[after:], modes[:index] + modes[after:]
            position = (place if place < index else place - length) + 1
            order = kept_order[:position] + cells + kept_order[position:]
            modes = kept_modes[:position] + cell_modes + kept_modes[position:]
        index += 1
    return np.array(order), np.array(modes)


@settings(max_examples=example_count(60))
@given(seed=st.integers(0, 2 ** 32 - 1), count=st.integers(2, 40),
       length=st.sampled_from([1, 2, 3]), rows_at_once=st.sampled_from([1, 37, 1 << 14]))
def test_two_opt_and_or_opt_make_the_moves_of_a_loop_over_the_tour(
        seed, count, length, rows_at_once):
    tour, order, modes = random_tour(seed, count)
    tour._ROWS_AT_ONCE = rows_at_once
    before = tour.cost(order, modes)
    expected_order, expected_modes = two_opt_one_by_one(tour, order, modes)
    reversed_order, reversed_modes = order.copy(), modes.copy()
    improved = tour._two_opt(reversed_order, reversed_modes)
    assert reversed_order.tolist() == expected_order.tolist()
    assert reversed_modes.tolist() == expected_modes.tolist()
    assert improved == (tour.cost(reversed_order, reversed_modes) < before)
    expected_order, expected_modes = or_opt_one_by_one(tour, order, modes, length)
    moved, moved_order, moved_modes = tour._or_opt(order, modes, length)
    assert moved_order.tolist() == expected_order.tolist()
    assert moved_modes.tolist() == expected_modes.tolist()
    assert sorted(moved_order.tolist()) == list(range(count)) and moved_order[0] == 0
    assert moved == (tour.cost(moved_order, moved_modes) < before)


def test_lane_changes_count_the_cells_run_along_the_longer_lane():
    # Rightwards from row 0 (columns 0 to 9), then left along row 1 from 7, right along row 2
    # from 3: 7 is 2 columns short of 9 (1 cell run along), 3 is 1 from 2 (none).
    lanes = [(0, 0, 9), (1, 2, 7), (2, 3, 12)]
    assert _lane_change_cost(lanes, True, None) == 1
    # Leftwards first: the changes are at the left ends, 0 to 2 (1 cell), 7 to 12 (4 cells).
    assert _lane_change_cost(lanes, False, None) == 1 + 4
    assert _lane_change_cost(lanes[:1], True, None) == 0
    # Sailed back along lane 1 (leftwards, then back to 7), the boat goes on leftwards from
    # lane 1's beginning, 7, to lane 2's right end, 12: 4 cells.
    assert _lane_change_cost(lanes, True, 1) == 1 + 4


@settings(max_examples=example_count(40))
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_a_way_through_a_cell_costs_what_its_route_sails_twice(seed):
    # The ways out and back are left out: where a half lane is empty, the way may hop over
    # a swept cell that their cost does not count (about 1 in 60 ways on such lakes).
    water = ndimage.binary_opening(np.random.default_rng(seed).random((12, 16)) < 0.8)
    decomposition = decompose(water)
    sweeps = CellSweeps(decomposition, water)
    problem = SimpleNamespace(connectivity=8, check_stop=lambda: None)
    for cell, variant in itertools.product(range(len(decomposition.cells)), range(8)):
        passes, internal = sweeps.passes(cell, variant)
        (lanes, rightwards, turn_back_at), = passes
        piece = RouteBuilder(problem, water, pass_ends(passes[0])[0])
        piece.zigzag(lanes, rightwards, turn_back_at)
        cells = piece.cells().tolist()
        assert internal == len(cells) - len(set(map(tuple, cells))), (cell, variant, lanes)


@settings(max_examples=example_count(200))
@given(seed=st.integers(0, 2 ** 32 - 1), cells=st.integers(1, 8),
       connectivity=st.sampled_from([4, 8]))
def test_a_few_steps_are_checked_as_numpy_checks_many(seed, cells, connectivity):
    rng = np.random.default_rng(seed)
    reachable = rng.random((6, 7)) < 0.7
    builder = RouteBuilder(SimpleNamespace(connectivity=connectivity), reachable, (0, 0))
    xs = np.cumsum(rng.integers(-1, 2, cells)) + rng.integers(-1, 8)
    ys = np.cumsum(rng.integers(-1, 2, cells)) + rng.integers(-1, 7)
    if rng.random() < 0.2:
        xs[-1] += 2
    few = builder._steps_allowed(xs, ys)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(route_builder, '_FEW_STEPS', 0)
        assert few == builder._steps_allowed(xs, ys)

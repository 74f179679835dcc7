"""The paper's planners on the paper's lake, and on small maps with exact expectations."""

from conftest import published_route
from lake_coverage.errors import PlanningCancelled, PlanningInputError
from lake_coverage.maps import lake_map_from_matrix, LakeMap
from lake_coverage.planners import DEFAULT_PLANNER, get_planner, PLANNERS
from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner
from lake_coverage.planners.exact_search import exact_route
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import default_start, prepare_problem
from lake_coverage.render import draw_cells
from lake_coverage.route import merge_consecutive_duplicates, route_problems
import numpy as np
import pytest


def test_registry_lists_the_paper_planners_and_ours_as_default():
    assert {'zigzag', 'zigzag_turn', 'cell_boustrophedon'} <= set(PLANNERS)
    assert DEFAULT_PLANNER == 'cell_boustrophedon'
    with pytest.raises(ValueError, match="unknown planner 'spiral'; known planners: "):
        get_planner('spiral')


def test_default_start_is_the_papers_start(paper_lake):
    assert default_start(paper_lake.water) == (0, 4)


def test_zigzag_reproduces_the_published_route_before_optimisation(paper_lake, paper_data):
    route = plan_coverage(paper_lake, 'zigzag')
    published = merge_consecutive_duplicates(
        published_route(paper_data, 'published_before_optimization'))
    assert route.connectivity == 4
    assert route.cells.tolist() == published.tolist()
    assert route.metrics.covered_water_cells == 33
    assert route.metrics.revisits == 21


def test_zigzag_turn_covers_the_paper_lake_at_or_below_21_2_percent(paper_lake):
    route = plan_coverage(paper_lake, 'zigzag_turn')
    assert route.connectivity == 8
    assert route.metrics.covered_water_cells == 33
    assert route.metrics.reachable_water_cells == 33
    assert route.metrics.repetition_rate <= 7 / 33
    assert route_problems(route.cells, paper_lake.water, 8) == []


def test_zigzag_turn_takes_the_open_side_where_the_paper_slipped(paper_lake):
    cells = plan_coverage(paper_lake, 'zigzag_turn').cells.tolist()
    at = cells.index([2, 2])
    # The paper went (2, 2) -> (3, 1) between two obstacles; we go round above them.
    assert cells[at + 1] == [3, 3]


@pytest.mark.parametrize('planner', sorted(PLANNERS))
def test_unreachable_water_is_reported_not_dropped(planner):
    lake_map = lake_map_from_matrix([[0, 0, 1, 0],
                                     [0, 0, 1, 0]])
    route = plan_coverage(lake_map, planner, start=(0, 0))
    assert route.metrics.coverage == 1.0
    assert route.metrics.unreachable_water_cells == 2
    assert sorted(route.unreachable_cells.tolist()) == [[3, 0], [3, 1]]


@pytest.mark.parametrize('planner', sorted(PLANNERS))
def test_open_rectangle_is_a_plain_zigzag(planner):
    lake_map = LakeMap(np.zeros((3, 4), dtype=np.int8), 1.0)
    route = plan_coverage(lake_map, planner)
    assert route.cells.tolist() == [[0, 2], [1, 2], [2, 2], [3, 2], [3, 1], [2, 1], [1, 1],
                                    [0, 1], [0, 0], [1, 0], [2, 0], [3, 0]]
    assert route.metrics.repetition_rate == 0.0
    assert route.metrics.turns == 4


@pytest.mark.parametrize('start, message', [
    ((9, 0), r'start \(9, 0\) is outside the map'),
    ((2, 0), r'start \(2, 0\) is not water'),
])
def test_bad_start_is_refused_with_the_reason(start, message):
    lake_map = lake_map_from_matrix([[0, 0, 1, 0]])
    with pytest.raises(PlanningInputError, match=message):
        plan_coverage(lake_map, 'zigzag', start=start)


def test_map_without_water_is_refused():
    with pytest.raises(PlanningInputError, match='no water cells'):
        plan_coverage(LakeMap(np.full((2, 2), 100, dtype=np.int8), 1.0))


@pytest.mark.parametrize('planner', sorted(PLANNERS))
def test_planning_stops_when_asked(planner):
    calls = []

    def should_stop():
        calls.append(True)
        return len(calls) > 3

    lake_map = LakeMap(np.zeros((60, 60), dtype=np.int8), 1.0)
    with pytest.raises(PlanningCancelled):
        plan_coverage(lake_map, planner, should_stop=should_stop)
    assert len(calls) == 4


def test_cell_boustrophedon_visits_every_cell_of_the_paper_lake_once(paper_lake):
    route = plan_coverage(paper_lake)
    assert route.planner == 'cell_boustrophedon' and route.connectivity == 8
    assert route.start == (0, 4)
    assert route.metrics.revisits == 0
    assert route.metrics.covered_water_cells == 33
    assert len(route.cells) == 33
    # No corner slips: every step is an allowed 8-neighbour move.
    assert route_problems(route.cells, paper_lake.water, 8) == []


def test_exact_search_finds_a_path_through_every_cell_or_says_none():
    two_by_three = np.ones((2, 3), dtype=bool)
    route = exact_route(two_by_three, (0, 0), 4)
    assert len(route) == 6 and len(set(route)) == 6 and route[0] == (0, 0)
    assert route_problems(route, two_by_three, 4) == []
    # A plus sign: with 4 neighbours no path from its centre runs through all four arms
    # (with 8 there is one, cutting diagonally from arm to arm past the centre).
    plus = np.zeros((3, 3), dtype=bool)
    plus[1, :] = plus[:, 1] = True
    assert exact_route(plus, (1, 1), 4) is None
    assert len(exact_route(plus, (1, 1), 8)) == 5


def test_cell_boustrophedon_falls_back_when_no_exact_route_exists(paper_lake):
    # With 4 neighbours the paper's lake has no route through every cell once.
    assert exact_route(paper_lake.water, (0, 4), 4) is None
    route = plan_coverage(paper_lake, 'cell_boustrophedon', connectivity=4)
    assert route.metrics.coverage == 1.0
    assert route_problems(route.cells, paper_lake.water, 4) == []


def test_cell_boustrophedon_sweeps_an_open_rectangle_in_the_fewest_lanes():
    route = plan_coverage(LakeMap(np.zeros((20, 30), dtype=np.int8), 1.0))
    # 20 lanes of 30 cells, no revisit, two turns at each of the 19 lane changes.
    assert route.metrics.revisits == 0
    assert route.metrics.turns == 38
    assert route.cells[:3].tolist() == [[0, 19], [1, 19], [2, 19]]


@pytest.mark.parametrize('rock, revisits', [
    ((slice(5, 6), slice(20, 21)), 1),
    ((slice(4, 6), slice(19, 21)), 4),
])
def test_cell_boustrophedon_hops_round_rocks_inside_the_lanes(rock, revisits):
    occupancy = np.zeros((11, 40), dtype=np.int8)
    occupancy[rock] = 100
    lake_map = LakeMap(occupancy, 1.0)
    route = plan_coverage(lake_map)
    # Each lane through the rock hops round it through the lane beside: one revisit per
    # cell of the rock.
    assert route.metrics.coverage == 1.0
    assert route.metrics.revisits == revisits
    assert route_problems(route.cells, lake_map.water, 8) == []


def test_cell_grid_labels_exactly_the_reachable_water(tmp_path):
    lake_map = lake_map_from_matrix([[0, 0, 0, 0, 1, 0],
                                     [0, 1, 1, 0, 1, 0],
                                     [0, 0, 0, 0, 1, 1]])
    problem = prepare_problem(lake_map.water, (0, 2), 8)
    grid = CellBoustrophedonPlanner().cell_grid(problem)
    assert np.array_equal(grid >= 0, problem.reachable)
    # The two-cell wall is a rock, filled in for planning and hopped round: one cell.
    assert len(np.unique(grid[grid >= 0])) == 1
    route = plan_coverage(lake_map, start=(0, 2))
    draw_cells(lake_map, grid, route.cells, tmp_path / 'cells.png', 'cells')
    assert (tmp_path / 'cells.png').stat().st_size > 1000

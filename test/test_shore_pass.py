"""The shore pass: the rings of the covered water, the loops a route sails round them."""

from conftest import PAPER_LAKE_YAML
from lake_coverage import shore_pass
from lake_coverage.benchmark import suite
from lake_coverage.boat_model import BoatModel, pivot_pieces
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import reachable_from
from lake_coverage.sailing import _convex_corners, sail_route
from lake_coverage.shore_pass import pulled_points, shore_loops, shore_rings
import numpy as np
import pytest
from test_sailing import lake


def grid(rows):
    """Return bool [y, x] from strings, the top row first: '.' covered, '#' not."""
    return np.array([[ch == '.' for ch in row] for row in reversed(rows)])


def as_cycle(cells):
    """Return a ring's cells turned to start at its least cell, for comparing cycles."""
    cells = [tuple(cell) for cell in np.asarray(cells).tolist()]
    first = cells.index(min(cells))
    return cells[first:] + cells[:first]


LAKE_WITH_ISLAND = grid(['######',
                         '#....#',
                         '#.#..#',
                         '#....#',
                         '######'])


def test_the_rings_are_the_cells_along_the_shores_with_the_water_on_the_left():
    outer, island = shore_rings(LAKE_WITH_ISLAND)
    # Anticlockwise round the outer shore; every cell but the one in the middle of the water.
    assert as_cycle(outer) == [(1, 1), (2, 1), (3, 1), (4, 1), (4, 2), (4, 3), (3, 3), (2, 3),
                               (1, 3), (1, 2)]
    # Clockwise round the island of one cell at (2, 2): the four cells beside it.
    assert as_cycle(island) == [(1, 2), (2, 3), (3, 2), (2, 1)]


def test_a_route_sails_each_ring_right_round_where_it_first_meets_it():
    covered = grid(['#######',
                    '#.....#',
                    '#.....#',
                    '#..#..#',
                    '#.....#',
                    '#.....#',
                    '#######'])
    route = [(x, 1) for x in range(1, 6)] + [(x, 2) for x in range(5, 0, -1)] + \
        [(1, 3), (2, 3), (4, 3), (5, 3)] + [(x, 4) for x in range(5, 0, -1)] + \
        [(x, 5) for x in range(1, 6)]
    (outer_at, outer), (island_at, island) = shore_loops(np.array(route), covered)
    # The route starts on the outer shore, and first meets the island's at (3, 2).
    assert outer_at == 0 and route[island_at] == (3, 2) and island_at == 7
    assert outer.tolist() == [[1, 1], [2, 1], [3, 1], [4, 1], [5, 1], [5, 2], [5, 3], [5, 4],
                              [5, 5], [4, 5], [3, 5], [2, 5], [1, 5], [1, 4], [1, 3], [1, 2],
                              [1, 1]]
    assert island.tolist() == [[3, 2], [2, 3], [3, 4], [4, 3], [3, 2]]


def test_a_ring_that_touches_itself_at_a_corner_is_sailed_round_the_corner():
    # The water of (2, 3) and (3, 2) touches at a corner between two land cells; it is joined
    # round by (4, 3).
    covered = grid(['######',
                    '#....#',
                    '#..#.#',
                    '###..#',
                    '###..#',
                    '######'])
    loops = shore_loops(np.array([(1, 4)]), covered)
    (at, loop), = loops
    assert at == 0
    steps = np.diff(loop, axis=0)
    assert np.abs(steps).max() == 1
    # No diagonal step slips between two cells that are not covered.
    for (x0, y0), (x1, y1) in zip(loop[:-1].tolist(), loop[1:].tolist()):
        if x0 != x1 and y0 != y1:
            assert covered[y0, x1] or covered[y1, x0]
    # Every cell beside land is on it.
    assert {(2, 3), (3, 2), (4, 3), (4, 1), (3, 1), (1, 3)} <= {tuple(c) for c in loop.tolist()}


def test_after_a_replan_only_the_rings_the_boat_has_not_met_get_a_loop():
    covered = grid(['#########',
                    '#.......#',
                    '#.......#',
                    '#.......#',
                    '#.....#.#',
                    '#.......#',
                    '#########'])
    # The rest of a route over the three bottom rows, which meets the island's ring at (6, 1).
    rest = np.array([(x, 1) for x in range(1, 8)] + [(x, 2) for x in range(7, 0, -1)]
                    + [(x, 3) for x in range(1, 8)])
    assert [len(loop) for _, loop in shore_loops(rest, covered)] == [21, 5]
    # The boat has visited the two top rows: it met the outer ring there, not the island's.
    visited = np.zeros_like(covered)
    visited[4:6] = covered[4:6]
    (at, island), = shore_loops(rest, covered, visited)
    assert rest[at].tolist() == [6, 1] and len(island) == 5
    # Once it has visited one cell of the island's ring, that ring has none either.
    visited[3, 6] = True
    assert shore_loops(rest, covered, visited) == []


def test_a_route_that_never_meets_a_ring_has_no_loop_round_it():
    assert shore_loops(np.array([(2, 2)]), grid(['.....'] * 5)) == []


def every_leg(starts, ends):
    return np.ones(len(starts), dtype=bool)


def no_leg(starts, ends):
    return np.zeros(len(starts), dtype=bool)


def test_points_in_a_line_are_one_leg():
    points = np.column_stack([np.arange(100.0), 2.0 * np.arange(100.0)])
    assert pulled_points(points, every_leg, 0.1).tolist() == [0, 99]


def test_a_staircase_is_sailed_as_its_slope_within_the_tolerance():
    # Cell centres of a staircase: up one, right one, 20 times.
    steps = [(0.0, 0.0)]
    for _ in range(20):
        x, y = steps[-1]
        steps += [(x, y + 1.0), (x + 1.0, y + 1.0)]
    points = np.array(steps)
    # Its upper corners are 1 / sqrt 2 off the line through the lower ones: within 0.75, one
    # leg does.
    assert pulled_points(points, every_leg, 0.75).tolist() == [0, 40]
    # Within 0.5, legs of slopes 2 and 1/2 by turns, each over three points (their corners are
    # 1 / sqrt 5 off them); the last one left is a step of its own.
    assert pulled_points(points, every_leg, 0.5).tolist() == list(range(0, 40, 3)) + [40]


def test_legs_that_are_refused_keep_the_polylines_own_points():
    points = np.column_stack([np.arange(10.0), np.zeros(10)])
    assert pulled_points(points, no_leg, 1.0).tolist() == list(range(10))


def test_a_refused_leg_is_left_out_and_a_shorter_one_kept():
    points = np.column_stack([np.arange(10.0), np.zeros(10)])

    def shorter_than_four(starts, ends):
        return np.hypot(*(ends - starts).T) < 4.0
    # Legs of three points in a line, then merged into legs the check accepts: none is.
    assert pulled_points(points, shorter_than_four, 1.0).tolist() == [0, 3, 6, 9]


def test_the_chains_made_ahead_give_the_points_of_one_chain_in_fewer_checks(monkeypatch):
    # A ragged shore of 3,000 cell centres, and a check that refuses a leg by where it runs,
    # as the land would: so a step depends on the one before.
    rng = np.random.default_rng(7)
    turns = rng.choice([0, 1, 3], size=3000, p=[0.6, 0.2, 0.2])
    headings = np.cumsum(turns) % 4
    steps = np.array([(1, 0), (0, 1), (-1, 0), (0, -1)], dtype=np.float64)[headings]
    points = np.cumsum(steps, axis=0)

    def refuses_some(starts, ends):
        calls.append(len(starts))
        middle = np.floor((starts + ends) / 2.0)
        return (middle[:, 0] * 7 + middle[:, 1] * 3) % 5 != 0

    results = {}
    for stretch in (10 ** 6, 64, 7):
        monkeypatch.setattr(shore_pass, 'PULL_STRETCH', stretch)
        calls = []
        results[stretch] = (pulled_points(points, refuses_some, 0.5).tolist(), len(calls))
    alone, alone_calls = results[10 ** 6]
    # One chain alone: a check per step, and every kept point after the first is a step's.
    assert alone_calls >= len(alone) - 1
    assert 1000 < len(alone) < 3000
    for stretch in (64, 7):
        kept, checks = results[stretch]
        assert kept == alone
        assert checks < alone_calls / 4


@pytest.mark.parametrize('name', ['paper', 'pond-50', 'islands-100'])
def test_the_shore_pass_sweeps_more_and_keeps_the_clearance(name):
    lake_map = dict(suite(quick=True, paper_map=PAPER_LAKE_YAML))[name]()
    route = plan_coverage(lake_map)
    without = sail_route(route, lake_map, BoatModel())
    sailed = sail_route(route, lake_map, BoatModel(), shore_pass=True)
    assert sailed.too_close_m == 0.0 and sailed.lowest_clearance_m >= sailed.clearance_m - 1e-9
    assert sailed.swept_m2 > without.swept_m2
    assert sailed.swept_m2 <= sailed.tool_reach_m2 + 1e-6
    rings = shore_rings(reachable_from(route.grid.navigable, route.start))
    assert without.shore_loops == 0 and sailed.shore_loops == len(rings) > 0
    assert sailed.estimated_time_s > without.estimated_time_s
    # It starts and ends where the route does, and sails each ring's cells.
    assert np.allclose(sailed.poses[[0, -1], :2], without.poses[[0, -1], :2])
    assert sailed.revisits - without.revisits >= sum(len(ring) for ring in rings) - \
        np.count_nonzero(route.grid.navigable)
    assert sailed.boat_coverage >= without.boat_coverage


def test_a_boat_with_a_margin_sails_the_shore_pass_off_land():
    lake_map = lake(['#' * 14] + ['#' + '.' * 12 + '#'] * 4
                    + ['#' + '.' * 5 + '##' + '.' * 5 + '#'] * 2
                    + ['#' + '.' * 12 + '#'] * 4 + ['#' * 14])
    route = plan_coverage(lake_map, boat=BoatGeometry(1.0, 1.0, 0.25))
    sailed = sail_route(route, lake_map, BoatModel(turn_radius_m=0.5), shore_pass=True)
    assert sailed.shore_loops == 2
    assert sailed.too_close_m == 0.0 and sailed.lowest_clearance_m >= 0.75 - 1e-9


def test_a_boat_that_can_pivot_pivots_on_the_shore_pass_convex_corners_and_sweeps_them():
    # A 6 m x 4 m lake of open water, its map edge the shore; the route starts in the corner
    # cell (0, 3), where the pass begins and ends.
    lake_map = lake(['......'] * 4)
    route = plan_coverage(lake_map)
    assert tuple(route.start) == (0, 3)
    pivoting = sail_route(route, lake_map, BoatModel(), shore_pass=True)
    curving = sail_route(route, lake_map, BoatModel(can_pivot=False), shore_pass=True)
    # The pass pivots on the other three corners of the water; the fourth pivot is where it
    # comes back to the start and turns onto the first lane, a reversal no curve fits.
    assert (pivoting.shore_corner_pivots, pivoting.pivots, pivoting.fillets) == (3, 4, 6)
    assert (curving.shore_corner_pivots, curving.pivots, curving.fillets) == (0, 0, 9)
    corners = pivoting.poses[pivot_pieces(pivoting.poses), :2]
    assert corners.tolist() == [[0.5, 0.5], [5.5, 0.5], [5.5, 3.5], [0.5, 3.5]]
    # On curves the tool leaves 0.63 m2 the tool can reach at the corners; pivoting, 0.005.
    assert pivoting.tool_reach_m2 == curving.tool_reach_m2
    assert curving.tool_reach_m2 - curving.swept_m2 == pytest.approx(0.6337, abs=1e-4)
    assert pivoting.tool_reach_m2 - pivoting.swept_m2 == pytest.approx(0.0049, abs=1e-4)
    assert pivoting.too_close_m == curving.too_close_m == 0.0
    assert pivoting.report()['shore_corner_pivots'] == 3


def test_the_convex_corners_are_the_left_turns_of_45_degrees_or_more():
    def turning(degrees):
        """Return a polyline of unit legs from heading 0 turning ``degrees`` at its corners."""
        headings = np.radians(np.cumsum([0.0, *degrees]))
        legs = np.column_stack([np.cos(headings), np.sin(headings)])
        return np.vstack([[0.0, 0.0], np.cumsum(legs, axis=0)])
    # Left by 90, right by 90, left by 45, left by 44, right by 135: the ends are no corners.
    corners = turning([90.0, -90.0, 45.0, 44.0, -135.0])
    assert _convex_corners(corners).tolist() == [False, True, False, True, False, False, False]
    assert _convex_corners(corners[:2]).tolist() == [False, False]

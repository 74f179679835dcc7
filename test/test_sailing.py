"""The sailed path: turns within the radius, exact clearance along the path, the swept area."""

import math
import sys

from conftest import example_count, PAPER_LAKE_YAML, record_reliability, REPOSITORY
from hypothesis import given, settings, strategies as st
from lake_coverage.boat_model import BoatModel, estimated_time_s, piece_lengths_and_turns
from lake_coverage.coverage_grid import build_coverage_grid
from lake_coverage.errors import PlanningInputError
from lake_coverage.maps import LakeMap, load_map
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.route import CoverageRoute, measure_route, measure_sweep
from lake_coverage.sailing import (
    _dubins, _fillets, dubins_poses, LandClearance, longest_dubins_m, on_navigable_cells,
    outer_sectors_unswept, sail_route, smooth_route, sweepable_water, tool_reach)
from lake_coverage.shore import shore_segments
import numpy as np
import pytest
import shapely
from test_coverage_grid import boats_on_lakes


def lake(rows):
    """Return a LakeMap of 1 m cells from strings, the top row first; '.' water, '#' land."""
    land = np.array([[ch == '#' for ch in row] for row in reversed(rows)])
    return LakeMap(np.where(land, 100, 0).astype(np.int8), 1.0)


def route_of(lake_map, cells, connectivity=8):
    """Return a CoverageRoute over the map's own grid that sails ``cells`` as given."""
    grid = build_coverage_grid(lake_map)
    cells = np.array(cells, dtype=np.int64)
    metrics = measure_route(cells, grid.navigable, 1.0)
    return CoverageRoute('by hand', tuple(cells[0]), connectivity, cells, metrics,
                         np.zeros((0, 2), dtype=np.int64), grid, measure_sweep(metrics, grid))


TWO_LANES = lake(['........',
                  '........'])
U_TURN = [(x, 1) for x in range(8)] + [(x, 0) for x in range(7, -1, -1)]


def test_a_u_turn_between_lanes_one_tool_apart_is_a_half_circle():
    # A boat that cannot pivot: one that can pivots here instead (the test below).
    sailed = sail_route(route_of(TWO_LANES, U_TURN), TWO_LANES, BoatModel(can_pivot=False))
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots) == (2, 0, 0)
    assert 0.5 <= sailed.tightest_radius_m <= 0.51
    # Straight to x = 7, a half circle of radius 0.5 round (7, 1), straight back.
    assert sailed.poses[0].tolist() == [0.5, 1.5, 0.0]
    assert sailed.poses[1].tolist() == pytest.approx([7.0, 1.5, 0.0])
    assert sailed.poses[-2, :2].tolist() == pytest.approx([7.0, 0.5])
    assert sailed.poses[-1, :2].tolist() == pytest.approx([0.5, 0.5])
    assert np.cos(sailed.poses[-2:, 2]) == pytest.approx([-1.0, -1.0])
    arc = sailed.poses[1:-1]
    # Its polyline is tangent to the circle: no nearer the centre than 0.5 m, its corners a
    # little farther, and at most a quarter of the tool apart.
    assert shapely.distance(shapely.Point(7.0, 1.0), shapely.LineString(arc[:, :2])) == \
        pytest.approx(0.5)
    assert np.all(np.hypot(arc[:, 0] - 7.0, arc[:, 1] - 1.0) <= 0.52)
    assert np.max(np.hypot(*np.diff(arc[:, :2], axis=0).T)) <= 0.25 + 1e-9
    # 13 m straight at 1.5 m/s; 180 degrees at 30 deg/s, since 0.5 m x 30 deg/s < 1.5 m/s.
    assert sailed.estimated_time_s == pytest.approx(13.0 / 1.5 + 6.0)
    assert sailed.turning_deg == pytest.approx(180.0)
    # Of those 6 s the arc's own length at cruise speed is not lost to the turn.
    arc_m = np.hypot(*np.diff(sailed.poses[1:-1, :2], axis=0).T).sum()
    assert sailed.turning_time_s == pytest.approx(6.0 - arc_m / 1.5)
    # The lanes keep 0.5 m from the map's edge, and so does the top of the half circle.
    assert sailed.lowest_clearance_m == pytest.approx(0.5)
    assert sailed.too_close_m == 0.0
    assert sailed.time_floor_s == pytest.approx(16.0 / 1.5)
    # The boat node, counting the cells on the path, enters all 16 once.
    assert (sailed.boat_coverage, sailed.boat_repetition_rate) == (1.0, 0.0)


def test_a_boat_that_cannot_pivot_begins_a_tight_u_turn_before_the_lane_end():
    # Lanes 1 m apart, a radius of 1 m, and the map's edge half a metre beyond the lanes' ends:
    # no curve from the corners fits, so a boat that may pivots twice at x = 9.5.
    pond = lake(['..........'] * 4)
    cells = [(x, 2) for x in range(10)] + [(x, 1) for x in range(9, -1, -1)]
    route = route_of(pond, cells)
    pivoting = sail_route(route, pond, BoatModel(turn_radius_m=1.0))
    assert (pivoting.fillets, pivoting.dubins_turns, pivoting.cut_turns, pivoting.pivots) == \
        (0, 0, 0, 2)
    sailed = sail_route(route, pond, BoatModel(turn_radius_m=1.0, can_pivot=False))
    assert (sailed.fillets, sailed.dubins_turns, sailed.cut_turns, sailed.pivots) == (0, 1, 1, 0)
    # No curve whose cuts are both at most 2.25 m keeps 0.5 m from the edge.  Of those with a
    # cut of 2.5 m (ten steps of the path's quarter metre), the least in all begins 2.25 m and
    # ends 2.5 m short of the lane ends, and comes within 0.07 m of the clearance's limit.
    assert sailed.poses[1].tolist() == pytest.approx([7.25, 2.5, 0.0])
    assert sailed.poses[-2, :2].tolist() == pytest.approx([7.0, 1.5])
    assert math.cos(sailed.poses[-2, 2]) == pytest.approx(-1.0)
    assert 9.43 < sailed.poses[:, 0].max() <= 9.5
    lengths, turns = piece_lengths_and_turns(sailed.poses)
    assert np.all(lengths > 0)
    assert sailed.tightest_radius_m >= 1.0 - 1e-9
    assert sailed.lowest_clearance_m == pytest.approx(0.5)
    assert sailed.too_close_m == 0.0
    # It still enters the cells of the lane ends it cuts short (the 20 of the two lanes), and
    # its bulb one cell of the row below: 21 of the 40 cells.
    assert (pivoting.boat_coverage, sailed.boat_coverage) == (0.5, 0.525)
    assert sailed.estimated_time_s == pytest.approx(
        np.maximum(lengths / 1.5, turns / math.radians(30.0)).sum())


def test_the_path_goes_on_to_its_end_cells_edges_where_the_clearance_leaves_room():
    # One lane of six cells in the middle of open water: each end goes on half a tool width
    # (less a micrometre), so the tool sweeps the whole of both end cells.
    water = lake(['........',
                  '........',
                  '........'])
    lane = [(x, 1) for x in range(1, 7)]
    sailed = sail_route(route_of(water, lane), water, BoatModel())
    assert sailed.poses[:, :2] == pytest.approx(np.array([[1.0, 1.5], [7.0, 1.5]]), abs=2e-6)
    assert sailed.poses[0, 0] > 1.0 and sailed.poses[-1, 0] < 7.0  # in the end cells
    assert sailed.swept_m2 == pytest.approx(6.0, abs=1e-5)
    assert sailed.estimated_time_s == pytest.approx(6.0 / 1.5, abs=1e-5)
    assert (sailed.boat_coverage, sailed.boat_repetition_rate) == (6 / 24, 0.0)
    # A replanned rest starts on the boat's cell, swept already: only its end goes on.
    rest = sail_route(route_of(water, lane), water, BoatModel(),
                      visited=np.zeros((3, 8), dtype=bool))
    assert rest.poses[0, :2].tolist() == [1.5, 1.5] and rest.poses[-1, 0] > 6.99
    assert rest.swept_m2 == pytest.approx(5.5, abs=1e-5)
    # Beside land the lane ends exactly the clearance from it, with no room to go on.
    shore = lake(['........',
                  '#......#',
                  '........'])
    sailed = sail_route(route_of(shore, lane), shore, BoatModel())
    assert sailed.poses[:, :2].tolist() == [[1.5, 1.5], [6.5, 1.5]]
    assert sailed.swept_m2 == pytest.approx(5.0)


def test_a_boat_that_can_pivot_pivots_where_a_half_circle_leaves_the_lane_ends_corners():
    route = route_of(TWO_LANES, U_TURN)
    curving = sail_route(route, TWO_LANES, BoatModel(can_pivot=False))
    sailed = sail_route(route, TWO_LANES, BoatModel())
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots, sailed.sweeping_pivots) == \
        (0, 0, 2, 2)
    assert sailed.report()['sweeping_pivots'] == 2 and curving.sweeping_pivots == 0
    # To the lane's end at x = 7.5, a quarter turn on the spot, one cell down, another, back.
    assert sailed.poses[:, :2].ravel().tolist() == pytest.approx(
        [0.5, 1.5, 7.5, 1.5, 7.5, 1.5, 7.5, 0.5, 7.5, 0.5, 0.5, 0.5])
    assert np.cos(sailed.poses[:, 2]) == pytest.approx([1.0, 1.0, 0.0, 0.0, -1.0, -1.0])
    assert np.sin(sailed.poses[:, 2]) == pytest.approx([0.0, 0.0, -1.0, -1.0, 0.0, 0.0])
    # The tool sweeps both lanes from x = 0.5 to 7.5, the half cell between the two corners
    # beyond them, and the quarter circles the tool's outer half turns through at each (drawn
    # as 26 pieces: 1.3e-4 m2 short of a circle's).  The half circle sweeps the half disc of
    # radius 1 round (7, 1) beyond x = 7: 0.32 m2 less.
    assert sailed.swept_m2 == pytest.approx(14.5 + math.pi / 8, abs=3e-4)
    assert sailed.swept_m2 - curving.swept_m2 == pytest.approx(1.5 - 3 * math.pi / 8, abs=0.01)
    # 15 m straight and two quarter turns at 30 deg/s: 1.33 s more than the half circle.
    assert sailed.estimated_time_s == pytest.approx(15.0 / 1.5 + 6.0)
    assert curving.estimated_time_s == pytest.approx(13.0 / 1.5 + 6.0)


def test_the_outer_sector_of_a_corner_is_what_nothing_else_on_the_path_sweeps():
    corners = np.array([[7.5, 1.5], [7.5, 0.5]])
    headings_in, turns = np.array([0.0, -math.pi / 2]), np.array([-math.pi / 2, -math.pi / 2])
    route = route_of(TWO_LANES, U_TURN)
    # A path that does not come near: all of each quarter circle of radius 0.5.
    far = np.array([[0.5, 5.0, 0.0], [3.0, 5.0, 0.0]])
    assert outer_sectors_unswept(corners, headings_in, turns, far, 1.0).tolist() == \
        pytest.approx([math.pi / 16] * 2)
    # The tool on the half circle reaches 1 m from (7, 1): of each sector's 12 points, the 4
    # on its inner ring, 0.20 m from the corner, and none of the 8 at 0.35 and 0.46 m.  The
    # pivots leave none.
    curving = sail_route(route, TWO_LANES, BoatModel(can_pivot=False))
    assert outer_sectors_unswept(corners, headings_in, turns, curving.poses, 1.0).tolist() == \
        pytest.approx([math.pi / 16 * 8 / 12] * 2)
    pivoting = sail_route(route, TWO_LANES, BoatModel())
    assert outer_sectors_unswept(corners, headings_in, turns, pivoting.poses, 1.0).tolist() == \
        [0.0, 0.0]


def test_the_picture_draws_the_sailed_path_on_the_routes_cells_with_its_pivots(tmp_path):
    from lake_coverage.render import draw_route, sailed_in_cells
    route = route_of(TWO_LANES, U_TURN)
    sailed = sail_route(route, TWO_LANES, BoatModel(turn_radius_m=0.0))
    points, pivots = sailed_in_cells(sailed.poses, route.grid.lake_map)
    # Cell (x, y)'s centre is plotted at (x, y): the lanes run along y = 1 and y = 0, and the
    # boat pivots twice on each of the two corners at x = 7.
    assert points[[0, -1]].tolist() == [[0.0, 1.0], [0.0, 0.0]]
    assert pivots.tolist() == [[7.0, 1.0], [7.0, 0.0]]
    # On a map whose grid is turned, the points are the grid's, not the map frame's.
    turned = LakeMap(TWO_LANES.occupancy, 2.0, (10.0, -4.0, math.pi / 2))
    on_turned = sail_route(route_of(turned, U_TURN), turned, BoatModel(turn_radius_m=0.0))
    assert sailed_in_cells(on_turned.poses, turned)[0] == pytest.approx(points)
    draw_route(route.grid.lake_map, route.cells, tmp_path / 'route.png', 'U-turn',
               sailed=sailed.poses)
    assert (tmp_path / 'route.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_the_unmeasured_path_is_the_measured_one():
    demo = load_map(PAPER_LAKE_YAML.parent / 'demo_lake.yaml')
    route = plan_coverage(demo)
    for model in (BoatModel(), BoatModel(turn_radius_m=0.0), BoatModel(current_mps=0.5)):
        assert np.array_equal(smooth_route(route, demo, model).poses,
                              sail_route(route, demo, model).poses)


def test_radius_zero_pivots_on_the_corners_of_the_route():
    sailed = sail_route(route_of(TWO_LANES, U_TURN), TWO_LANES, BoatModel(turn_radius_m=0.0))
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots) == (0, 0, 2)
    assert sailed.poses[:, :2].tolist() == [
        [0.5, 1.5], [7.5, 1.5], [7.5, 1.5], [7.5, 0.5], [7.5, 0.5], [0.5, 0.5]]
    assert sailed.estimated_time_s == pytest.approx(15.0 / 1.5 + 6.0)
    assert sailed.length_m == pytest.approx(15.0)
    assert sailed.tightest_radius_m is None


def test_a_reversal_with_no_room_for_a_bulb_pivots():
    corridor = lake(['......'])
    cells = [(x, 0) for x in range(6)] + [(x, 0) for x in range(4, -1, -1)]
    sailed = sail_route(route_of(corridor, cells), corridor, BoatModel())
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots) == (0, 0, 1)
    # A bulb would take longer too, but none fits: the pivot is not one chosen for its time.
    assert sailed.quicker_pivots == 0
    assert sailed.lowest_clearance_m == pytest.approx(0.5)


def test_a_reversal_in_open_water_is_a_bulb_turn_within_the_radius():
    open_water = lake(['.' * 12] * 7)
    cells = [(x, 3) for x in range(7)] + [(x, 3) for x in range(5, -1, -1)]
    no_pivot = BoatModel(turn_radius_m=1.0, can_pivot=False)
    sailed = sail_route(route_of(open_water, cells), open_water, no_pivot)
    assert (sailed.fillets, sailed.dubins_turns, sailed.cut_turns, sailed.pivots) == \
        (0, 1, 0, 0)
    assert sailed.tightest_radius_m >= 1.0 - 1e-9
    assert sailed.too_close_m == 0.0
    # The bulb turns 180 degrees and twice the angle it swings out by, at the yaw rate.
    assert sailed.turning_deg > 180.0 + 1.0


def test_a_boat_that_can_pivot_pivots_where_the_bulb_turn_would_take_longer():
    # The reversal of the test above: a pivot turns its 180 degrees in pi / yaw rate = 6 s;
    # the bulb turns more at the same yaw rate (a radius of 1 m x 30 deg/s < 1.5 m/s).
    open_water = lake(['.' * 12] * 7)
    cells = [(x, 3) for x in range(7)] + [(x, 3) for x in range(5, -1, -1)]
    route = route_of(open_water, cells)
    bulb = sail_route(route, open_water, BoatModel(turn_radius_m=1.0, can_pivot=False))
    sailed = sail_route(route, open_water, BoatModel(turn_radius_m=1.0))
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots, sailed.quicker_pivots) == \
        (0, 0, 1, 1)
    # Out 6 m to x = 6.5 and back 6 m to x = 0.5, at 1.5 m/s, and the pivot.
    assert sailed.estimated_time_s == pytest.approx(12.0 / 1.5 + 6.0)
    assert bulb.estimated_time_s > sailed.estimated_time_s + 1.0
    assert sailed.report()['quicker_pivots'] == 1
    assert bulb.quicker_pivots == 0


def test_a_reversal_and_the_corner_a_long_leg_after_it_are_turned_apart():
    # Out along y = 3.5, back 6 m along the same line, then up: a bulb at the reversal, the
    # leg sailed along its own line, a fillet at the corner.  One Dubins curve from the
    # reversal to that corner would sail beside the leg and leave it unswept.
    open_water = lake(['.' * 14] * 9)
    cells = [(x, 3) for x in range(10)] + [(x, 3) for x in range(8, 2, -1)] + \
        [(3, y) for y in range(4, 8)]
    sailed = sail_route(route_of(open_water, cells), open_water,
                        BoatModel(turn_radius_m=1.0, can_pivot=False))
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots) == (1, 1, 0)
    # The leg is one straight piece: from the bulb's end to the fillet's start.
    points = sailed.poses[:, :2].round(9).tolist()
    assert [9.5, 3.5] in points
    after_bulb = len(points) - 1 - points[::-1].index([9.5, 3.5])
    assert points[after_bulb + 1] == [4.5, 3.5]


def test_the_tool_reaches_all_but_the_corners_its_centre_keeps_off():
    # 3 x 3 m of water, hull and tool 1 m: the centre keeps to [0.5, 2.5]^2, and the tool
    # reaches 0.5 m beyond it, so each corner loses a square of 0.25 m2 less a quarter disc.
    pond = lake(['...'] * 3)
    water = sweepable_water(np.ones((3, 3), dtype=bool), (0, 0), 1.0)
    exact = 9.0 - 4 * (0.25 - math.pi / 16)
    reach = tool_reach(water, pond, 0.5, 1.0).area
    assert exact - 1e-9 <= reach <= exact + 0.01
    # A channel exactly the hull wide keeps its centre line: all of it but its four corners.
    channel = lake(['.....'])
    water = sweepable_water(np.ones((1, 5), dtype=bool), (0, 0), 1.0)
    exact = 5.0 - 4 * (0.25 - math.pi / 16)
    assert exact - 1e-9 <= tool_reach(water, channel, 0.5, 1.0).area <= exact + 0.01
    # With no clearance every point of the water is a centre the boat may be at.
    assert tool_reach(water, channel, 0.0, 1.0).area == pytest.approx(5.0)


def test_a_corner_before_a_pocket_is_a_fillet_though_the_pocket_pivots():
    # Down a channel, left into a one-cell pocket, back out to the right: no curve turns the
    # corner and the pocket's reversal as one, and none fits in the pocket; the corner alone
    # still takes a fillet (round the land corner, exactly at the clearance).
    pocket = lake(['##.###',
                   '##.###',
                   '#.....',
                   '######'])
    cells = [(2, 3), (2, 2), (2, 1), (1, 1), (2, 1), (3, 1), (4, 1), (5, 1)]
    sailed = sail_route(route_of(pocket, cells), pocket, BoatModel())
    assert (sailed.fillets, sailed.dubins_turns, sailed.pivots) == (1, 0, 1)
    assert sailed.too_close_m == 0.0


def test_a_diagonal_step_past_a_land_corner_is_sailed_round_it():
    corner = lake(['..',
                   '.#'])
    sailed = sail_route(route_of(corner, [(0, 0), (1, 1)]), corner, BoatModel(can_pivot=False))
    # The diagonal from (0.5, 0.5) to (1.5, 1.5) would touch the land square at (1, 1); the
    # path goes through cell (0, 1) instead, a quarter circle of radius 0.5 round that corner.
    assert sailed.corners_cleared == 1
    assert sailed.cells.tolist() == [[0, 0], [0, 1], [1, 1]]
    assert sailed.fillets == 1
    # A boat that can pivot turns on the spot there instead, to sweep the corner of the water
    # at the top left.
    pivoting = sail_route(route_of(corner, [(0, 0), (1, 1)]), corner, BoatModel())
    assert (pivoting.fillets, pivoting.pivots, pivoting.sweeping_pivots) == (0, 1, 1)
    assert pivoting.swept_m2 > sailed.swept_m2
    assert sailed.lowest_clearance_m == pytest.approx(0.5)
    assert sailed.too_close_m == 0.0
    assert (sailed.revisits, sailed.repetition_rate) == (0, 0.0)


def test_land_clearance_is_exact_along_a_segment():
    corner = lake(['..',
                   '.#'])
    land = LandClearance(corner.water, 1.0)
    # Through the land square's corner (1, 1): 0 m from land, and every point but the two ends
    # is closer than 0.5 m.
    assert land.segment_distances([[0.5, 0.5]], [[1.5, 1.5]]).tolist() == [0.0]
    assert land.too_close_m([[0.5, 0.5], [1.5, 1.5]], 0.5) == pytest.approx(math.sqrt(2), abs=1e-3)
    # Along the top row: 0.5 m from the map's top edge and from the square below.
    assert land.distances([[0.5, 1.5], [1.5, 1.5]]).tolist() == [0.5]
    assert land.clear([[0.5, 1.5], [1.5, 1.5]], 0.5)
    assert not land.clear([[0.5, 1.5], [1.5, 1.5]], 0.51)


def rock_land():
    """Return the LandClearance of a 5 m square lake with one land cell at (2..3, 2..3) m."""
    return LandClearance(lake(['.....',
                               '.....',
                               '..#..',
                               '.....',
                               '.....']).water, 1.0)


def test_land_clearance_sees_land_beside_a_piece_of_no_length():
    # A pivot's piece, and a polyline of one point: GEOS finds no land within any distance of
    # a line of no length, so these were clear at 0.3 m from the land square.
    land = rock_land()
    assert not land.clear([[2.5, 1.7]], 0.5)
    assert not land.clear([[2.5, 1.7], [2.5, 1.7]], 0.5)
    assert land.clear([[2.5, 1.2]], 0.5)
    assert land.segments_within([[2.5, 1.7], [0.5, 0.5]], [[2.5, 1.7], [4.5, 0.5]],
                                0.5).tolist() == [True, False]
    assert land.distances([[2.5, 1.7], [2.5, 1.7]]) == pytest.approx([0.3])
    assert land.distances([[2.5, 1.7], [2.5, 1.7]], within_m=0.5) == pytest.approx([0.3])


def test_land_clearance_within_a_distance_is_exact_near_land_and_inf_beyond():
    land = rock_land()
    # A lane 0.3 m below the rock, a pivot on it, and one 1.5 m below it, 0.5 m from the
    # map's bottom edge.
    path = [[0.5, 1.7], [4.5, 1.7], [4.5, 1.7], [4.5, 0.5], [0.5, 0.5]]
    assert land.distances(path).tolist() == pytest.approx([0.3, 0.5, 0.5, 0.5])
    assert land.distances(path, within_m=0.4).tolist() == pytest.approx(
        [0.3, math.inf, math.inf, math.inf])
    assert land.lowest_distance(path, 0.4) == pytest.approx(0.3)
    # A guess below the lowest: every piece is measured.
    assert land.lowest_distance(path, 0.1) == pytest.approx(0.3)


def test_a_shoreline_that_repeats_a_vertex_has_a_point_there_that_queries_find():
    shore = shapely.Polygon([(0, 0), (4, 0), (4, 0), (4, 3), (0, 3)])
    segments = shore_segments(shore)
    assert shapely.get_type_id(segments).tolist() == [
        shapely.GeometryType.LINESTRING, shapely.GeometryType.POINT,
        shapely.GeometryType.LINESTRING, shapely.GeometryType.LINESTRING,
        shapely.GeometryType.LINESTRING]
    near = shapely.STRtree(segments).query(shapely.Point(4.2, -0.1), predicate='dwithin',
                                           distance=0.5)
    assert sorted(near.tolist()) == [0, 1, 2]


def test_the_swept_area_of_a_straight_lane_is_its_rectangle():
    corridor = lake(['......'])
    cells = [(x, 0) for x in range(6)]
    sailed = sail_route(route_of(corridor, cells), corridor, BoatModel())
    # From centre to centre: 5 m of the 6 m lane, the tool 1 m wide.
    assert sailed.swept_m2 == pytest.approx(5.0)
    assert sailed.sweepable_m2 == pytest.approx(6.0)
    assert sailed.swept_twice_m2 == pytest.approx(0.0)


def test_a_pivot_sweeps_the_two_sectors_its_halves_turn_through():
    corridor = lake(['......'])
    cells = [(x, 0) for x in range(6)] + [(x, 0) for x in range(4, -1, -1)]
    sailed = sail_route(route_of(corridor, cells), corridor, BoatModel(turn_radius_m=0.0))
    # Out and back over the same 5 m x 1 m, and on the spot at (5.5, 0.5) a whole disc of
    # radius 0.5 (two half discs), which fits in the corridor: its half beyond x = 5.5 is new.
    assert sailed.swept_m2 == pytest.approx(5.0 + math.pi / 8, abs=1e-3)
    # Swept with multiplicity: 5 + pi / 4 + 5, less the 5 + pi / 8 swept at all.
    assert sailed.swept_twice_m2 == pytest.approx(5.0 + math.pi / 8, abs=1e-3)


def test_the_json_path_is_in_the_map_frame_with_headings():
    rotated = LakeMap(TWO_LANES.occupancy, 2.0, (10.0, -4.0, math.pi / 2))
    sailed = sail_route(route_of(rotated, U_TURN), rotated, BoatModel(turn_radius_m=0.0))
    path = sailed.as_dict()
    assert path['frame'] == 'map'
    # Cell (0, 1) centre (0.5, 1.5) cells = (1, 3) m, rotated by 90 degrees from (10, -4).
    assert path['points'][0] == pytest.approx([10.0 - 3.0, -4.0 + 1.0, math.pi / 2])


def test_a_bad_model_is_refused_before_anything_is_sailed():
    with pytest.raises(PlanningInputError, match='yaw rate'):
        sail_route(route_of(TWO_LANES, U_TURN), TWO_LANES, BoatModel(yaw_rate_dps=0.0))


def land_distance(points, water, resolution):
    """Brute force: the distance from each point to every land square and to the map's edge."""
    height, width = water.shape
    rows, columns = np.nonzero(~water)
    x, y = points[:, :1], points[:, 1:2]
    dx = np.maximum(np.maximum(columns * resolution - x, x - (columns + 1) * resolution), 0.0)
    dy = np.maximum(np.maximum(rows * resolution - y, y - (rows + 1) * resolution), 0.0)
    squares = np.hypot(dx, dy).min(axis=1) if len(rows) else np.full(len(points), np.inf)
    edge = np.minimum.reduce([points[:, 0], points[:, 1], width * resolution - points[:, 0],
                              height * resolution - points[:, 1]])
    return np.minimum(squares, edge)


def dense_samples(poses, spacing):
    """Points along the polyline of ``poses`` at most ``spacing`` apart, the ends included."""
    points = [poses[:1, :2]]
    for start, end in zip(poses[:-1, :2], poses[1:, :2]):
        count = max(1, math.ceil(np.hypot(*(end - start)) / spacing))
        fractions = np.arange(1, count + 1)[:, None] / count
        points.append(start + fractions * (end - start))
    return np.concatenate(points)


@st.composite
def sailing_boats_on_lakes(draw):
    """Draw a random lake and boat of test_coverage_grid, a boat model, a shore pass."""
    lake_map, boat = draw(boats_on_lakes())
    radius = draw(st.sampled_from([None, 0.0, 0.5, 1.0, 3.0]))
    tool_width = boat.resolved(lake_map.resolution).tool_width_m
    current = draw(st.sampled_from([0.0, 0.0, 0.3, 1.0]))
    # A boat with a radius may or may not pivot where no curve fits; one without must.
    can_pivot = True if radius == 0.0 else draw(st.booleans())
    model = BoatModel(turn_radius_m=None if radius is None else radius * tool_width,
                      current_mps=current, can_pivot=can_pivot)
    return lake_map, boat, model, draw(st.booleans())


@settings(max_examples=example_count(150))
@given(case=sailing_boats_on_lakes())
def test_sailed_paths_turn_within_the_radius_and_measure_their_clearance_exactly(case):
    lake_map, boat, model, shore_pass = case
    try:
        route = plan_coverage(lake_map, DEFAULT_PLANNER, boat=boat)
    except PlanningInputError:
        return  # no sweepable water for this boat: test_coverage_grid covers the refusal
    sailed = sail_route(route, lake_map, model, shore_pass)
    # The path's radius: the boat's, widened for the current it must be held in.
    radius = sailed.model.turn_radius_m * (1 + model.current_mps / model.speed_mps) ** 2
    lengths, turns = piece_lengths_and_turns(sailed.poses)
    # Every piece that turns while moving is an arc of at least that radius; every turn on the
    # spot is a counted pivot.
    curved = (lengths > 1e-9) & (turns > 1e-9)
    assert np.all(lengths[curved] / (2 * np.sin(turns[curved] / 2)) >= radius * (1 - 1e-6))
    assert np.count_nonzero((lengths <= 1e-9) & (turns > 1e-9)) == sailed.pivots
    # And no pose repeats the one before: every piece moves or turns.
    assert not ((lengths <= 1e-9) & (turns <= 1e-9)).any()
    # Turns cut short of a corner are Dubins turns, and only a boat that cannot pivot cuts.
    assert 0 <= sailed.cut_turns <= sailed.dubins_turns
    assert model.can_pivot is False or sailed.cut_turns == 0
    # The clearance against a brute-force distance at samples a tenth of a map cell apart:
    # the reported lowest is exact, so no sample is below it and the nearest is within half
    # the spacing above it (the distance changes by at most the distance moved).
    spacing = lake_map.resolution / 10.0
    sampled = land_distance(dense_samples(sailed.poses, spacing), lake_map.water,
                            lake_map.resolution)
    assert sampled.min() >= sailed.lowest_clearance_m - 1e-9
    assert sampled.min() <= sailed.lowest_clearance_m + spacing / 2 + 1e-9
    # Metres too close are of the path's length: a path of one pose has none, and only its
    # lowest clearance (checked above) says how near land it is.
    if len(sailed.poses) == 1:
        assert sailed.too_close_m == 0.0
    elif sailed.too_close_m == 0.0:
        assert sampled.min() >= sailed.clearance_m - 1e-9
    else:
        assert sampled.min() < sailed.clearance_m
    # The time is at least what the speed and the yaw rate allow, and sweeps no more than is.
    assert sailed.estimated_time_s >= sailed.length_m / model.speed_mps - 1e-9
    assert sailed.estimated_time_s >= sailed.turning_deg / model.yaw_rate_dps - 1e-9
    assert 0.0 <= sailed.swept_m2 <= sailed.sweepable_m2 + 1e-6
    # No path that keeps the clearance sweeps more than the tool can reach.
    assert sailed.tool_reach_m2 <= sailed.sweepable_m2 + 1e-6
    if sailed.too_close_m == 0.0:
        assert sailed.swept_m2 <= sailed.tool_reach_m2 + 1e-6
    assert sailed.sweepable_m2 == pytest.approx(route.sweep.sweepable_m2)
    # It starts and ends in the route's first and last cells: on their centres, or on along
    # its heading toward their edges, by less than half the tool width.
    tool_width = route.grid.boat.tool_width_m
    centres = (route.cells[[0, -1]] + 0.5) * tool_width
    ends = sailed.poses[[0, -1]]
    offsets = ends[:, :2] - centres
    along = offsets[:, 0] * np.cos(ends[:, 2]) + offsets[:, 1] * np.sin(ends[:, 2])
    assert np.abs(offsets[:, 0] * np.sin(ends[:, 2]) - offsets[:, 1] * np.cos(ends[:, 2])) \
        == pytest.approx([0.0, 0.0], abs=1e-9)
    assert along[0] <= 1e-9 and along[1] >= -1e-9 and np.all(np.abs(along) < tool_width / 2)
    # A boat that can pivot is never slower than the same route pivoting at every corner: a
    # fillet never takes longer than the pivot it replaces, and a Dubins turn is kept only
    # where it is quicker (issue 11: no lake slower than today's route).
    if model.can_pivot and not shore_pass:
        pivoting = BoatModel(model.speed_mps, 0.0, model.yaw_rate_dps)
        pivoted = smooth_route(route, lake_map, pivoting).poses
        assert sailed.estimated_time_s <= estimated_time_s(pivoted, model) * (1 + 1e-9) + 1e-9
    record_reliability('random boats sailed on random lakes (hypothesis)', 1,
                       'turns within the radius or counted pivots, clearance measured exactly')


def test_the_paper_lake_sailed_by_the_default_boat_clears_five_land_corners():
    paper_lake = load_map(PAPER_LAKE_YAML)
    route = plan_coverage(paper_lake)
    sailed = sail_route(route, paper_lake, BoatModel())
    # The route visits every cell once only by five diagonal steps past land corners, which a
    # hull one cell wide cannot sail; round those corners the path keeps 0.5 m everywhere and
    # sails five cells twice.  No route visits every cell once without such steps (the next
    # test).
    assert route.metrics.revisits == 0
    assert sailed.corners_cleared == 5
    assert (sailed.revisits, sailed.too_close_m) == (5, 0.0)
    assert sailed.boat_repetition_rate == pytest.approx(5 / 33)
    assert sailed.lowest_clearance_m == pytest.approx(0.5)


def test_no_route_visits_every_paper_lake_cell_once_without_passing_a_land_corner():
    sys.path.insert(0, str(REPOSITORY / 'tools'))
    from strict_diagonal_search import search, strict_moves
    paper_lake = load_map(PAPER_LAKE_YAML)
    water = {(int(x), int(y)) for y, x in zip(*paper_lake.water.nonzero())}
    route, nodes = search(strict_moves(water), (0, 4))
    assert route is None and nodes == 319_841
    # The search does find such a route where there is one: an open 3 x 2 pond.
    pond = {(x, y) for x in range(3) for y in range(2)}
    route, _ = search(strict_moves(pond), (0, 0))
    assert sorted(route) == sorted(pond) and route[0] == (0, 0)


def test_fillets_of_many_corners_are_their_circumscribed_polygons_each():
    # A left quarter turn at (10, 0) and a right turn of 120 degrees at (0, 5), radius 2,
    # poses at most 1 m apart: a piece turns at most 2 atan(1 / 4) = 28.07 degrees, so 4 and 5
    # pieces.
    corners = np.array([[10.0, 0.0], [0.0, 5.0]])
    tangent = 2.0 * math.tan(math.radians(60.0))
    quarter, right = _fillets(corners, np.array([0.0, 0.0]),
                              np.array([np.pi / 2, -2.0 * np.pi / 3]), 2.0,
                              np.array([2.0, tangent]), 1.0)
    assert quarter.shape == (4 + 2, 3) and right.shape == (5 + 2, 3)
    # The quarter turn: from (8, 0) heading 0 to (10, 2) heading 90 degrees round (8, 2).
    np.testing.assert_allclose(quarter[0], [8.0, 0.0, 0.0])
    np.testing.assert_allclose(quarter[-1], [10.0, 2.0, np.pi / 2])
    step = np.pi / 2 / 4
    reach = 2.0 / np.cos(step / 2.0)
    yaws = (2 * np.arange(4) + 1) * step / 2.0
    np.testing.assert_allclose(quarter[1:-1], np.column_stack(
        [8.0 + reach * np.sin(yaws), 2.0 - reach * np.cos(yaws), yaws]), atol=1e-12)
    # The right turn starts a tangent before its corner and turns round (-3.46, 3).
    np.testing.assert_allclose(right[0], [-tangent, 5.0, 0.0])
    np.testing.assert_allclose(right[-1], [tangent * math.cos(-2.0 * np.pi / 3),
                                           5.0 + tangent * math.sin(-2.0 * np.pi / 3),
                                           -2.0 * np.pi / 3])
    # Every vertex lies on or outside its arc, and no two poses are over 1 m apart.
    for poses, (x, y) in ((quarter, (8.0, 2.0)), (right, (-tangent, 3.0))):
        assert (np.hypot(*np.diff(poses[:, :2], axis=0).T) <= 1.0 + 1e-9).all()
        assert (np.hypot(poses[:, 0] - x, poses[:, 1] - y) >= 2.0 - 1e-9).all()


def test_no_dubins_curve_longer_than_three_pi_diagonals_stays_on_a_map():
    # The bound of longest_dubins_m for the 8 x 5 m paper lake.
    assert longest_dubins_m(8.0, 5.0) == 3.0 * math.pi * math.sqrt(89.0)
    # A half circle of radius 1 m is pi m long: made up to that length, not beyond.
    half_circle = dubins_poses(1.0, (0.0, 0.0, 0.0), (0.0, 2.0, math.pi), 0.25, longest_m=3.2)
    assert len(half_circle) == math.ceil(math.pi / 0.25) + 1
    np.testing.assert_allclose(np.hypot(half_circle[:, 0], half_circle[:, 1] - 1.0), 1.0)
    assert dubins_poses(1.0, (0.0, 0.0, 0.0), (0.0, 2.0, math.pi), 0.25, longest_m=3.1) is None


class _ComingApart:
    """A Dubins space whose curve is 1 m long but whose poses jump, as OMPL's did at 1e7 m."""

    class State:
        x = y = yaw = 0.0

        def setXY(self, x, y):  # noqa: N802 (OMPL's names)
            self.x, self.y = x, y

        def setYaw(self, yaw):  # noqa: N802
            self.yaw = yaw

        def getX(self):  # noqa: N802
            return self.x

        def getY(self):  # noqa: N802
            return self.y

        def getYaw(self):  # noqa: N802
            return self.yaw

    def allocState(self):  # noqa: N802
        return self.State()

    def distance(self, start, goal):
        return 1.0

    def interpolate(self, start, goal, fraction, state):
        # Half a metre out along y at most, while the end is a metre away along x.
        state.setXY(0.0, min(fraction, 0.5))
        state.setYaw(math.pi / 2)


def test_a_dubins_curve_whose_poses_jump_is_not_made():
    assert _dubins(_ComingApart(), (0.0, 0.0), 0.0, (1.0, 0.0), 0.0, 0.25) is None


def test_a_turning_radius_far_beyond_the_map_pivots_every_corner_as_radius_zero_does():
    # OMPL's curves of 1e7 m and more on the paper lake came apart: poses jumped 1.25 m back
    # to a corner, heading north while moving south-east.  Longer ones would take gigabytes.
    paper = load_map(PAPER_LAKE_YAML)
    route = plan_coverage(paper)
    pivoting = sail_route(route, paper, BoatModel(turn_radius_m=0.0))
    for radius in (1e7, 1e9, 1e12):
        far = sail_route(route, paper, BoatModel(turn_radius_m=radius))
        assert (far.fillets, far.dubins_turns, far.pivots) == (0, 0, pivoting.pivots)
        np.testing.assert_array_equal(far.poses, pivoting.poses)
        assert far.estimated_time_s == pivoting.estimated_time_s


def test_no_polylines_are_none_on_the_navigable_cells():
    assert on_navigable_cells([], np.ones((2, 2), dtype=bool), 1.0).shape == (0,)


@pytest.mark.parametrize('value, decimals, printed', [
    (81.04, 1, '81.0'), (12345.67, 1, '12,345.7'), (0.0, 1, '0.0'), (0.04, 1, '0.04'),
    (0.05, 1, '0.1'), (999_999_999.4, 0, '999,999,999'), (1e9, 0, '1e+09'),
    (2.4545e300, 3, '2.45e+300'), (3.3e-299, 1, '3.3e-299'), (-2.0e-5, 3, '-2e-05'),
    (math.inf, 1, 'inf'), (math.nan, 3, 'nan')])
def test_figures_are_printed_in_their_decimals_unless_those_would_hide_them(value, decimals,
                                                                            printed):
    from lake_coverage.sailing import format_figure
    assert format_figure(value, decimals) == printed


def test_two_lanes_that_share_a_slanted_edge_are_both_swept():
    # Two lanes 4 m apart at 220 and 40 degrees, with the pivots and lane change between them,
    # as the 40-degree lake of tools/figures.py sails them in the map frame.  The tool's two
    # strips share a 388 m edge; GEOS 3.14.1's floating-point union of these pieces is
    # 1,570.3 m2, one strip and a bit (libgeos/geos#1344).
    poses = np.array([
        [336.4377092547884, 299.12487339862514, -2.443460952792061],
        [39.21246532462493, 49.723280840247924, -2.443460952792061],
        [39.21246532462493, 49.723280840247924, -0.8726646259971647],
        [41.7836157633711, 46.65910306777201, -0.8726646259971647],
        [41.7836157633711, 46.65910306777201, 0.6981317007977319],
        [339.00885969353453, 296.06069562614925, 0.6981317007977319]])
    from lake_coverage.sailing import swept_area, tool_pieces
    swept, twice = swept_area(poses, 4.0, shapely.box(0.0, 0.0, 400.0, 400.0))
    strips = 4.0 * (math.dist(poses[0, :2], poses[1, :2]) + math.dist(poses[4, :2], poses[5, :2]))
    assert strips == pytest.approx(3104.0)
    assert swept >= strips
    pieces = tool_pieces(poses, 4.0)
    snapped = shapely.union_all(pieces, grid_size=1e-6).area
    assert swept == pytest.approx(snapped, abs=1e-3)
    assert twice == pytest.approx(float(shapely.area(pieces).sum()) - snapped, abs=1e-3)

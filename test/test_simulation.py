"""Geometry and the simulated boat, without a ROS graph."""

import math

from lake_coverage.geometry import (
    cell_centres, centres_on_water, distances_to_segments, feet_on_segments, line_cells,
    on_water, points_to_cells, travel_headings)
from lake_coverage.maps import lake_map_from_matrix, LakeMap
from lake_coverage.planning import plan_coverage
from lake_coverage.simulation import (
    BoatSimulation, counted_entries, counted_land_along, first_land_along, retracing_start)
import numpy as np
import pytest


def test_cell_centres_use_origin_and_resolution():
    lake_map = LakeMap(np.zeros((3, 4), dtype=np.int8), 0.5, (10.0, -2.0, 0.0))
    assert cell_centres([(0, 0), (3, 2)], lake_map).tolist() == [[10.25, -1.75], [11.75, -0.75]]
    assert points_to_cells([[10.25, -1.75], [11.99, -0.51]], lake_map).tolist() == [
        [0, 0], [3, 2]]


def test_rotated_origin_round_trips():
    lake_map = LakeMap(np.zeros((5, 5), dtype=np.int8), 2.0, (1.0, 1.0, math.pi / 2))
    centres = cell_centres([(0, 0), (4, 1)], lake_map)
    assert centres[0] == pytest.approx([0.0, 2.0])
    assert points_to_cells(centres, lake_map).tolist() == [[0, 0], [4, 1]]


def test_headings_follow_travel_and_skip_standing_still():
    headings = travel_headings([[0, 0], [1, 0], [1, 0], [1, 1]])
    assert headings == pytest.approx([0.0, math.pi / 2, math.pi / 2, math.pi / 2])


def test_line_cells_of_straight_and_diagonal_segments():
    assert line_cells((0, 0), (3, 0)).tolist() == [[0, 0], [1, 0], [2, 0], [3, 0]]
    assert line_cells((2, 2), (0, 0)).tolist() == [[2, 2], [1, 1], [0, 0]]


def test_boat_visits_equal_the_route_and_its_repetition_rate(paper_lake):
    route = plan_coverage(paper_lake, 'zigzag')
    boat = BoatSimulation(paper_lake)
    boat.start_path(cell_centres(route.cells, paper_lake))
    assert boat.progress() == pytest.approx(1 / 33)
    while not boat.advance(0.5, 2.0):
        pass
    assert boat.progress() == 1.0
    assert boat.repetition_rate() == pytest.approx(route.metrics.repetition_rate)
    assert boat.distance_m == pytest.approx(route.metrics.path_length_m)
    assert boat.time_s == pytest.approx(route.metrics.path_length_m / 2.0)
    assert boat.pose()[:2] == pytest.approx(cell_centres(route.cells[-1:], paper_lake)[0])


def test_waypoint_path_gives_the_same_visits_as_every_cell(paper_lake):
    lake_map = LakeMap(np.zeros((3, 5), dtype=np.int8), 1.0)
    cells = [(0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (4, 1), (3, 2)]
    waypoints = [(0, 0), (4, 0), (4, 1), (3, 2)]
    every, corners = BoatSimulation(lake_map), BoatSimulation(lake_map)
    every.start_path(cell_centres(cells, lake_map))
    corners.start_path(cell_centres(waypoints, lake_map))
    every.advance(100.0, 1.0)
    corners.advance(100.0, 1.0)
    assert np.array_equal(every.visit_counts, corners.visit_counts)


def test_boat_counts_continue_across_paths():
    lake_map = LakeMap(np.zeros((1, 3), dtype=np.int8), 1.0)
    boat = BoatSimulation(lake_map)
    boat.start_path(cell_centres([(0, 0), (1, 0), (2, 0)], lake_map))
    boat.advance(1.2, 1.0)                       # now in cell (1, 0)
    boat.start_path(cell_centres([(0, 0), (1, 0)], lake_map))
    boat.advance(10.0, 1.0)
    assert boat.visit_counts.tolist() == [[2, 2, 0]]
    assert boat.repetition_rate() == 1.0


def test_a_new_path_near_the_boat_is_joined_from_where_the_boat_is():
    occupancy = np.zeros((3, 6), dtype=np.int8)
    occupancy[0, 3] = 100  # a rock at (3, 0)
    lake_map = LakeMap(occupancy, 1.0)
    boat = BoatSimulation(lake_map)
    boat.start_path(cell_centres([(0, 1), (5, 1)], lake_map))
    assert boat.jump_m == 0.0  # its first path: nothing to join
    boat.advance(1.25, 1.0)  # at (1.75, 1.5) m, in cell (1, 1)
    rest = cell_centres([(2, 2), (5, 2)], lake_map)
    boat.start_path(rest, join_within_m=2.0)
    assert boat.pose()[:2] == (1.75, 1.5)  # no jump: it sails from here to (2.5, 2.5)
    assert boat.jump_m == 0.0
    assert boat.path_points.tolist() == [[1.75, 1.5], [2.5, 2.5], [5.5, 2.5]]
    assert boat.is_current_path(rest)
    boat.advance(100.0, 1.0)
    assert boat.distance_m == pytest.approx(1.25 + math.hypot(0.75, 1.0) + 3.0)
    assert boat.visit_counts[2, 2:].tolist() == [1, 1, 1, 1]
    # Too far to join from (5.5, 2.5) m, the end of the rest, but within 2 m of the way the
    # boat came on it (its first point, at (1.75, 1.5) m, is 1.6 m away): the boat sails
    # straight back to its first point, over the water.
    boat.start_path(cell_centres([(0, 0), (2, 0)], lake_map), join_within_m=2.0)
    assert boat.pose()[:2] == (5.5, 2.5)
    assert (boat.jump_m, boat.joined_along_m, boat.joined_behind) == (0.0, 0.0, True)
    assert boat.path_points.tolist() == [[5.5, 2.5], [0.5, 0.5], [2.5, 0.5]]
    boat.advance(math.hypot(5.0, 2.0) + 1.5, 1.0)  # at (2.0, 0.5) m
    assert boat.pose()[:2] == pytest.approx((2.0, 0.5))
    # A leg across land: the boat sails round the rock at (3, 0), by the centre of (3, 1) and
    # past the rock's corners (a point, it keeps off land's inside), to the first point.
    boat.start_path(cell_centres([(4, 0), (5, 0)], lake_map), join_within_m=3.0)
    assert boat.pose()[:2] == (2.0, 0.5)
    assert boat.path_points.tolist() == [[2.0, 0.5], [3.5, 1.5], [4.5, 0.5], [5.5, 0.5]]
    assert (boat.jump_m, boat.joined_behind, boat.leg_round_land) == (0.0, False, True)
    assert boat.leg_m == math.hypot(1.5, 1.0) + math.hypot(1.0, 1.0)
    # With no way round either (a wall across the lake), the path starts at its first point,
    # and the boat says how far it was put.
    walled = LakeMap(occupancy.copy(), 1.0)
    walled.occupancy[:, 3] = 100
    cut_off = BoatSimulation(walled)
    cut_off.start_path([[0.5, 0.5], [2.0, 0.5]])
    cut_off.advance(100.0, 1.0)
    cut_off.start_path(cell_centres([(4, 0), (5, 0)], walled), join_within_m=3.0)
    assert cut_off.pose()[:2] == (4.5, 0.5)
    assert cut_off.jump_reason == 'no way there keeps the boat off land (a straight leg, or a ' \
        'way round the land)'
    assert (cut_off.jump_m, cut_off.leg_m, cut_off.leg_round_land) == (2.5, None, False)
    # A leg over the map's water through land of the real lake (a moored boat at (4, 1)): the
    # boat sails round it, past its corners; without the real lake, the leg is sailed.
    truth = LakeMap(occupancy.copy(), 1.0)
    truth.occupancy[1, 4] = 100
    for land_map, way in ((truth, [[5.5, 1.5], [4.5, 2.5], [3.5, 1.5]]),
                          (None, [[5.5, 1.5], [3.5, 1.5]])):
        boat.start_path(cell_centres([(5, 2), (5, 1)], lake_map))
        boat.advance(1.0, 1.0)  # at (5.5, 1.5) m
        boat.start_path(cell_centres([(3, 1), (0, 1)], lake_map), join_within_m=3.0,
                        land_map=land_map)
        assert boat.path_points.tolist() == way + [[0.5, 1.5]]
        assert (boat.jump_m, boat.leg_round_land) == (0.0, land_map is truth)

    # A leg that stays on the real lake's water, but whose cells the boat counts, the step line
    # between its ends' cells, pass one of its land cells: (0, 0) to (10, 1) counts (7, 1).
    occupancy = np.zeros((3, 12), dtype=np.int8)
    lake_map = LakeMap(occupancy, 1.0)
    truth = LakeMap(occupancy.copy(), 1.0)
    truth.occupancy[1, 7] = 100
    # With the real lake the straight leg is refused, and the boat sails round that cell.
    for land_map in (None, truth):
        boat = BoatSimulation(lake_map)
        boat.start_path([[0.0, 0.99], [0.2, 0.99]])
        boat.advance(1.0, 1.0)
        boat.start_path([[10.99, 1.0], [11.5, 1.5]], join_within_m=11.0, land_map=land_map)
        assert (boat.jump_m, boat.leg_round_land) == (0.0, land_map is truth)
        boat.advance(100.0, 1.0)
        assert boat.visit_counts[1, 7] == (1 if land_map is None else 0)
        assert boat.pose()[:2] == (11.5, 1.5)


def test_a_rest_that_starts_behind_the_boat_is_joined_where_it_passes_nearest():
    # At 60 times real time the boat sails metres on while the planner plans the rest from
    # where it was: the rest's first point is then behind it, on the way it came.
    lake_map = LakeMap(np.zeros((4, 12), dtype=np.int8), 1.0)

    def boat_at_6_5():
        boat = BoatSimulation(lake_map)
        boat.start_path([[0.5, 1.5], [10.5, 1.5]])
        boat.advance(6.0, 1.0)  # at (6.5, 1.5) m
        return boat

    # The same way on, from 4 m back: the boat is on it, and sails on from where it is.
    boat = boat_at_6_5()
    rest = [[2.5, 1.5], [10.5, 1.5], [10.5, 2.5]]
    boat.start_path(rest, join_within_m=2.0)
    assert (boat.pose()[:2], boat.jump_m, boat.joined_along_m) == ((6.5, 1.5), 0.0, 4.0)
    assert boat.path_points.tolist() == [[6.5, 1.5], [10.5, 1.5], [10.5, 2.5]]
    assert boat.is_current_path(rest)
    # A rest that leaves the way 2 m behind the boat, for the next lane: the boat sails back
    # to where it leaves, since the lane's first 2 m are not swept.
    boat = boat_at_6_5()
    boat.start_path([[2.5, 1.5], [4.5, 1.5], [4.5, 2.5], [10.5, 2.5]], join_within_m=2.0)
    assert boat.path_points.tolist() == [[6.5, 1.5], [4.5, 1.5], [4.5, 2.5], [10.5, 2.5]]
    assert (boat.jump_m, boat.joined_along_m) == (0.0, 2.0)
    boat.advance(100.0, 1.0)
    assert boat.distance_m == 6.0 + 2.0 + 1.0 + 6.0
    # Where it leaves is farther than join_within_m: the boat sails straight back to the
    # first point, on its way.
    boat = boat_at_6_5()
    boat.start_path([[2.5, 1.5], [4.5, 1.5], [4.5, 2.5], [10.5, 2.5]], join_within_m=1.9)
    assert (boat.pose()[:2], boat.jump_m, boat.joined_along_m) == ((6.5, 1.5), 0.0, 0.0)
    assert boat.joined_behind and boat.path_points[:2].tolist() == [[6.5, 1.5], [2.5, 1.5]]
    # Across land of the real lake, a rock at (5, 1) on the way back: round it, past its
    # corner (6, 2) and above it, to the first point.
    truth = LakeMap(lake_map.occupancy.copy(), 1.0)
    truth.occupancy[1, 5] = 100
    boat = boat_at_6_5()
    boat.start_path([[2.5, 1.5], [4.5, 1.5], [4.5, 2.5], [10.5, 2.5]], join_within_m=1.9,
                    land_map=truth)
    assert (boat.pose()[:2], boat.jump_m, boat.joined_behind) == ((6.5, 1.5), 0.0, True)
    assert boat.path_points[:3].tolist() == [[6.5, 1.5], [5.5, 2.5], [2.5, 1.5]]
    assert boat.leg_round_land and boat.leg_m == math.hypot(1.0, 1.0) + math.hypot(3.0, 1.0)
    # A wall of it across the lake: put on the first point.
    truth.occupancy[:, 5] = 100
    boat = boat_at_6_5()
    boat.start_path([[2.5, 1.5], [4.5, 1.5], [4.5, 2.5], [10.5, 2.5]], join_within_m=1.9,
                    land_map=truth)
    assert (boat.pose()[:2], boat.jump_m, boat.joined_behind) == ((2.5, 1.5), 4.0, False)
    assert boat.jump_reason == ('it starts 0.00 m from the way the boat came, and no way back '
                                'there keeps the boat off land (a straight leg, back along the '
                                'way it came, or a way round the land)')
    # Where the straight leg back crosses land (the boat came east, then north past a rock at
    # (5, 2)), it sails back along the way it came.
    rocky = LakeMap(np.zeros((5, 12), dtype=np.int8), 1.0)
    rocky.occupancy[2, 5] = 100
    boat = BoatSimulation(rocky)
    boat.start_path([[0.5, 1.5], [6.5, 1.5], [6.5, 3.5]])
    boat.advance(100.0, 1.0)
    boat.start_path([[4.5, 1.5], [0.5, 1.5]], join_within_m=1.9)
    assert (boat.pose()[:2], boat.jump_m, boat.joined_behind) == ((6.5, 3.5), 0.0, True)
    assert boat.path_points.tolist() == [[6.5, 3.5], [6.5, 1.5], [4.5, 1.5], [0.5, 1.5]]
    boat.advance(100.0, 1.0)
    assert boat.distance_m == 8.0 + 2.0 + 2.0 + 4.0
    # Not near the way it came (2 m off it, beyond 1.9 m): put on the first point.
    boat = boat_at_6_5()
    boat.start_path([[2.5, 3.5], [10.5, 3.5]], join_within_m=1.9)
    assert (boat.pose()[:2], boat.jump_m) == ((2.5, 3.5), math.hypot(4.0, 2.0))
    assert boat.jump_reason == ('it starts 4.47 m from the boat and 2.00 m from the way it came, '
                                'further than a rest does (1.90 m)')


def test_the_start_of_a_path_that_retraces_a_way_is_sampled_up_to_where_it_leaves_it():
    way = [[0.0, 0.0], [3.0, 0.0]]
    samples, pieces, along = retracing_start([[0.0, 0.0], [4.0, 0.0], [4.0, 2.0]], way,
                                             reach_m=10.0, spacing_m=1.0, within_m=0.5)
    # (4, 0) is 1 m past the way's end: the path leaves the way there.
    assert samples.tolist() == [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]
    assert (pieces.tolist(), along.tolist()) == ([0, 0, 0, 0], [0.0, 1.0, 2.0, 3.0])
    # The reach ends the samples, with one at the reach itself.
    samples, pieces, along = retracing_start([[0.0, 0.0], [4.0, 0.0]], way, 1.5, 1.0, 0.5)
    assert along.tolist() == [0.0, 1.0, 1.5] and samples[-1].tolist() == [1.5, 0.0]
    # A path that starts off the way retraces none of it.
    assert len(retracing_start([[0.0, 1.0], [3.0, 0.0]], way, 10.0, 1.0, 0.5)[0]) == 0
    # Past the first samples measured at once: 101 on a way 100 m long, then off it at 101 m.
    samples, _, along = retracing_start([[0.0, 0.0], [100.0, 0.0], [100.0, 5.0]],
                                        [[0.0, 0.0], [100.0, 0.0]], 1000.0, 1.0, 0.5)
    assert along.tolist() == [float(metres) for metres in range(101)]
    assert samples[-1].tolist() == [100.0, 0.0]


def test_distances_to_segments_are_those_of_the_nearest_foot():
    starts, ends = [[0.0, 0.0], [4.0, 0.0]], [[4.0, 0.0], [4.0, 0.0]]
    points = [[0.0, 1.0], [5.0, 0.0], [-3.0, 4.0], [2.5, -0.5]]
    assert distances_to_segments(points, starts, ends).tolist() == [1.0, 1.0, 5.0, 0.5]
    # The same arithmetic as feet_on_segments, point by point.
    assert distances_to_segments(points, starts, ends).tolist() == [
        feet_on_segments(point, starts, ends)[1].min() for point in points]


@pytest.mark.parametrize('points, message', [
    ([], 'no poses'),
    ([[0.5, 0.5], [math.nan, 0.5]], 'not finite'),
    ([[0.5, 0.5], [50.0, 0.5]], 'pose 1 at (50.00, 0.50) m is outside the map'),
    ([[0.5, 0.5], [2.5, 0.5]], 'crosses cell (1, 0), which is not water'),
    ([[1.5, 0.5]], 'starts on cell (1, 0), which is not water'),
])
def test_bad_paths_are_refused(points, message):
    lake_map = lake_map_from_matrix([[0, 1, 0]])
    boat = BoatSimulation(lake_map)
    with pytest.raises(ValueError) as raised:
        boat.start_path(points)
    assert message in str(raised.value)


def test_running_counters_equal_a_recount_of_the_grid(paper_lake):
    boat = BoatSimulation(paper_lake)
    route = plan_coverage(paper_lake, 'zigzag_turn')
    points = cell_centres(route.cells, paper_lake)
    boat.start_path(points)
    boat.advance(7.3, 1.0)
    boat.start_path(points[5:])                  # counts carry on over a new path
    for _ in range(8):
        boat.advance(3.1, 1.0)
        counts = boat.visit_counts
        assert boat.visits == counts.sum()
        assert boat.repetition_rate() == pytest.approx(
            (counts.sum() - (counts > 0).sum()) / (counts > 0).sum())
        assert boat.progress() == pytest.approx(
            ((counts > 0) & boat.reachable).sum() / boat.reachable.sum())


def test_first_land_along_finds_where_a_path_meets_land_to_a_tenth_of_a_cell():
    occupancy = np.zeros((5, 10), dtype=np.int8)
    occupancy[2, 6] = 100
    lake_map = LakeMap(occupancy, 2.0, (0.0, 0.0, 0.0))
    # Along y = 5 m (row 2) from x = 1 m: the land cell begins at x = 12 m, 11 m along.
    assert first_land_along([[1.0, 5.0], [19.0, 5.0]], lake_map) == pytest.approx(11.0, abs=0.2)
    assert first_land_along([[1.0, 5.0], [19.0, 5.0]], lake_map) >= 11.0
    assert first_land_along([[1.0, 1.0], [19.0, 1.0]], lake_map) == math.inf
    assert first_land_along([[13.0, 5.0], [1.0, 5.0]], lake_map) == 0.0
    # A diagonal that clips the land cell's corner (12, 6) m is caught too.
    assert first_land_along([[10.0, 7.9], [12.5, 5.4]], lake_map) < math.inf
    assert first_land_along([[1.0, 1.0], [25.0, 1.0]], lake_map) == pytest.approx(19.0, abs=0.2)


def test_a_sliding_boat_meets_land_where_it_would_count_a_cell_of_it_beside_its_path():
    # A piece from cell (0, 0) to cell (10, 1) just under the line y = 1 m: the boat counts
    # the cells of the step line between them, (6..10, 1) among them, though the piece stays in
    # row 0 until its end.  Land at (7, 1) is 0.7 of the way along that line.
    occupancy = np.zeros((3, 12), dtype=np.int8)
    occupancy[1, 7] = 100
    lake_map = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    piece = [[0.0, 0.99], [10.99, 1.0]]
    assert first_land_along(piece, lake_map) == math.inf
    assert counted_land_along(piece, lake_map, lake_map) == pytest.approx(
        0.7 * math.hypot(10.99, 0.01), abs=1e-12)
    _, (_, xs, ys) = counted_entries(np.array(piece), np.array([[0, 0], [10, 1]]))
    assert xs.tolist() == list(range(1, 11)) and ys.tolist() == [0] * 5 + [1] * 5
    # On a counting grid of 2 m cells the boat counts (1..5, 0): their centres are at y = 1 m,
    # row 1 of the land's grid, and (3, 0)'s centre (7, 1) m is the land cell: 3 of 5 steps.
    counting = LakeMap(np.zeros((2, 6), dtype=np.int8), 2.0, (0.0, 0.0, 0.0))
    assert counted_land_along(piece, counting, lake_map) == pytest.approx(
        0.6 * math.hypot(10.99, 0.01), abs=1e-12)
    # Where the piece itself enters land first, that is where it meets it; on land, at 0.
    occupancy[0, 3] = 100
    assert counted_land_along(piece, lake_map, lake_map) == first_land_along(piece, lake_map)
    assert first_land_along(piece, lake_map) == pytest.approx(3.0, abs=0.11)
    assert counted_land_along([[3.5, 0.5], [5.5, 0.5]], lake_map, lake_map) == 0.0
    # Clear of land both ways: never.
    assert counted_land_along([[0.5, 2.5], [11.5, 2.5]], lake_map, lake_map) == math.inf


def test_the_centres_of_a_turned_coarser_grid_are_on_a_maps_water_where_its_cell_is():
    # Land in the right half (x >= 5 m) of a 10 x 4 m map of 1 m cells.  A grid of 2 m cells
    # turned 90 degrees about (10, 0): its cell (column, row) spans x from 10 - 2 (row + 1) to
    # 10 - 2 row and y from 2 column to 2 (column + 1), so its centre is at
    # (9 - 2 row, 2 column + 1) m, on water for rows 3 and 4 (x = 3 and 1 m), on land below.
    occupancy = np.zeros((4, 10), dtype=np.int8)
    occupancy[:, 5:] = 100
    lake_map = LakeMap(occupancy, 1.0)
    turned = LakeMap(np.zeros((5, 2), dtype=np.int8), 2.0, (10.0, 0.0, math.pi / 2))
    assert centres_on_water(turned, lake_map).tolist() == [[False, False]] * 3 + \
        [[True, True]] * 2
    # On the map's own grid, its water.
    assert np.array_equal(centres_on_water(lake_map, lake_map), lake_map.water)
    # A point off the map is not on water; one on a water cell is.
    assert on_water([[-0.5, 1.0], [4.5, 3.5], [5.0, 1.0], [1.0, 4.0]], lake_map).tolist() == [
        False, True, False, False]

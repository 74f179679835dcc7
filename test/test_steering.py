"""The kinematic boat: it follows a sailed path within its limits, against a current, off land."""

import math
import re

from conftest import PAPER_LAKE_YAML
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import PlanningInputError
from lake_coverage.maps import LakeMap, load_map
from lake_coverage.nodes.boat import how_it_joined
from lake_coverage.planning import plan_coverage
from lake_coverage.sailing import LandClearance, sail_route
from lake_coverage.simulation import BoatSimulation
from lake_coverage.steering import legs_nearer_land, steer, SteeringBoat
import numpy as np
import pytest


def open_lake(width, height, resolution=1.0):
    return LakeMap(np.zeros((height, width), dtype=np.int8), resolution)


def boat_on(lake_map, model=BoatModel(1.5, 0.0, 30.0), tool=1.0, hull=1.0, current=(0.0, 0.0)):
    return SteeringBoat(lake_map, lake_map, model, tool, hull, current)


def test_a_straight_run_is_followed_exactly_and_ends_on_its_last_pose():
    boat = boat_on(open_lake(20, 5))
    boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    assert boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((17.5, 2.5), abs=1e-3)
    assert boat.max_cross_track_m < 1e-9
    # 15 m at 1.5 m/s is 10 s; slowing to a stop on the last pose (at most the distance left
    # over 2 s) adds the rest.
    assert 10.0 < boat.time_s < 17.0
    # The tool swept the centres of the 16 cells from x = 2 to x = 17, once each.
    assert boat.visit_counts[2, 2:18].tolist() == [1] * 16
    assert boat.visit_counts.sum() == 16


def test_a_boat_braking_onto_a_lane_end_ends_on_it_and_sweeps_its_last_cell():
    # Braking at a constant deceleration, the boat's last step once ended up to ARRIVED_M
    # short of the pose, and the tool did not reach the centre of the lane's last cell.
    short = []
    for start_x in np.arange(0.5, 1.5, 0.01):
        boat = boat_on(open_lake(20, 5))
        boat.start_path([[start_x, 2.5, 0.0], [17.5, 2.5, 0.0]])
        assert boat.advance(1000.0) and boat.stopped is None
        assert (boat.x, boat.y) == (17.5, 2.5)
        short += [start_x] if boat.visit_counts[2, 17] != 1 else []
    assert short == []


def test_a_pivot_stops_the_boat_and_turns_it_on_the_spot():
    boat = boat_on(open_lake(10, 6))
    boat.start_path([[1.5, 1.5, 0.0], [6.5, 1.5, 0.0], [6.5, 1.5, math.pi / 2],
                     [6.5, 4.5, math.pi / 2]])
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((6.5, 4.5), abs=1e-3)
    assert boat.max_cross_track_m < 1e-6
    # Turning on the spot, it never left the corner: every track point is on one of the legs.
    track = np.array(boat.track)
    on_legs = np.isclose(track[:, 1], 1.5) | np.isclose(track[:, 0], 6.5)
    assert on_legs.all()


def test_a_pivot_on_a_cell_centre_visits_that_cell_once_whatever_the_turn():
    # The tool lies across the centre all the turn.  Rounding put the centre a hair off one
    # side of a step's triangles or the other (1 in 5 of these turns was counted as two or
    # more visits), so a centre on an edge is under the tool (ON_EDGE_M2).
    lake_map = open_lake(15, 15)
    counted = []
    for column, row in ((0, 0), (3, 7), (7, 7), (12, 2)):
        for start in np.linspace(-math.pi, math.pi, 60, endpoint=False) + 0.013:
            for turn in (-2.0, -1.0, 1.0, 2.0):
                boat = boat_on(lake_map)
                boat.start_path([[column + 0.5, row + 0.5, start],
                                 [column + 0.5, row + 0.5, start + turn]])
                assert boat.advance(1000.0) and boat.stopped is None
                counted.append(int(boat.visit_counts[row, column]))
                assert boat.visit_counts.sum() == counted[-1]
    assert counted == [1] * 960


def test_a_new_path_near_the_boat_is_joined_by_a_leg_from_where_it_is():
    boat = boat_on(open_lake(20, 8))
    boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    before = boat.time_s
    rest = [[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]]
    boat.start_path(rest, join_within_m=3.0)
    assert boat.is_current_path(np.array(rest)[:, :2]) and boat.leg_m == pytest.approx(2.0)
    assert boat.jump_m == 0.0
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((2.5, 4.5), abs=1e-3)
    # It turned on the spot to the leg (90 degrees), sailed its 2 m, turned again and sailed
    # the lane: its track never jumps, and every point of it is on the leg or the lane.
    track = np.array(boat.track)
    assert track[0].tolist() == pytest.approx([10.5, 2.5, 0.0], abs=1e-3)
    assert np.hypot(*np.diff(track[:, :2], axis=0).T).max() < 0.2
    assert (np.isclose(track[:, 0], 10.5) | np.isclose(track[:, 1], 4.5)).all()
    # Two quarter turns at 30 degrees a second: at least 6 s more than the leg and the lane.
    assert boat.time_s - before > 6.0 + 10.0 / 1.5
    # A path that starts where the boat is: it only turns on the spot to its heading.
    boat.start_path([[2.5, 4.5, 0.0], [6.5, 4.5, 0.0]], join_within_m=3.0)
    assert boat.leg_m == 0.0 and boat.track[0] == pytest.approx((2.5, 4.5, math.pi), abs=1e-3)
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((6.5, 4.5), abs=1e-3)


def test_a_new_path_behind_land_or_too_far_starts_on_its_first_pose():
    lake = open_lake(20, 8)
    # A wall between the lanes: the way round either end, 14 m or more, is longer than twice
    # the gap and the join distance (12 m at most), so the boat does not sail round it.
    lake.occupancy[3, 5:15] = 100
    for gap, join_within_m in ((3.0, 3.0), (4.0, 3.0)):
        boat = boat_on(lake)
        boat.start_path([[2.5, 1.5, 0.0], [10.5, 1.5, 0.0]])
        assert boat.advance(1000.0)
        assert boat.jump_m == 0.0  # its first path: nothing to join
        boat.start_path([[10.5, 1.5 + gap, math.pi], [2.5, 1.5 + gap, math.pi]], join_within_m)
        assert boat.track[0] == (10.5, 1.5 + gap, math.pi) and boat.leg_m is None
        # It was put there, and says how far and why.
        assert boat.jump_m == pytest.approx(gap, abs=1e-3)
        assert boat.jump_reason == (
            'no way there keeps its hull off land (a straight leg, or a way round the land)'
            if gap <= join_within_m else
            'it starts 4.00 m from the boat and 4.00 m from the way it came, further than a '
            'rest does (3.00 m)')
    # Never where its hull would be on land: a path that starts on the wall is refused, and
    # the boat keeps the one it has.
    with pytest.raises(ValueError, match=re.escape(
            'no clear way reaches its first pose (10.5, 3.5), and the boat put there would have '
            'its hull on land (0.00 m from it, under half the hull, 0.5 m)')):
        boat.start_path([[10.5, 3.5, math.pi], [2.5, 3.5, math.pi]], 3.0)
    assert boat.track[0] == (10.5, 5.5, math.pi) and boat.jump_m == pytest.approx(4.0, abs=1e-3)


def test_a_boat_that_can_pivot_sails_round_land_to_a_rest_no_straight_leg_reaches():
    lake = open_lake(20, 8)
    lake.occupancy[3, 3:12] = 100  # a wall, x 3..12 m, y 3..4 m
    boat = boat_on(lake)
    boat.start_path([[2.5, 1.5, 0.0], [10.5, 1.5, 0.0]])
    assert boat.advance(1000.0)
    rest = [[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]]
    boat.start_path(rest, 3.0)
    # The cells' way round the wall's end, pulled tight: to (12.5, 2.5), up its end half the
    # hull off it, and back to the rest, pivoting between the legs.  Nothing is left out.
    assert boat.leg_round_land and not boat.leg_retraced and boat.jump_m == 0.0
    assert boat.leg_m == pytest.approx(math.sqrt(5.0) + 2.0 + 2.0)
    assert boat.joined_along_m == 0.0 and not boat.joined_behind
    assert boat._points.tolist() == [[10.5, 1.5], [10.5, 1.5], [12.5, 2.5], [12.5, 2.5],
                                     [12.5, 4.5], [12.5, 4.5], [10.5, 4.5], [2.5, 4.5]]
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((2.5, 4.5), abs=1e-3)
    track = np.array(boat.track)
    assert np.hypot(*np.diff(track[:, :2], axis=0).T).max() < 0.2  # it never jumps
    assert boat.polyline_clearance_m(track[:, :2]) >= 0.5 - 1e-9
    # A rest on the way it came, 8.06 m back and too far to be near, with a rock between:
    # the way it came, backwards, is its current piece, which no way back takes, so it sails
    # round the rock.
    lake = open_lake(20, 8)
    lake.occupancy[2, 12] = 100  # the square x 12..13 m, y 2..3 m
    boat = boat_on(lake)
    boat.start_path([[2.5, 1.5, 0.0], [18.5, 1.5, 0.0]])
    assert boat.advance(1000.0)
    boat.start_path([[8.5, 2.5, math.pi], [2.5, 2.5, math.pi]], 3.0)
    assert boat.leg_round_land and boat.joined_behind and boat.jump_m == 0.0
    assert boat.leg_m == pytest.approx(7.0 + math.sqrt(10.0))
    assert boat._points[:6].tolist() == [[18.5, 1.5], [18.5, 1.5], [11.5, 1.5], [11.5, 1.5],
                                         [8.5, 2.5], [8.5, 2.5]]
    assert boat.advance(1000.0) and boat.stopped is None
    assert boat.polyline_clearance_m(np.array(boat.track)[:, :2]) >= 0.5 - 1e-9
    # A boat that cannot pivot, of no turning radius, has no way round: it is put on the first
    # pose.
    boat = boat_on(lake, model=BoatModel(1.5, 0.0, 30.0, can_pivot=False))
    boat.start_path([[2.5, 1.5, 0.0], [18.5, 1.5, 0.0]])
    assert boat.advance(1000.0)
    boat.start_path([[8.5, 2.5, math.pi], [2.5, 2.5, math.pi]], 3.0)
    assert not boat.leg_round_land and boat.jump_m == pytest.approx(math.hypot(10.0, 1.0))
    # One of radius 0.5 m comes about round the rock, on arcs of that radius
    # (``curved_way``), where its Dubins curve would pass within 0.6 m of the rock.
    boat = boat_on(lake, model=BoatModel(1.5, 0.5, 30.0, can_pivot=False))
    boat.start_path([[2.5, 1.5, 0.0], [18.5, 1.5, 0.0]])
    assert boat.advance(1000.0)
    assert boat._curve_to(np.array([8.5, 2.5, math.pi])) is None
    boat.start_path([[8.5, 2.5, math.pi], [2.5, 2.5, math.pi]], 3.0)
    assert boat.leg_round_land and boat.leg_curved and boat.joined_behind
    assert boat.jump_m == 0.0 and boat.leg_m > 10.0
    assert boat.turns_too_tight(np.column_stack([boat._points, boat._yaws])) is None
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((2.5, 2.5), abs=1e-3)
    track = np.array(boat.track)
    assert np.hypot(*np.diff(track[:, :2], axis=0).T).max() < 0.2  # it never jumps
    assert boat.polyline_clearance_m(track[:, :2]) >= 0.5 - 1e-9


def test_a_first_path_off_the_map_or_starting_on_land_is_refused_and_nothing_is_sailed():
    # The node's default boat: a path it cannot start is refused with where and why, as the
    # sliding boat refuses one, not sailed until the hull meets the land.
    lake = open_lake(20, 8)
    lake.occupancy[3, 5:15] = 100
    boat = boat_on(lake)
    with pytest.raises(ValueError, match=re.escape(
            'pose 1 at (10.50, 8.01) m is outside the map')):
        boat.start_path([[10.5, 1.5, 0.0], [10.5, 8.01, 0.0]])
    with pytest.raises(ValueError, match=re.escape(
            'pose 0 at (-0.01, 1.50) m is outside the map')):
        boat.start_path([[-0.01, 1.5, 0.0], [10.5, 1.5, 0.0]])
    with pytest.raises(ValueError, match=re.escape(
            'it starts at its first pose (10.5, 4.2), and the boat put there would have its '
            'hull on land (0.20 m from it, under half the hull, 0.5 m)')):
        boat.start_path([[10.5, 4.2, 0.0], [15.5, 4.2, 0.0]])
    assert (boat.track, boat.time_s, boat.visits) == ([], 0.0, 0)
    # On the map's edge is on the map, and half the hull from land is clear of it.
    boat.start_path([[10.5, 4.5, 0.0], [19.5, 4.5, 0.0], [20.0, 4.5, 0.0]])
    assert boat.track[0] == (10.5, 4.5, 0.0)


def test_the_legs_of_a_path_nearer_land_than_half_the_hull_are_found():
    # A cell route's diagonal past a land corner touches it; a lane half the hull off the
    # shore keeps clear.  The map's origin is not its first cell's corner.
    lake = LakeMap(np.zeros((6, 10), dtype=np.int8), 1.0, (100.0, 50.0, 0.0))
    lake.occupancy[3, 5] = 100  # the square x 105..106, y 53..54
    clearance = LandClearance(lake.water, lake.resolution)
    poses = [[101.5, 52.5, 0.0], [104.5, 52.5, 0.0],   # 0: 0.707 m from its corner
             [105.5, 52.5, 0.0],                       # 1: along its side, 0.5 m
             [106.5, 53.5, 0.0],                       # 2: the diagonal through its corner
             [106.5, 53.5, 1.0],                       # 3: a pivot 0.5 m from its side
             [106.4, 53.9, 1.0]]                       # 4: from 0.5 m to 0.4 m
    assert legs_nearer_land(poses, lake, clearance, 0.5).tolist() == [2, 4]
    assert legs_nearer_land(poses, lake, clearance, 0.6).tolist() == [1, 2, 3, 4]
    assert legs_nearer_land(poses, lake, clearance, 0.75).tolist() == [0, 1, 2, 3, 4]
    assert legs_nearer_land(poses[:1], lake, clearance, 0.5).tolist() == []


def test_a_rest_that_starts_behind_the_boat_is_joined_on_the_way_it_came():
    # At 60 times real time the boat sails metres on while the planner plans the rest from
    # where it was: the rest's first pose is then behind it, on the way it came.
    lake = open_lake(12, 4)

    def boat_at_6_5(model=BoatModel(1.5, 0.0, 30.0)):
        boat = boat_on(lake, model=model)
        boat.start_path([[0.5, 1.5, 0.0], [10.5, 1.5, 0.0]])
        while boat.x < 6.45:
            boat.advance(0.1)
        assert (boat.x, boat.y, boat.yaw) == pytest.approx((6.5, 1.5, 0.0))
        return boat

    # The same lane on, from 4 m back: the rest retraces the way up to 0.5 m ahead of the boat
    # (half a cell's diagonal, at 0.25 m samples), where the boat joins it and sails on.
    boat = boat_at_6_5()
    rest = [[2.5, 1.5, 0.0], [10.5, 1.5, 0.0]]
    boat.start_path(rest, join_within_m=2.0)
    assert (boat.joined_behind, boat.jump_m) == (True, 0.0)
    assert (boat.joined_along_m, boat.leg_m) == pytest.approx((4.5, 0.5))
    assert boat.is_current_path(np.array(rest)[:, :2])
    assert boat.advance(100.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((10.5, 1.5), abs=1e-3)
    # It never turned back: 6 m, the 0.5 m leg and the lane's last 3.5 m.
    assert boat.distance_m == pytest.approx(10.0, abs=1e-3)
    assert np.abs(np.array(boat.track)[:, 2]).max() < 1e-9
    # A rest that leaves the way 2 m behind the boat, for the next lane: the boat goes back to
    # where it leaves, since that lane is not swept.
    boat = boat_at_6_5()
    boat.start_path([[2.5, 1.5, 0.0], [4.5, 1.5, 0.0], [4.5, 1.5, math.pi / 2],
                     [4.5, 2.5, math.pi / 2], [4.5, 2.5, 0.0], [10.5, 2.5, 0.0]], 2.0)
    assert (boat.joined_behind, boat.jump_m) == (True, 0.0)
    assert (boat.joined_along_m, boat.leg_m) == pytest.approx((2.0, 2.0))
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((10.5, 2.5), abs=1e-3)
    assert boat.distance_m == pytest.approx(6.0 + 2.0 + 1.0 + 6.0, abs=1e-3)
    # Where it leaves is farther than join_within_m: the boat sails back to the first pose on
    # a straight leg, its hull clear of land.
    leaves = [[2.5, 1.5, 0.0], [4.5, 1.5, 0.0], [4.5, 1.5, math.pi / 2], [4.5, 2.5, math.pi / 2]]
    boat = boat_at_6_5()
    boat.start_path(leaves, 1.9)
    assert (boat.joined_behind, boat.joined_along_m, boat.jump_m) == (True, 0.0, 0.0)
    assert boat.leg_m == pytest.approx(4.0) and not boat.leg_retraced
    assert boat.advance(1000.0) and boat.stopped is None
    assert boat.distance_m == pytest.approx(6.0 + 4.0 + 2.0 + 1.0, abs=1e-3)
    # Where a straight leg back crosses land (the boat came east, then north past a rock at
    # (5, 2)), it turns about and sails its path backwards to the lane, 0.5 m off the rock.
    rocky = open_lake(12, 6)
    rocky.occupancy[2, 5] = 100
    came = [[0.5, 1.5, 0.0], [6.5, 1.5, 0.0], [6.5, 1.5, math.pi / 2], [6.5, 4.5, math.pi / 2]]
    west = [[4.5, 1.5, math.pi], [0.5, 1.5, math.pi]]
    boat = boat_on(rocky)
    boat.start_path(came)
    assert boat.advance(1000.0) and boat.stopped is None
    boat.start_path(west, 1.9)
    assert (boat.joined_behind, boat.joined_along_m, boat.jump_m) == (True, 0.0, 0.0)
    assert boat.leg_m == pytest.approx(3.0 + 2.0) and boat.leg_retraced
    assert boat.advance(1000.0) and boat.stopped is None
    assert boat.distance_m == pytest.approx(9.0 + 5.0 + 4.0, abs=1e-3)
    track = np.array(boat.track)
    assert (np.isclose(track[:, 0], 6.5) | np.isclose(track[:, 1], 1.5)).all()
    # A boat that cannot pivot has no such way, nor a clear Dubins curve: it comes about on
    # arcs of its radius, turning east and passing the rock's east and south sides
    # (``curved_way``).
    boat = boat_on(rocky, model=BoatModel(1.5, 0.5, 30.0, can_pivot=False))
    boat.start_path(came)
    assert boat.advance(1000.0) and boat.stopped is None
    assert boat._curve_to(np.array(west[0])) is None
    boat.start_path(west, 1.9)
    assert (boat.joined_behind, boat.leg_round_land, boat.leg_curved) == (True, True, True)
    assert boat.jump_m == 0.0 and boat.leg_m > math.hypot(2.0, 3.0)
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((0.5, 1.5), abs=1e-3)
    track = np.array(boat.track)
    assert np.hypot(*np.diff(track[:, :2], axis=0).T).max() < 0.2  # it never jumps
    assert boat.polyline_clearance_m(track[:, :2]) >= 0.5 - 1e-9
    # Of no turning radius it has no way round: put on the first pose.
    boat = boat_on(rocky, model=BoatModel(1.5, 0.0, 30.0, can_pivot=False))
    boat.start_path(came)
    assert boat.advance(1000.0) and boat.stopped is None
    boat.start_path(west, 1.9)
    assert (boat.joined_behind, boat.leg_m) == (False, None)
    assert boat.jump_m == pytest.approx(math.hypot(2.0, 3.0), abs=1e-3)
    assert boat.jump_reason == ('it starts 0.00 m from the way the boat came, and no way back '
                                'there keeps its hull off land (a Dubins curve, or a curved '
                                'way round the land, can_pivot false)')
    boat = boat_at_6_5()
    boat.start_path([[2.5, 3.5, 0.0], [10.5, 3.5, 0.0]], 1.9)
    assert (boat.joined_behind, boat.jump_m) == (False, pytest.approx(math.hypot(4.0, 2.0)))
    assert boat.jump_reason == ('it starts 4.47 m from the boat and 2.00 m from the way it came, '
                                'further than a rest does (1.90 m)')
    # A boat that cannot pivot joins at the same point, on a Dubins curve (here a straight).
    boat = boat_at_6_5(BoatModel(1.5, 1.0, 30.0, can_pivot=False))
    boat.start_path(rest, join_within_m=2.0)
    assert (boat.joined_behind, boat.leg_curved, boat.jump_m) == (True, True, 0.0)
    assert (boat.joined_along_m, boat.leg_m) == pytest.approx((4.5, 0.5))


def test_the_boat_node_says_how_either_boat_joined_its_path():
    lake = open_lake(12, 6)
    lake.occupancy[2, 5] = 100  # a rock at (5, 2)
    sliding = BoatSimulation(lake)
    sliding.start_path([[0.5, 1.5], [6.5, 1.5]])
    sliding.advance(6.0, 1.0)  # at (6.5, 1.5) m
    assert how_it_joined(sliding) == ''  # its first path
    sliding.start_path([[6.5, 3.5], [8.5, 3.5]], join_within_m=2.0)
    assert how_it_joined(sliding) == ', joined by a straight leg of 2.0 m from where the boat is'
    sliding.start_path([[0.5, 1.5], [6.5, 1.5], [6.5, 3.5]])
    sliding.advance(5.0, 1.0)  # at (5.5, 1.5) m
    sliding.start_path([[2.5, 1.5], [10.5, 1.5]], join_within_m=2.0)
    assert how_it_joined(sliding) == (', joined 3.0 m along it: it starts on the way the boat '
                                      'came, which it leaves out')
    sliding.start_path([[0.5, 1.5], [6.5, 1.5], [6.5, 3.5]])
    sliding.advance(100.0, 1.0)  # at (6.5, 3.5) m
    sliding.start_path([[4.5, 1.5], [0.5, 1.5]], join_within_m=1.9)
    assert how_it_joined(sliding) == (', joined by its last path backwards of 4.0 m from where '
                                      'the boat is, back to its first pose on the way the boat '
                                      'came')
    steered = boat_on(lake)
    steered.start_path([[0.5, 1.5, 0.0], [6.5, 1.5, 0.0], [6.5, 1.5, math.pi / 2],
                        [6.5, 4.5, math.pi / 2]])
    assert steered.advance(1000.0)
    steered.start_path([[4.5, 1.5, math.pi], [0.5, 1.5, math.pi]], 1.9)
    assert how_it_joined(steered) == (', joined by its last path backwards of 5.0 m from where '
                                      'the boat is, back to its first pose on the way the boat '
                                      'came')
    steered.start_path([[9.5, 0.5, 0.0], [10.5, 0.5, 0.0]], 1.9)  # put there
    assert how_it_joined(steered) == '' and steered.jump_m > 0
    # From (9.5, 0.5) the rock at (5, 2) stands between it and (4.5, 3.5): it sails to
    # (6.5, 3.5), past the rock's corner, and on.
    steered.start_path([[4.5, 3.5, math.pi], [0.5, 3.5, math.pi]], 6.0)
    assert steered.leg_round_land and steered.leg_m == pytest.approx(3.0 * math.sqrt(2) + 2.0)
    assert how_it_joined(steered) == (', joined by straight legs round the land of 6.2 m from '
                                      'where the boat is')
    # A boat that cannot pivot, sailed east past the rock, comes about round it on arcs.
    curving = boat_on(lake, model=BoatModel(1.5, 0.5, 30.0, can_pivot=False))
    curving.start_path([[0.5, 1.5, 0.0], [10.5, 1.5, 0.0]])
    assert curving.advance(1000.0)
    curving.start_path([[3.5, 2.5, math.pi], [0.5, 2.5, math.pi]], 3.0)
    assert curving.leg_round_land and curving.leg_curved and curving.jump_m == 0.0
    assert how_it_joined(curving) == (f', joined by a curved way round the land of '
                                      f'{curving.leg_m:.1f} m from where the boat is, back to '
                                      'its first pose on the way the boat came')


def test_a_polylines_clearance_is_the_exact_distance_to_the_land_squares_and_the_edge():
    lake = open_lake(20, 8)
    lake.occupancy[0, 10] = 100  # the square [10, 11] x [0, 1]
    boat = boat_on(lake, hull=6.0)
    assert boat.polyline_clearance_m([(2.5, 3.5), (17.5, 3.5)]) == pytest.approx(2.5)  # over it
    assert boat.polyline_clearance_m([(4.0, 5.0), (8.0, 3.0)]) == \
        pytest.approx(math.hypot(2.0, 2.0))
    # Land and edge further than half the hull (3 m) are measured as that far.
    assert boat.polyline_clearance_m([(5.0, 4.0), (8.0, 4.0)]) == pytest.approx(3.0)
    assert boat.polyline_clearance_m([(2.0, 7.5), (3.0, 7.5)]) == pytest.approx(0.5)  # the edge
    assert boat.polyline_clearance_m([(2.0, 8.5), (3.0, 7.5)]) == 0.0
    # Every piece counts: the second comes within 1.5 m of the square, the first 2.5 m.
    assert boat.polyline_clearance_m([(8.0, 3.5), (12.0, 3.5), (12.0, 2.0)]) == \
        pytest.approx(math.hypot(1.0, 1.0))
    assert boat.polyline_clearance_m([(10.5, 2.5)]) == pytest.approx(1.5)  # one point


def test_a_boat_that_cannot_pivot_joins_a_new_path_on_a_dubins_curve():
    model = BoatModel(1.5, 1.0, 30.0, can_pivot=False)
    boat = boat_on(open_lake(20, 8), model=model)
    boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    before = boat.time_s
    # The rest begins 2 m to the left, heading back: a half circle of the 1 m radius, in
    # ceil(pi / 0.25) = 13 chords (poses a quarter of the tool apart at most).
    boat.start_path([[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]], join_within_m=3.0)
    assert boat.leg_curved and boat.leg_m == pytest.approx(26 * math.sin(math.pi / 26))
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((2.5, 4.5), abs=1e-3)
    track = np.array(boat.track)
    steps = np.hypot(*np.diff(track[:, :2], axis=0).T)
    turns = np.abs(np.angle(np.exp(1j * np.diff(track[:, 2]))))
    # It never turned on the spot, never tighter than its radius, and its track never jumps.
    assert steps.max() < 0.2 and (steps[turns > 1e-9] > 1e-6).all()
    assert (turns <= steps / 1.0 + 1e-9).all()
    # It stayed near the half circle about (10.5, 3.5) (at its radius it runs a little wide),
    # or on the lane after it.
    distances = np.hypot(track[:, 0] - 10.5, track[:, 1] - 3.5)
    on_curve = (track[:, 0] >= 10.5 - 1e-6) & (np.abs(distances - 1.0) < 0.1)
    assert (on_curve | np.isclose(track[:, 1], 4.5, atol=0.1)).all()
    assert boat.max_cross_track_m < 0.1
    # The half circle is 3.14 m at most the yaw rate times the radius (0.52 m/s): 6 s or more.
    assert boat.time_s - before > math.pi / (math.radians(30.0) * 1.0) + 8.0 / 1.5
    assert boat.pivots_it_cannot_make == []


def test_a_boat_that_cannot_pivot_does_not_join_a_path_its_curve_would_take_onto_land():
    lake = open_lake(20, 8)
    lake.occupancy[2:5, 11:] = 100  # land where the half circle would swing out
    for can_pivot in (False, True):
        boat = boat_on(lake, model=BoatModel(1.5, 1.0, 30.0, can_pivot=can_pivot), hull=0.5)
        boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
        assert boat.advance(1000.0)
        boat.start_path([[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]], join_within_m=3.0)
        if can_pivot:
            # The straight leg up x = 10.5 keeps 0.5 m from that land: a boat that pivots joins.
            assert boat.leg_m == pytest.approx(2.0) and not boat.leg_curved
        else:
            assert boat.leg_m is None and boat.track[0] == (10.5, 4.5, math.pi)


def test_a_boat_that_cannot_pivot_joins_on_a_curve_only_with_room_to_run_a_little_wide():
    # The half circle about (10.5, 3.5) reaches x = 11.5.  With land from x = 12 it would run
    # exactly half the hull (0.5 m) from it, where pursuit running wide stopped the boat for
    # good: it needs a tenth of the tool (0.1 m) more, or it is put on the first pose.
    model = BoatModel(1.5, 1.0, 30.0, can_pivot=False)
    for land_from, joined in ((12, False), (13, True)):
        lake = open_lake(20, 8)
        lake.occupancy[:, land_from:] = 100
        boat = boat_on(lake, model=model)
        boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
        assert boat.advance(1000.0)
        boat.start_path([[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]], join_within_m=3.0)
        assert boat.leg_curved == joined and (boat.jump_m == 0.0) == joined
        if joined:
            assert boat.polyline_clearance_m(boat._points[:14]) >= 0.6
            assert boat.advance(1000.0) and boat.stopped is None
    # Open water, and a hull of two cells: the land within half the hull and that tenth is
    # measured, not only within half the hull (which held the curve to 1 m and refused it).
    boat = boat_on(open_lake(20, 8), model=model, hull=2.0)
    boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    boat.start_path([[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]], join_within_m=3.0)
    assert boat.leg_curved and boat.jump_m == 0.0
    # A curve that does not turn is a straight leg, which the boat holds: exactly half the
    # hull from land is enough for it.
    lake = open_lake(20, 8)
    lake.occupancy[:2, :] = 100  # land to y = 2 m, half the hull from the lane at y = 2.5 m
    boat = boat_on(lake, model=model)
    boat.start_path([[2.5, 2.5, 0.0], [6.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    boat.start_path([[8.5, 2.5, 0.0], [14.5, 2.5, 0.0]], join_within_m=3.0)
    assert boat.leg_curved and boat.leg_m == pytest.approx(2.0) and boat.jump_m == 0.0
    assert boat.advance(1000.0) and boat.stopped is None


def test_a_pose_that_repeats_the_one_before_is_no_pivot_the_boat_stops_at():
    # The end of one fillet and the start of the next are one pose, given twice.  The boat
    # sails on through it, as it does where the path gives it once: the same run exactly.
    for model in (BoatModel(1.5, 0.0, 30.0), BoatModel(1.5, 1.0, 30.0, can_pivot=False)):
        once, twice = boat_on(open_lake(20, 5), model=model), boat_on(open_lake(20, 5),
                                                                      model=model)
        once.start_path([[2.5, 2.5, 0.0], [6.5, 2.5, 0.0], [14.5, 2.5, 0.0]])
        twice.start_path([[2.5, 2.5, 0.0], [6.5, 2.5, 0.0], [6.5, 2.5, 0.0], [14.5, 2.5, 0.0]])
        assert once.advance(1000.0) and twice.advance(1000.0)
        assert twice.time_s == once.time_s and twice.track == once.track
        # At cruise speed all the way but the braking onto the end: no stop at x = 6.5.
        assert once.time_s < 12.0 / 1.5 + 2.0
        # A pivot of the path (a turn on the spot, two headings at one point) still stops it.
        pivot = boat_on(open_lake(20, 5), model=model)
        pivot.start_path([[2.5, 2.5, 0.0], [6.5, 2.5, 0.0], [6.5, 2.5, 0.5], [14.5, 2.5, 0.5]])
        assert pivot.advance(1000.0) and pivot.time_s > once.time_s


def test_a_boat_that_cannot_pivot_joins_further_along_a_path_whose_first_pose_it_cannot_reach():
    # A channel 2 m wide (y from 2 to 4); the hull's half, 0.25 m, leaves the centre 1.5 m.
    lake = open_lake(20, 6)
    lake.occupancy[[0, 1, 4, 5], :] = 100
    boat = boat_on(lake, model=BoatModel(1.5, 1.0, 30.0, can_pivot=False), hull=0.5)
    boat.start_path([[17.5, 2.5, math.pi], [10.5, 2.5, math.pi]])
    assert boat.advance(1000.0)
    # The rest starts half a metre to the side, the same way: no Dubins curve of radius 1 m
    # reaches that pose in 2 m of water, but an S-bend reaches the lane 1.32 m on or more.
    boat.start_path([[10.5, 3.0, math.pi], [2.5, 3.0, math.pi]], join_within_m=3.0)
    assert boat.leg_curved and boat.jump_m == 0.0
    assert 2.0 * math.sqrt(1.0 - 0.75 ** 2) <= boat.joined_along_m <= 3.0 + 4.0
    assert boat.advance(1000.0) and boat.stopped is None
    assert (boat.x, boat.y) == pytest.approx((2.5, 3.0), abs=1e-3)
    track = np.array(boat.track)
    assert np.hypot(*np.diff(track[:, :2], axis=0).T).max() < 0.2
    assert boat.polyline_clearance_m(track[:, :2]) >= 0.25
    # Where it cannot reach the path at all (land 0.8 m ahead of a boat that must come
    # about), it is put on the first pose, and says how far.
    lake.occupancy[:, 12:] = 100
    boat = boat_on(lake, model=BoatModel(1.5, 1.0, 30.0, can_pivot=False), hull=0.5)
    boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    boat.start_path([[10.5, 3.0, math.pi], [2.5, 3.0, math.pi]], join_within_m=3.0)
    assert boat.leg_m is None and boat.jump_m == pytest.approx(0.5, abs=1e-3)


def test_a_boat_that_cannot_pivot_says_where_the_path_made_it_turn_on_the_spot():
    path = [[1.5, 1.5, 0.0], [6.5, 1.5, 0.0], [6.5, 1.5, math.pi / 2], [6.5, 4.5, math.pi / 2]]
    boat = boat_on(open_lake(10, 6), model=BoatModel(1.5, 1.0, 30.0, can_pivot=False))
    boat.start_path(path)
    assert boat.advance(1000.0) and boat.stopped is None
    assert boat.pivots_it_cannot_make == [pytest.approx((6.5, 1.5), abs=1e-3)]
    assert 'turned on the spot at 1 pivot of its paths' in boat.summary()
    # A boat that can pivot turns there as the path says, and nothing is said.
    able = boat_on(open_lake(10, 6), model=BoatModel(1.5, 1.0, 30.0))
    able.start_path(path)
    assert able.advance(1000.0) and able.pivots_it_cannot_make == []
    assert 'turned on the spot' not in able.summary()


def test_a_cross_current_is_crabbed_against_and_the_line_held():
    boat = boat_on(open_lake(40, 9), current=(0.0, 0.3))
    boat.start_path([[2.5, 4.5, 0.0], [37.5, 4.5, 0.0]])
    assert boat.advance(1000.0) and boat.stopped is None
    # It starts on the path's heading and turns into the current: a few centimetres of drift.
    assert boat.max_cross_track_m < 0.1
    # Braking to the last pose at a constant deceleration turns the crab angle faster than the
    # yaw rate follows in the last metre: it ends 4.3 cm off the line.
    assert abs(boat.cross_track_m) == pytest.approx(0.043, abs=1e-3)
    # At cruise speed the heading points into the current by asin(0.3 / 1.5).
    yaws = [yaw for _, _, yaw in boat.track]
    assert np.median(yaws) == pytest.approx(-math.asin(0.3 / 1.5), abs=1e-3)


def test_a_boat_given_another_speed_and_current_as_it_sails_sails_on_with_them():
    boat = boat_on(open_lake(80, 9), model=BoatModel(1.5, 0.5, 30.0))
    boat.start_path([[2.5, 4.5, 0.0], [77.5, 4.5, 0.0]])
    boat.advance(10.0)
    x, time_s = boat.x, boat.time_s
    assert boat.speed == pytest.approx(1.5) and boat.lookahead_m == 0.25
    boat.change_boat(BoatModel(3.0, 2.0, 30.0), (0.0, 0.3))
    assert boat.lookahead_m == 0.5 and boat.current == (0.0, 0.3)
    boat.advance(10.0)
    # On along the same straight, from where it was, at the new speed over the ground: the
    # water speed that makes 3 m/s along x against 0.3 m/s across it.  (Less than a step of
    # the time handed out is owed to the next call.)
    assert boat.time_s - time_s == pytest.approx(10.0, abs=0.1 / 1.5)
    assert (boat.x - x) / (boat.time_s - time_s) == pytest.approx(3.0, abs=0.05)
    assert boat.stopped is None and boat.max_cross_track_m < 0.1
    # It heads into the current by asin(0.3 / 3).
    assert boat.yaw == pytest.approx(-math.asin(0.3 / 3.0), abs=1e-3)
    with pytest.raises(PlanningInputError, match='two finite numbers'):
        boat.change_boat(BoatModel(1.0, 1.0, 30.0), (math.nan, 0.0))
    assert boat.model == BoatModel(3.0, 2.0, 30.0) and boat.current == (0.0, 0.3)


def test_a_pivot_in_a_current_ends_on_the_heading_that_holds_the_next_line():
    # East, a pivot, then north across a current from the west: it turns on the spot to the
    # heading that sails north over the ground at cruise speed, asin(0.3 / 1.5) west of north.
    boat = boat_on(open_lake(10, 20), current=(0.3, 0.0))
    boat.keep_track = True
    boat.start_path([[1.5, 1.5, 0.0], [6.5, 1.5, 0.0], [6.5, 1.5, math.pi / 2],
                     [6.5, 18.5, math.pi / 2]])
    assert boat.advance(1000.0) and boat.stopped is None
    track = np.array(boat.track)
    pivoted = track[track[:, 1] < 1.5]
    # Braking onto the pivot with the current behind it, it stops 3 cm past it.
    assert pivoted[-1, :2] == pytest.approx((6.5308, 1.4975), abs=1e-4)
    assert pivoted[-1, 2] == pytest.approx(math.pi / 2 + math.asin(0.2), abs=1e-12)
    # Set off on the path's heading instead, the current took it 8.0 cm east of the lane.
    lane = track[(track[:, 1] > 1.6) & (track[:, 1] < 17.5)]
    assert np.abs(lane[:, 0] - 6.5).max() < 0.028


@pytest.mark.parametrize('current', [(0.3, -0.1), (0.3, 0.0), (0.3, 0.1), (0.5, 0.2)])
def test_a_boat_with_no_margin_crabs_to_a_lane_end_a_current_sets_it_toward(current):
    # Land from x = 18: the lane ends half the hull from it, and the current sets the boat
    # onto it.  Braking there it cannot hold the line on its heading alone; stepping back to
    # the path it crabs into the current, and ends the lane with its hull off land.
    lake = open_lake(20, 5)
    lake.occupancy[:, 18:] = 100
    boat = boat_on(lake, current=current)
    boat.keep_track = True
    boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0], [17.5, 2.5, math.pi],
                     [2.5, 2.5, math.pi]])
    assert boat.advance(1000.0) and boat.stopped is None
    assert boat.polyline_clearance_m(np.array(boat.track)[:, :2]) >= 0.5 - 1e-9
    assert boat.max_cross_track_m < 0.1
    # It sailed the lane both ways: 30 m, at 1.5 m/s 20 s, and the pivot and braking.
    assert 29.9 < boat.distance_m < 31.0
    assert 20.0 < boat.time_s < 40.0


def test_a_current_stronger_than_the_boat_stops_it_and_says_so():
    boat = boat_on(open_lake(20, 5), current=(0.0, 2.0))
    boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
    assert boat.advance(100.0)
    assert boat.stopped == 'the current is stronger than the boat: it cannot hold its course'


def test_a_boat_that_makes_no_headway_stops_after_a_minute_and_says_so():
    # A current against the lane exactly as fast as the boat: it holds its place, clear of
    # land, and would for ever.
    boat = boat_on(open_lake(20, 5), current=(-1.5, 0.0))
    boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
    assert boat.stall_s == 60.0
    assert boat.advance(1000.0)
    assert boat.stopped.startswith('it made good less than 0.1 tool widths along the path in '
                                   '60 s: the guard against land held it back at (2.5, 2.5)')
    assert 60.0 < boat.time_s < 60.1
    # A boat slow to turn is not stalled by a half turn on the spot of 180 s: two full turns
    # at 1 deg/s is 720 s.
    slow = boat_on(open_lake(20, 5), model=BoatModel(1.5, 0.0, 1.0))
    assert slow.stall_s == pytest.approx(720.0)
    slow.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0], [10.5, 2.5, math.pi],
                     [3.5, 2.5, math.pi]])
    assert slow.advance(10000.0) and slow.stopped is None


def test_the_hull_never_touches_land_and_the_boat_stops_instead():
    # A lane exactly half the hull from the map's edge, and a current pushing to the edge.
    boat = boat_on(open_lake(20, 3), current=(0.0, -0.2), hull=1.0)
    boat.start_path([[0.5, 0.5, 0.0], [19.5, 0.5, 0.0]])
    boat.advance(1000.0)
    assert boat.stopped is None or 'within 0.5 m of land' in boat.stopped
    assert min(boat.land_distance(x, y) for x, y, _ in boat.track) >= 0.5 - 1e-9


def u_turn(radius, x0=10.0, x1=50.0, y0=20.0, pieces=64):
    """Poses of a lane along +x, a left half circle of ``radius``, and a lane back."""
    yaws = np.linspace(0.0, math.pi, pieces + 1)
    arc = np.column_stack([x1 + radius * np.sin(yaws), y0 + radius * (1 - np.cos(yaws)), yaws])
    return np.vstack([[[x0, y0, 0.0]], arc, [[x0, y0 + 2 * radius, math.pi]]])


def worst_u_turn_error(model, radius, tool, hull):
    """Return the largest cross-track error of ``u_turn(radius)`` in 0.3 m/s from 4 sides."""
    errors = []
    for current in ((0.3, 0.0), (0.0, 0.3), (-0.3, 0.0), (0.0, -0.3)):
        boat = boat_on(open_lake(100, 60), model, tool=tool, hull=hull, current=current)
        boat.start_path(u_turn(radius))
        assert boat.advance(1000.0) and boat.stopped is None
        errors.append(boat.max_cross_track_m)
    return max(errors)


# A 6 m boat at 30 deg/s turns at its radius at cruise speed: over the ground a half circle of
# its own 6 m needs it to turn tighter than 6 m through the water where it runs downstream, so
# it runs wide, and 6 x (1 + 0.3 / 1.5)^2 = 8.64 m does not.  The default boat on 2 m cells (1
# m) turns at its radius at 0.52 m/s at most: at 1 x (1 + 0.3 / 1.5)^2 = 1.44 m it was carried
# 1.975 m outside the half circle with the current behind it.  Its path turns at 2.47 m, and on
# each piece it goes no faster than its crab heading can turn as the piece does; sailed at the
# still-water curve speeds, 2.47 m was 1.529 m off.
@pytest.mark.parametrize('radius_m, tool_m, hull_m, tighter_m, wide_by_m, held_within_m', [
    (6.0, 6.0, 4.0, 6.0, 3.0, 0.5), (1.0, 2.0, 2.0, 1.44, 1.9, 0.1)])
def test_a_turn_planned_for_the_current_is_held_and_a_tighter_one_is_not(
        radius_m, tool_m, hull_m, tighter_m, wide_by_m, held_within_m):
    model = BoatModel(1.5, radius_m, 30.0, 0.3).resolved(tool_m)
    assert worst_u_turn_error(model, tighter_m, tool_m, hull_m) > wide_by_m
    assert worst_u_turn_error(model, model.path_turn_radius_m, tool_m, hull_m) < held_within_m


def test_turns_too_tight_for_the_boat_in_its_current_are_named_with_both_radii():
    model = BoatModel(1.5, 6.0, 30.0).resolved(6.0)
    lake = open_lake(100, 60)
    # Chords of a 6 m arc give its radius back: 6 m exactly, up to rounding.
    assert boat_on(lake, model, 6.0, 4.0).turns_too_tight(u_turn(6.0)) is None
    tightest, holdable = boat_on(lake, model, 6.0, 4.0, (0.0, 0.3)).turns_too_tight(u_turn(6.0))
    assert tightest == pytest.approx(6.0, rel=1e-12)
    assert holdable == pytest.approx(6.0 * 1.2 ** 2, rel=1e-12)
    assert boat_on(lake, model, 6.0, 4.0, (0.0, 0.3)).turns_too_tight(u_turn(8.64)) is None
    assert boat_on(lake, model, 6.0, 4.0, (-0.3, 0.4)).turns_too_tight(u_turn(8.64)) is not None
    assert boat_on(lake, model, 6.0, 4.0, (0.0, 1.5)).turns_too_tight(u_turn(100.0)) == \
        pytest.approx((100.0, math.inf))
    # Straight runs and pivots have no radius to be too tight.
    pivot = [[10.0, 20.0, 0.0], [30.0, 20.0, 0.0], [30.0, 20.0, math.pi / 2],
             [29.0, 21.0, math.pi]]
    assert boat_on(lake, model, 6.0, 4.0, (0.0, 0.3)).turns_too_tight(pivot[:3]) is None
    # A quarter turn over a chord of sqrt(2) m is an arc of 1 m.
    assert boat_on(lake, model, 6.0, 4.0).turns_too_tight(pivot) == pytest.approx((1.0, 6.0))


def test_steer_sails_a_lake_with_a_current_and_stays_off_land():
    lake_map = load_map(PAPER_LAKE_YAML.parent / 'demo_lake.yaml')
    boat = BoatGeometry(6.0, 4.0, 2.0)
    route = plan_coverage(lake_map, boat=boat)
    sailed = sail_route(route, lake_map, BoatModel(turn_radius_m=6.0, current_mps=0.3))
    # Across the lanes, which run along x.
    report = steer(route, lake_map, sailed, (0.0, 0.3))
    assert report.finished and report.stopped is None
    # The hull keeps its 2 m from land along the whole track, with the margin to spare.
    assert report.lowest_clearance_m >= 2.0
    # The target in a 0.3 m/s current: within half the tool width of the path.
    assert report.max_cross_track_m <= 3.0
    assert report.rms_cross_track_m < 1.5
    assert report.swept_coverage > 0.95
    assert report.time_s > sailed.time_floor_s


def test_a_boat_with_no_margin_sails_the_paper_lake_to_the_end_by_its_path_itself():
    paper_lake = load_map(PAPER_LAKE_YAML)
    route = plan_coverage(paper_lake)
    sailed = sail_route(route, paper_lake, BoatModel())
    report = steer(route, paper_lake, sailed)
    # Lanes exactly half the hull from land leave no room for pursuit's tracking error: where
    # its step would cut inside, the boat sails the path itself, or turns on the spot to it.
    assert report.finished and report.stopped is None
    assert report.lowest_clearance_m >= 0.5 - 1e-9
    assert report.coverage == 1.0
    assert report.recovery_turns > 0
    assert report.time_s >= sailed.estimated_time_s


def test_a_run_is_the_same_however_its_time_is_handed_out():
    # A node hands the boat its wall clock's ticks; the run must not depend on them.  In a
    # current, on lanes half the hull from land, the boat recovers again and again.
    paper_lake = load_map(PAPER_LAKE_YAML)
    route = plan_coverage(paper_lake)
    model = BoatModel(current_mps=0.3)
    sailed = sail_route(route, paper_lake, model)
    boats = [SteeringBoat(route.grid.lake_map, paper_lake, sailed.model, 1.0, 1.0, (0.3, 0.0))
             for _ in range(2)]
    for boat in boats:
        boat.start_path(sailed.poses)
    assert boats[0].advance(1000.0) and boats[0].stopped is None
    ticks = np.random.default_rng(7).uniform(0.0, 0.3, size=100_000)
    for seconds in ticks:
        if boats[1].advance(seconds):
            break
    assert boats[0].recovery_turns > 0
    assert boats[1].track == boats[0].track
    assert boats[1].time_s == boats[0].time_s
    assert np.array_equal(boats[1].visit_counts, boats[0].visit_counts)


def test_a_steer_observed_as_it_sails_is_the_same_run_sampled_every_interval():
    paper_lake = load_map(PAPER_LAKE_YAML)
    route = plan_coverage(paper_lake)
    sailed = sail_route(route, paper_lake, BoatModel(current_mps=0.3))
    samples = []

    def observe(boat):
        samples.append((boat.time_s, boat.pose(), boat.finished, len(boat.track)))

    observed = steer(route, paper_lake, sailed, (0.3, 0.0), observe, 2.5)
    assert observed == steer(route, paper_lake, sailed, (0.3, 0.0))
    assert observed.finished and observed.recovery_turns > 0
    times = [time_s for time_s, _, _, _ in samples]
    # First on the path's first pose; then every 2.5 s, less at most one step's time (0.0667
    # s) owed to the next call; last on the step it ended on.
    assert times[0] == 0.0 and samples[0][1] == tuple(sailed.poses[0])
    assert times[-1] == observed.time_s and samples[-1][2]
    assert [finished for _, _, finished, _ in samples[:-1]] == [False] * (len(samples) - 1)
    gaps = np.diff(times[:-1])
    assert np.all((gaps > 2.5 - 0.07) & (gaps < 2.5 + 0.07)), gaps
    assert len(samples) == math.ceil(observed.time_s / 2.5) + 1
    assert [length for *_, length in samples] == sorted(length for *_, length in samples)


def test_time_handed_to_a_boat_that_is_done_is_not_sailed_on_its_next_path():
    boat = boat_on(open_lake(20, 5))
    boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    # A node's ticks go on while the boat waits for a path.
    assert boat.advance(500.0)
    done_at = boat.time_s
    boat.start_path([[17.5, 2.5, math.pi], [2.5, 2.5, math.pi]])
    assert not boat.advance(1.0)
    # One second of the new path, give or take a step of a tenth of the tool at 1.5 m/s.
    assert boat.time_s - done_at == pytest.approx(1.0, abs=0.1 / 1.5)


def test_a_deadline_stops_the_steps_and_the_rest_of_the_time_is_not_sailed():
    # The boat node's tick gives the boat a deadline: a time_scale faster than the machine
    # steps it must not make each tick longer than the last.
    boats = [boat_on(open_lake(20, 5)) for _ in range(2)]
    for boat in boats:
        boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
    calls = []

    def clock():
        calls.append(None)
        return float(len(calls))

    # The clock reads 1, 2, 3 before the first three steps, and 4 >= 4 before the fourth.
    assert not boats[0].advance(1000.0, deadline=4.0, clock=clock)
    step_s = 0.1 / 1.5
    assert len(calls) == 4
    assert boats[0].time_s == pytest.approx(3 * step_s)
    assert boats[0].unsailed_s == pytest.approx(1000.0 - 3 * step_s)
    # What was not sailed is not owed: the next second is one second, give or take a step.
    assert not boats[0].advance(1.0)
    assert boats[0].unsailed_s == 0.0
    assert boats[0].time_s == pytest.approx(3 * step_s + 1.0, abs=step_s)
    # The run stays the one an undeadlined boat sails, step for step.
    assert boats[0].advance(1000.0) and boats[1].advance(1000.0)
    assert boats[0].track == boats[1].track and boats[0].time_s == boats[1].time_s


def test_progress_counts_only_the_water_of_the_real_lake_when_one_is_given():
    # The boat node with a truth map: a rock the map shows as water is no water left unswept.
    lake = open_lake(20, 5)
    real_water = lake.water.copy()
    real_water[4, 10] = False
    boat = SteeringBoat(lake, lake, BoatModel(1.5, 0.0, 30.0), 1.0, 1.0, sweepable=real_water)
    boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
    assert boat.advance(1000.0)
    visited = int((boat.visit_counts > 0).sum())
    assert visited == 16 and boat.visit_counts[2, 2:18].all()
    assert int(boat.reachable.sum()) == 99 and not boat.reachable[4, 10]
    assert boat.progress() == visited / 99
    # Without it (the truth not yet read, say), all of the map's water counts.
    boat.set_sweepable(None)
    assert int(boat.reachable.sum()) == 100 and boat.progress() == visited / 100


def test_a_tool_wider_than_the_hull_sweeps_no_rock_of_the_land_map_the_grid_shows_as_water():
    # The boat node with a truth map: the hull keeps half a metre off a rock at (10, 3), and
    # the 3 m tool reaches over it, but the rock is not swept: its neighbours are.
    grid = open_lake(20, 5)
    truth = open_lake(20, 5)
    truth.occupancy[3, 10] = 100
    for land_map, rock_visits in ((grid, 1), (truth, 0)):
        boat = SteeringBoat(grid, land_map, BoatModel(1.5, 0.0, 30.0), 3.0, 1.0)
        # Along y = 2.5 m: the hull keeps exactly half a metre from the rock's square.
        boat.start_path([[2.5, 2.5, 0.0], [17.5, 2.5, 0.0]])
        assert boat.advance(1000.0) and boat.stopped is None
        assert boat.visit_counts[1:3, 2:18].tolist() == [[1] * 16] * 2
        assert boat.visit_counts[3, 2:18].tolist() == [1] * 8 + [rock_visits] + [1] * 7
        assert boat.visit_counts.sum() == 47 + rock_visits


def test_a_step_past_a_land_corner_is_measured_along_its_whole_length():
    # One land cell, the square [5, 6] x [5, 6]; the hull keeps 0.5 m.  A step across the
    # corner's diagonal, 0.45 m from the corner at its middle: both ends are 0.718 m off.
    lake = open_lake(12, 12)
    lake.occupancy[5, 5] = 100
    boat = boat_on(lake)
    t, s = 0.45 / math.sqrt(2.0), 0.4
    start, end = (5.0 - t - s, 5.0 - t + s), (5.0 - t + s, 5.0 - t - s)
    assert boat.land_distance(*start) == pytest.approx(t + s)
    assert boat.land_distance(*end) == pytest.approx(t + s)
    assert boat.polyline_clearance_m([start, end]) == pytest.approx(0.45)
    boat.x, boat.y = start
    assert not boat._keeps_clear(*end)
    # Moved a little further from the corner (0.55 m at the middle) the same step is clear.
    t = 0.55 / math.sqrt(2.0)
    boat.x, boat.y = 5.0 - t - s, 5.0 - t + s
    assert boat._keeps_clear(5.0 - t + s, 5.0 - t - s)


def test_a_bad_current_is_refused():
    paper_lake = load_map(PAPER_LAKE_YAML)
    route = plan_coverage(paper_lake)
    with pytest.raises(PlanningInputError, match='the current must be two finite numbers'):
        steer(route, paper_lake, sail_route(route, paper_lake, BoatModel()), (math.nan, 0.0))


def test_a_boat_whose_radius_is_far_beyond_the_lake_is_put_on_a_new_path_it_cannot_curve_to():
    # No Dubins curve of 1e9 m stays on a 20 x 8 m lake: none is made (OMPL's come apart, and
    # a true one would be gigabytes of poses), so the boat is put on the path's first pose.
    boat = boat_on(open_lake(20, 8), model=BoatModel(1.5, 1e9, 30.0, can_pivot=False))
    boat.start_path([[2.5, 2.5, 0.0], [10.5, 2.5, 0.0]])
    assert boat.advance(1000.0) and boat.stopped is None
    boat.start_path([[10.5, 4.5, math.pi], [2.5, 4.5, math.pi]], join_within_m=3.0)
    assert boat.leg_m is None and boat.jump_m == pytest.approx(2.0, abs=1e-3)
    assert boat.track[0] == (10.5, 4.5, math.pi)

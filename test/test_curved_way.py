"""A way of bounded curvature through the water, for a boat that cannot pivot."""

import math

from conftest import example_count
from hypothesis import given, settings, strategies as st
from lake_coverage.boat_model import BoatModel, piece_lengths_and_turns, turn_radii_m
from lake_coverage.curved_way import curved_way
from lake_coverage.geometry import map_to_grid
from lake_coverage.sailing import dubins_poses, LandClearance
from lake_coverage.steering import SteeringBoat
from lake_coverage.synthetic import walled_lake
import numpy as np
import pytest

#: The default boat: radius 0.5 m, hull 1 m; what a straight keeps and what a turn keeps.
RADIUS_M, STRAIGHT_M, TURNING_M = 0.5, 0.5, 0.6
SPACING_M = 0.25


def search(lake, begin, end, limit_m=50.0):
    """Return ``curved_way`` for the default boat on ``lake``, measured as the boat measures."""
    boat = SteeringBoat(lake, lake, BoatModel(1.5, RADIUS_M, 30.0, can_pivot=False), 1.0, 1.0,
                        (0.0, 0.0))
    return curved_way(begin, end, RADIUS_M, 0.375, SPACING_M, boat.polyline_clearance_m,
                      boat.land_distance, (STRAIGHT_M, TURNING_M), limit_m)


def clearance_of(points, lake):
    """Return the exact least distance of a polyline (map metres) to the lake's land squares."""
    land = LandClearance(lake.water, lake.resolution, lake.shore)
    local = map_to_grid(points[:, :2], lake.origin)
    return float(land.segment_distances(local[:-1], local[1:]).min())


def length_of(poses):
    return float(np.hypot(*np.diff(poses[:, :2], axis=0).T).sum())


def test_in_open_water_the_way_is_the_dubins_curve_a_half_circle_in_seven_chords():
    lake = walled_lake(10, 8)
    way = search(lake, (5.0, 3.0, 0.0), (5.0, 4.0, math.pi))
    # A half circle of 0.5 m (pi / 2 m) at most 0.25 m apart: 7 chords of pi / 7.
    assert len(way) == 8 and length_of(way) == pytest.approx(7.0 * math.sin(math.pi / 14.0))
    assert way[0].tolist() == [5.0, 3.0, 0.0] and way[-1].tolist() == [5.0, 4.0, math.pi]
    assert turn_radii_m(way).min() == pytest.approx(RADIUS_M)


def test_where_a_rock_cuts_the_dubins_curve_the_way_goes_round_it_within_the_radius():
    # The boat sailed east along y = 2.5 m to x = 18.5 m; a rest starts back west at
    # (8.5, 3.5) m, heading west, and the rock at x 12..13 m, y 3..4 m is on the curve there.
    lake = walled_lake(20, 8, rocks=[(11, 2)])
    begin, end = (18.5, 2.5, 0.0), (8.5, 3.5, math.pi)
    dubins = dubins_poses(RADIUS_M, begin, end, SPACING_M)
    assert clearance_of(dubins, lake) < TURNING_M
    way = search(lake, begin, end)
    assert way[0].tolist() == list(begin) and way[-1].tolist() == list(end)
    assert length_of(dubins) <= length_of(way) <= 50.0
    assert turn_radii_m(way).min() >= RADIUS_M * (1.0 - 1e-6)
    lengths, turns = piece_lengths_and_turns(way)
    assert lengths.max() <= 0.375 + 1e-9
    # Every piece keeps half the hull from land, and every piece that turns 0.1 m more.
    assert clearance_of(way, lake) >= STRAIGHT_M - 1e-9
    for index in np.flatnonzero(turns > 1e-9):
        assert clearance_of(way[index:index + 2], lake) >= TURNING_M - 1e-9
    # No longer than asked: the same search limited to a metre less than it finds none.
    assert search(lake, begin, end, length_of(way) - 1.0) is None


def test_a_boat_at_its_clearance_facing_land_has_no_way_forward():
    # Half the hull (0.5 m) from the wall at x = 11 m, heading at it: every piece the boat
    # could sail first (an arc either way, or a straight) brings the hull nearer.
    lake = walled_lake(10, 8)
    assert search(lake, (10.5, 4.5, 0.0), (3.5, 4.5, math.pi)) is None


def test_a_way_longer_than_the_limit_is_not_searched_for():
    lake = walled_lake(10, 8)
    # The half circle is pi / 2 m: a limit under that finds nothing, one over it finds it.
    assert search(lake, (5.0, 3.0, 0.0), (5.0, 4.0, math.pi), 0.5 * math.pi - 0.01) is None
    assert search(lake, (5.0, 3.0, 0.0), (5.0, 4.0, math.pi), 0.5 * math.pi + 0.01) is not None


@settings(max_examples=example_count(40), deadline=None)
@given(rocks=st.lists(st.tuples(st.integers(0, 15), st.integers(0, 9)), max_size=12),
       ends=st.lists(st.tuples(st.floats(1.0, 15.0), st.floats(1.0, 9.0),
                               st.floats(-math.pi, math.pi)), min_size=2, max_size=2))
def test_a_way_found_keeps_the_clearance_turns_within_the_radius_and_ends_on_the_pose(
        rocks, ends):
    lake = walled_lake(16, 10, rocks)
    begin, end = (tuple(float(value) for value in pose) for pose in ends)
    starts_clear = all(clearance_of(np.array([pose[:2], pose[:2]]), lake) >= TURNING_M
                       for pose in (begin, end))
    way = search(lake, begin, end, 40.0) if starts_clear else None
    if way is None:
        return
    assert way[0].tolist() == list(begin) and way[-1].tolist() == list(end)
    assert length_of(way) <= 40.0 + 1e-9
    assert clearance_of(way, lake) >= STRAIGHT_M - 1e-9
    lengths, turns = piece_lengths_and_turns(way)
    for index in np.flatnonzero(turns > 1e-9):
        assert clearance_of(way[index:index + 2], lake) >= TURNING_M - 1e-9
    # A straight way has no turns to measure.
    assert (turn_radii_m(way) >= RADIUS_M * (1.0 - 1e-6)).all()

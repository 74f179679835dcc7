"""The bounds on routes of whole lanes (``lane_bounds``): exact values, and routes above them."""

import math

from conftest import example_count
from hypothesis import given, settings, strategies as st
from lake_coverage.boat_model import BoatModel
from lake_coverage.lane_bounds import come_about_time_s, lane_route_bound, \
    lanes_on_cross_sections, navigable_region
from lake_coverage.maps import LakeMap
import numpy as np
import pytest
import shapely


def test_a_cross_section_counts_the_lane_lines_each_of_its_pieces_is_sure_to_cross():
    # Sections across lanes along x are 4 m long: any lines 1 m apart cross at least 3 inside.
    assert lanes_on_cross_sections(shapely.box(0, 0, 10, 4), 0.0, 1.0, 1.0) == 3
    # Lanes along y: sections along x, 10 m long.
    assert lanes_on_cross_sections(shapely.box(0, 0, 10, 4), math.pi / 2, 1.0, 1.0) == 9
    # Two strips one above the other: a section has pieces of 4 m and 3.5 m, 3 lines each.
    strips = shapely.union(shapely.box(0, 0, 10, 4), shapely.box(0, 6, 10, 9.5))
    assert lanes_on_cross_sections(strips, 0.0, 1.0, 1.0) == 6
    assert lanes_on_cross_sections(shapely.Polygon(), 0.0, 1.0, 1.0) == 0


def test_the_bound_on_a_square_pond_by_hand():
    model = BoatModel()
    bound = lane_route_bound(shapely.box(0, 0, 10, 10), 1.0, model, step_deg=1.0)
    half_step = math.pi / 360
    # The square eroded by 7.07 m x half a degree (1.01 times, and the arcs' 1.0012) is
    # 9.8752 m wide.  Sections of every angle cross 9 lanes, and 10 from 9.5 degrees, where
    # 9.8752 / cos is over 10 m: the route comes about at least 8 times.
    assert bound.lanes_across == 9
    assert bound.turning_deg == 8 * 180.0
    # The lanes are shortest where the boundary's projection on them is longest and the lanes
    # across are still 9: the interval of 8.5 degrees.  Its projection is 20 (cos + sin) there,
    # and grows by at most the perimeter x half a degree over the interval.
    middle = math.radians(8.5)
    projected = 20 * (math.cos(middle) + math.sin(middle)) + 40 * half_step
    assert bound.time_angle_deg == 8.5
    assert bound.lane_length_m == pytest.approx(100 - 0.5 * projected, rel=1e-12)
    assert bound.time_s == pytest.approx((100 - 0.5 * projected) / 1.5 + 8 * 6.0, rel=1e-12)
    assert bound.area_m2 == 100.0


def test_coming_about_after_each_of_ten_lanes_of_a_square_pond():
    # Lanes at least (100 - 0.5 x 40) m long at 1.5 m/s, and 9 come-abouts of 6 s.
    assert come_about_time_s(shapely.box(0, 0, 10, 10), 1.0, 10) == pytest.approx(
        80 / 1.5 + 9 * 6.0, rel=1e-12)
    assert come_about_time_s(shapely.Polygon(), 1.0, 3) == pytest.approx(12.0, rel=1e-12)


def test_an_empty_region_bounds_nothing():
    bound = lane_route_bound(shapely.Polygon(), 1.0)
    assert (bound.lanes_across, bound.turning_deg, bound.time_s) == (0, 0.0, 0.0)


def test_the_navigable_region_keeps_the_clearance_and_the_pieces_a_path_passes():
    water = np.ones((6, 12), dtype=bool)
    water[:, 5] = False
    water[3, 5] = True          # a channel one cell wide joins two ponds
    occupancy = np.where(water, 0, 100).astype(np.int8)
    lake = LakeMap(occupancy, 1.0)
    # With 0.5 m of clearance the channel is a line: the ponds are pieces of their own.
    left = navigable_region(lake, 0.5, [[2.5, 3.0]])
    # The left pond, and the round mouth of the channel that no boat centre can enter.
    min_x, min_y, max_x, max_y = left.bounds
    assert (min_x, min_y, max_y) == pytest.approx((0.5, 0.5, 5.5), abs=1e-3)
    assert 4.5 < max_x < 5.0
    both = navigable_region(lake, 0.5, [[2.5, 3.0], [5.5, 3.5], [8.0, 3.0]])
    # The ponds eroded, 4 x 5 m and 5 x 5 m, and the two mouths.
    assert 20.0 < left.area < 20.3
    assert 45.0 < both.area < 45.6
    assert navigable_region(lake, 3.5, [[2.5, 3.0]]).is_empty


@settings(max_examples=example_count(12))
@given(length=st.floats(5.0, 40.0), width=st.floats(2.0, 12.0), turned=st.floats(0.0, 180.0),
       tool=st.sampled_from([0.5, 1.0, 2.0]))
def test_a_boustrophedon_along_a_rectangle_is_never_quicker_than_the_bound(
        length, width, turned, tool):
    # Lanes along the long side: ceil(width / tool) whole lanes, joined by a pivot, one tool
    # width's leg and a pivot.  The bound holds for every whole-lane route, this one too.
    model = BoatModel()
    rectangle = shapely.affinity.rotate(shapely.box(0, 0, length, width), turned, origin=(0, 0))
    bound = lane_route_bound(rectangle, tool, model)
    lanes = math.ceil(width / tool)
    come_about_s = math.pi / math.radians(model.yaw_rate_dps)
    route_s = lanes * length / model.speed_mps \
        + (lanes - 1) * (come_about_s + tool / model.speed_mps)
    assert bound.turning_deg <= 180.0 * (lanes - 1)
    assert bound.time_s <= route_s
    assert come_about_time_s(rectangle, tool, lanes, model) <= route_s
    # And the bound is not empty: it counts at least the lanes that fit across the narrower
    # side once the rectangle is eroded by half a degree's turn of its half diagonal.
    epsilon = math.hypot(length, width) / 2 * math.radians(0.5) * 1.01 * 1.001
    narrower = min(length, width)
    assert bound.lanes_across >= math.ceil((narrower - 2 * epsilon) / tool) - 1

"""Shore clearance, the tool-width coverage grid and what a route sweeps on it."""

import math

from conftest import example_count, record_reliability
from hypothesis import given, settings, strategies as st
from lake_coverage import coverage_grid, shore
from lake_coverage.coverage_grid import BoatGeometry, build_coverage_grid, inflate_obstacles
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import cell_centres, points_to_cells
from lake_coverage.maps import LakeMap
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.route import route_problems
from lake_coverage.sailing import LandClearance
import numpy as np
import pytest
from scipy import ndimage


def lake(rows, resolution=1.0, origin=(0.0, 0.0, 0.0)):
    """Return a LakeMap drawn top row first: '#' land, '?' unknown, '.' water."""
    values = {'#': 100, '?': -1, '.': 0}
    occupancy = np.array([[values[c] for c in row] for row in reversed(rows)], dtype=np.int8)
    return LakeMap(occupancy, resolution, origin)


def cells_of(mask):
    """Return the sorted (x, y) cells where ``mask`` is True."""
    ys, xs = np.nonzero(mask)
    return sorted(zip(xs.tolist(), ys.tolist()))


def brute_force_clearance(water):
    """Distance, cells, from each cell centre to the nearest non-water square or the map's edge."""
    padded = np.pad(water, 1, constant_values=False)
    obstacle_y, obstacle_x = np.nonzero(~padded)
    height, width = water.shape
    distance = np.zeros(water.shape)
    for y in range(height):
        for x in range(width):
            gap_x = np.maximum(np.abs(obstacle_x - (x + 1)) - 0.5, 0.0)
            gap_y = np.maximum(np.abs(obstacle_y - (y + 1)) - 0.5, 0.0)
            distance[y, x] = np.hypot(gap_x, gap_y).min()
    return distance


def test_a_clearance_of_half_a_cell_or_less_keeps_all_the_water():
    water = lake(['.#.', '...', '?..']).water
    for clearance in (0.0, 0.3, 0.5):
        assert np.array_equal(inflate_obstacles(water, clearance), water)


def test_clearance_is_measured_to_the_squares_of_land_not_their_centres():
    water = np.ones((21, 21), dtype=bool)
    water[10, 10] = False
    # Within 3 cells of the land cell, away from the map's edge.
    window = np.zeros_like(water)
    window[7:14, 7:14] = True
    # Clearance 1: the 4 side neighbours (0.5 away) and the 4 diagonal ones (0.71 away) go;
    # a cell's centre 1 cell from land's centre would have kept them all.
    unsafe = window & water & ~inflate_obstacles(water, 1.0)
    assert cells_of(unsafe) == [(9, 9), (9, 10), (9, 11), (10, 9), (10, 11), (11, 9), (11, 10),
                                (11, 11)]
    # Clearance 1.6: also the cells 1.5 and 1.58 away, but not those 2.12 away.
    unsafe = window & water & ~inflate_obstacles(water, 1.6)
    expected = [(10 + dx, 10 + dy) for dx in range(-2, 3) for dy in range(-2, 3)
                if (dx, dy) != (0, 0) and (abs(dx), abs(dy)) != (2, 2)]
    assert cells_of(unsafe) == sorted(expected)


def test_the_map_edge_is_kept_clear_like_land():
    water = np.ones((7, 7), dtype=bool)
    # Centres 0.5 from the edge go at a clearance of 1, centres 1.5 away stay up to 1.5.
    for clearance in (1.0, 1.5):
        assert cells_of(inflate_obstacles(water, clearance)) == \
            [(x, y) for x in range(1, 6) for y in range(1, 6)]
    assert cells_of(inflate_obstacles(water, 1.6)) == \
        [(x, y) for x in range(2, 5) for y in range(2, 5)]


@settings(max_examples=example_count(150))
@given(seed=st.integers(0, 2**32 - 1), width=st.integers(1, 30), height=st.integers(1, 30),
       density=st.sampled_from([0.02, 0.1, 0.3]), clearance=st.floats(0.0, 6.0),
       band_rows=st.integers(1, 8))
def test_inflation_matches_a_brute_force_distance_on_random_maps(
        seed, width, height, density, clearance, band_rows):
    water = np.random.default_rng(seed).random((height, width)) >= density
    expected = water & (brute_force_clearance(water) >= clearance - 1e-9)
    # Small bands, so that maps of a few rows cross band boundaries as large ones do.
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(coverage_grid, '_BAND_ROWS', band_rows)
        assert np.array_equal(inflate_obstacles(water, clearance), expected)
    record_reliability('random maps inflated against a brute-force distance (hypothesis)', 1,
                       'exactly the water whose centre keeps the clearance')


def test_the_default_boat_plans_on_the_map_grid(paper_lake):
    grid = build_coverage_grid(paper_lake)
    assert grid.is_map_grid
    assert np.array_equal(grid.navigable, paper_lake.water)
    assert grid.boat == BoatGeometry(1.0, 1.0, 0.0)
    assert grid.areas.as_dict() == {'water_m2': 33.0, 'clearance_m2': 0.0, 'footprint_m2': 0.0,
                                    'unsweepable_m2': 0.0, 'navigable_m2': 33.0}
    route = plan_coverage(paper_lake)
    assert route.metrics.revisits == 0
    assert route.sweep.footprint_coverage == 1.0 and route.sweep.swept_m2 == 33.0


def test_a_tool_cell_counts_as_navigable_only_if_its_whole_square_is_safe():
    lake_map = lake(['......',
                     '...#..',
                     '......',
                     '......'], resolution=0.5)
    grid = build_coverage_grid(lake_map, BoatGeometry(tool_width_m=1.0, hull_width_m=0.5))
    assert grid.navigable.shape == (2, 3)
    assert cells_of(~grid.navigable) == [(1, 1)]
    assert grid.areas.as_dict() == {'water_m2': 5.75, 'clearance_m2': 0.0, 'footprint_m2': 0.75,
                                    'unsweepable_m2': 0.75, 'navigable_m2': 5.0}
    assert grid.lake_map.resolution == 1.0


def test_a_tool_cell_that_would_stick_out_of_the_map_is_not_navigable():
    lake_map = lake(['....', '....', '....'])
    grid = build_coverage_grid(lake_map, BoatGeometry(tool_width_m=1.5))
    assert grid.navigable.tolist() == [[True, True, False], [True, True, False]]
    assert grid.areas.navigable_m2 == 9.0 and grid.areas.footprint_m2 == 3.0


def test_a_tool_narrower_than_a_map_cell_splits_each_cell():
    lake_map = lake(['...', '.#.'], resolution=1.0, origin=(10.0, -4.0, 0.0))
    boat = BoatGeometry(tool_width_m=0.5, hull_width_m=0.5)
    grid = build_coverage_grid(lake_map, boat)
    assert np.array_equal(grid.navigable, np.kron(lake_map.water, np.ones((2, 2), dtype=bool)))
    route = plan_coverage(lake_map, boat=boat)
    assert route.metrics.coverage == 1.0 and route.metrics.distinct_cells == 20
    assert route.metrics.revisits == 0
    assert route.sweep.swept_m2 == 5.0 and route.sweep.sweepable_m2 == 5.0
    # The poses are the centres of the half-metre cells, on the map's water only.
    points = cell_centres(route.cells, grid.lake_map)
    assert set(np.round((points - [10.0, -4.0]) % 0.5, 9).ravel().tolist()) == {0.25}
    map_cells = points_to_cells(points, lake_map)
    assert lake_map.water[map_cells[:, 1], map_cells[:, 0]].all()


def test_a_tool_wider_than_the_hull_sweeps_around_an_island_without_crossing_it():
    rows = ['.' * 9] * 9
    rows[4] = '....#....'
    lake_map = lake(rows)
    boat = BoatGeometry(tool_width_m=3.0, hull_width_m=1.0)
    route = plan_coverage(lake_map, boat=boat)
    assert route.grid.navigable.shape == (3, 3)
    assert cells_of(~route.grid.navigable) == [(1, 1)]
    assert route.metrics.distinct_cells == 8 and route.metrics.coverage == 1.0
    assert route.metrics.path_length_m == 3.0 * (len(route.cells) - 1)
    assert route.sweep.swept_m2 == 72.0
    assert route.sweep.areas.footprint_m2 == 8.0
    assert_route_stays_on_safe_water(route)


def two_basins(channel_width):
    """Two 9 x 9 basins side by side, joined by a 3-cell-long channel this many cells wide."""
    rows = []
    for y in range(9):
        middle = '.' * 3 if abs(y - 4) <= (channel_width - 1) / 2 else '#' * 3
        rows.append('.' * 9 + middle + '.' * 9)
    return lake(rows)


def test_a_channel_narrower_than_the_hull_is_reported_unreachable_not_crossed():
    lake_map = two_basins(channel_width=3)
    boat = BoatGeometry(hull_width_m=4.0)
    route = plan_coverage(lake_map, start=(4, 4), boat=boat)
    # A 4 m hull keeps 2 m from land; the middle of a 3 m channel is 1.5 m from either side.
    assert route.cells[:, 0].max() < 9
    assert route.metrics.coverage == 1.0
    # Each basin keeps its 5 x 5 middle, 2 m or more from the edge and the walls, and the cell
    # facing the channel, whose centre is 2.12 m from the channel's corners.
    assert route.metrics.distinct_cells == 26
    assert route.metrics.unreachable_water_cells == 26
    assert route.sweep.unreachable_m2 == 26.0
    assert route.sweep.areas.clearance_m2 == 2 * 81 + 9 - 2 * 26
    assert_route_stays_on_safe_water(route)


def test_a_channel_wide_enough_for_the_hull_is_crossed():
    lake_map = two_basins(channel_width=5)
    route = plan_coverage(lake_map, start=(4, 4), boat=BoatGeometry(hull_width_m=4.0))
    assert route.metrics.unreachable_water_cells == 0
    assert route.cells[:, 0].max() > 11


def test_a_one_cell_channel_is_crossed_by_the_default_boat():
    route = plan_coverage(two_basins(channel_width=1), start=(0, 0))
    assert route.metrics.unreachable_water_cells == 0
    assert route.metrics.distinct_cells == 2 * 81 + 3


def test_a_start_within_the_clearance_is_refused_with_the_reason():
    with pytest.raises(PlanningInputError, match=r'start \(0, 0\) is water, but not sweepable: '
                                                 r'it is within 2 m'):
        plan_coverage(two_basins(3), start=(0, 0), boat=BoatGeometry(hull_width_m=2.0,
                                                                     safety_margin_m=1.0))


def test_a_boat_too_wide_for_all_the_water_is_refused():
    with pytest.raises(PlanningInputError, match='no water is sweepable'):
        plan_coverage(lake(['...', '...', '...']), boat=BoatGeometry(hull_width_m=3.5))


@pytest.mark.parametrize('boat, message', [
    (BoatGeometry(tool_width_m=0.0), r'tool width \(tool_width_m\) must be more than 0 m'),
    (BoatGeometry(hull_width_m=-2.0), r'hull width \(hull_width_m\) must be more than 0 m'),
    (BoatGeometry(tool_width_m=math.inf), r'tool width .* must be a finite number'),
    (BoatGeometry(safety_margin_m=math.nan), r'safety margin .* must be a finite number'),
    (BoatGeometry(safety_margin_m=-0.1), r'safety margin .* must be 0 m or more, got -0.1'),
    (BoatGeometry(hull_width_m='wide'), r"hull width .* must be a number of metres, got 'wide'"),
    (BoatGeometry(tool_width_m=0.001), r'a tool width of 0.001 m on a map of 1 m cells makes a '
                                       r'coverage grid of 3000 x 3000 = 9,000,000 cells'),
])
def test_bad_boat_geometry_is_named(boat, message):
    with pytest.raises(PlanningInputError, match=message):
        build_coverage_grid(lake(['...', '...', '...']), boat, max_cells=1_000_000)


def assert_route_stays_on_safe_water(route):
    """Every point of every step, sampled off the cell borders, lies in a safe map cell."""
    grid = route.grid
    centres = (route.cells + 0.5) * grid.cells_per_coverage_cell
    fractions = (np.arange(40) + 0.37) / 40
    for start, end in zip(centres[:-1], centres[1:]):
        points = start + fractions[:, None] * (end - start)
        cells = np.floor(points).astype(np.int64)
        assert grid.safe[cells[:, 1], cells[:, 0]].all(), f'step {start} -> {end}'


@st.composite
def boats_on_lakes(draw):
    """Small random lakes at 0.5 to 2 m resolution with a random tool, hull and margin."""
    width, height = draw(st.integers(2, 40)), draw(st.integers(2, 40))
    generator = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    land = generator.random((height, width)) < draw(st.sampled_from([0.0, 0.03, 0.1]))
    for _ in range(draw(st.integers(0, 3))):
        x0, y0 = generator.integers(0, width), generator.integers(0, height)
        land[y0:y0 + generator.integers(1, 6), x0:x0 + generator.integers(1, 6)] = True
    resolution = draw(st.sampled_from([0.5, 1.0, 2.0]))
    lake_map = LakeMap(np.where(land, 100, 0).astype(np.int8), resolution)
    boat = BoatGeometry(resolution * draw(st.sampled_from([0.5, 1.0, 1.5, 2.0, 3.0, 0.7])),
                        resolution * draw(st.sampled_from([0.5, 1.0, 2.0, 3.0])),
                        resolution * draw(st.sampled_from([0.0, 0.0, 0.5, 1.0])))
    return lake_map, boat


@settings(max_examples=example_count(300))
@given(case=boats_on_lakes())
def test_every_navigable_cells_centre_keeps_the_clearance_exactly(case):
    # Coverage cells narrower than a map cell have centres anywhere in their map cell: each
    # is held to the exact distance from the squares of land and the map's edge.
    lake_map, boat = case
    grid = build_coverage_grid(lake_map, boat)
    rows, columns = np.nonzero(grid.navigable)
    if len(rows):
        centres = (np.column_stack([columns, rows]) + 0.5) * grid.boat.tool_width_m
        land = LandClearance(lake_map.water, lake_map.resolution)
        assert land.point_distances(centres).min() >= grid.boat.clearance_m - 1e-9
    record_reliability('random boats on random lakes: coverage cells (hypothesis)', 1,
                       'every navigable centre keeps the clearance, measured exactly')


@settings(max_examples=example_count(400))
@given(case=boats_on_lakes())
def test_routes_for_a_boat_with_a_size_stay_clear_and_cover_the_sweepable_water(case):
    lake_map, boat = case
    try:
        route = plan_coverage(lake_map, DEFAULT_PLANNER, boat=boat)
    except PlanningInputError as error:
        grid = build_coverage_grid(lake_map, boat)
        assert not grid.navigable.any()
        assert str(error).startswith('no water is sweepable' if lake_map.water.any()
                                     else 'the map has no water')
        record_reliability('random boats on random lakes (hypothesis)', 1,
                           'refused: no water, or none sweepable')
        return
    grid = route.grid
    assert route_problems(route.cells, grid.navigable, route.connectivity) == []
    assert route.metrics.coverage == 1.0
    assert_route_stays_on_safe_water(route)
    # What the route sweeps lies in water, and the areas add up.
    areas = route.sweep.areas
    assert areas.clearance_m2 + areas.footprint_m2 + areas.navigable_m2 == \
        pytest.approx(areas.water_m2)
    assert route.sweep.sweepable_m2 + route.sweep.unreachable_m2 == \
        pytest.approx(areas.navigable_m2)
    assert route.sweep.swept_m2 == route.metrics.distinct_cells * boat.tool_width_m ** 2
    record_reliability('random boats on random lakes (hypothesis)', 1,
                       'valid, clear of land, complete, areas add up')


@pytest.mark.parametrize('radius', [1.0, math.sqrt(2.0), 2.0 * math.sqrt(2.0), 3.0,
                                    4.0 * math.sqrt(2.0), 5.0 * math.sqrt(2.0), 9.0])
def test_cells_within_a_radius_are_those_the_distance_transform_finds(radius):
    # Small radii dilate by a disk, large ones take the distance transform: the same cells.
    cells = np.random.default_rng(int(radius * 100)).random((90, 130)) < 0.01
    expected = ndimage.distance_transform_edt(~cells) <= radius
    np.testing.assert_array_equal(shore._within(cells, radius), expected)
    assert expected.sum() > cells.sum()

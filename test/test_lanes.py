"""Lanes at any angle (lake_coverage.lanes): the turned grid, the clearance kept, the angle."""

import json
import math

from conftest import example_count, PAPER_LAKE_YAML, record_reliability
from hypothesis import given, settings, strategies as st
from lake_coverage import geo, lanes
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import PlanningCancelled, PlanningInputError
from lake_coverage.geometry import cell_centres, map_to_grid, points_to_cells
from lake_coverage.maps import FREE, LakeMap, load_map, OCCUPIED
from lake_coverage.planning import plan_coverage
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import LandClearance, sail_route
from lake_coverage.steering import steer
import numpy as np
import pytest
import shapely
from shapely import affinity
from test_cli import run


def lake_from(polygon, width, height, resolution=1.0, origin=(0.0, 0.0, 0.0)):
    """Return the LakeMap of a polygon (grid metres) by cell centres."""
    water = geo.rasterise(polygon, (0.0, 0.0), resolution, width, height)
    return LakeMap(np.where(water, FREE, OCCUPIED).astype(np.int8), resolution, origin)


def long_lake(angle_deg=40.0, resolution=1.0):
    """Return a 400 m x 60 m lake whose long side runs at ``angle_deg``."""
    lake = affinity.rotate(shapely.box(-200, -30, 200, 30), angle_deg, origin=(0, 0))
    return lake_from(affinity.translate(lake, 200, 160), int(400 / resolution),
                     int(320 / resolution), resolution)


def test_angle_zero_is_the_map_itself():
    lake_map = load_map(PAPER_LAKE_YAML)
    assert lanes.aligned_map(lake_map, 0.0) is lake_map
    assert lanes.aligned_map(lake_map, 360.0) is lake_map


def test_no_angle_is_measured_for_a_tool_wider_than_the_map():
    # A tool cell fits in the 8 x 5 m paper lake at no angle: the estimate says 0 lanes at 0
    # degrees, and no turned grid (each grows by up to three quarters of a tool cell) is made.
    chosen, estimates = lanes.choose_angle(load_map(PAPER_LAKE_YAML),
                                           BoatGeometry(tool_width_m=5.5))
    assert estimates == [chosen]
    assert (chosen.angle_deg, chosen.lanes, chosen.area_m2) == (0.0, 0, 0.0)


@pytest.mark.parametrize('angle', [90.0, 180.0, 270.0, -90.0])
def test_quarter_turns_map_cells_onto_cells(angle):
    lake_map = LakeMap(np.where(np.random.default_rng(3).random((7, 11)) < 0.7, FREE,
                                OCCUPIED).astype(np.int8), 2.0, (5.0, -3.0, 0.0))
    turned = lanes.aligned_map(lake_map, angle)
    assert sorted(turned.occupancy.shape) == sorted(lake_map.occupancy.shape)
    assert turned.shore is None
    # Every turned cell's centre is the centre of one map cell, with its occupancy.
    rows, columns = np.indices(turned.occupancy.shape)
    cells = np.column_stack([columns.ravel(), rows.ravel()])
    back = points_to_cells(cell_centres(cells, turned), lake_map)
    np.testing.assert_allclose(cell_centres(back, lake_map), cell_centres(cells, turned),
                               atol=1e-9)
    np.testing.assert_array_equal(turned.occupancy.ravel(),
                                  lake_map.occupancy[back[:, 1], back[:, 0]])


def test_a_turned_grid_samples_the_map_and_keeps_its_water_as_shore():
    lake_map = long_lake()
    turned = lanes.aligned_map(lake_map, 40.0)
    assert turned.origin[2] == pytest.approx(np.radians(40.0))
    rows, columns = np.nonzero(turned.water)
    under = points_to_cells(cell_centres(np.column_stack([columns, rows]), turned), lake_map)
    assert lake_map.water[under[:, 1], under[:, 0]].all()
    # The shore is the map's water squares, in the turned grid's metres: same area.
    assert turned.shore.area == pytest.approx(lake_map.water.sum() * 1.0, rel=1e-9)


@pytest.mark.parametrize('angle, same', [(1e20, 280.0), (1e300, 0.0), (-1e20, -280.0),
                                         (400.0, 40.0)])
def test_an_angle_of_many_turns_is_the_same_turn_less_the_whole_turns(angle, same):
    # 1e20 is a whole number of degrees, once taken for whole quarter turns (lanes along x).
    lake_map = long_lake()
    turned, alike = lanes.aligned_map(lake_map, angle), lanes.aligned_map(lake_map, same)
    np.testing.assert_array_equal(turned.occupancy, alike.occupancy)
    assert turned.origin == alike.origin


@pytest.mark.parametrize('angle', [0.0, 90.0, 180.0, 270.0, 5.0, 37.5, -20.0, 135.0])
@pytest.mark.parametrize('shift', [0, 2])
def test_the_lanes_of_a_published_grid_are_found_and_give_the_real_lakes_navigable_cells(
        angle, shift):
    # A map turned and moved in the map frame, and its real lake with a rock it does not show.
    lake_map = long_lake(30.0, 2.0)
    lake_map = LakeMap(lake_map.occupancy, 2.0, (10.0, -5.0, 0.3))
    truth = LakeMap(lake_map.occupancy.copy(), 2.0, lake_map.origin)
    # A rock of 3 x 3 cells amid the water.
    deep = np.argwhere(np.lib.stride_tricks.sliding_window_view(
        np.pad(lake_map.water, 3), (7, 7)).all(axis=(2, 3)))
    row, column = deep[len(deep) // 2]
    truth.occupancy[row - 1:row + 2, column - 1:column + 2] = OCCUPIED
    boat = BoatGeometry(6.0, 4.0, 2.0)
    grid = lanes.build_coverage_grid(lanes.aligned_map(lake_map, angle, shift), boat)
    # The yaw as an OccupancyGrid's quaternion gives it back: a hair off, at times.
    yaw = 2.0 * math.atan2(math.sin(grid.lake_map.origin[2] / 2.0),
                           math.cos(grid.lake_map.origin[2] / 2.0))
    published = LakeMap(grid.lake_map.occupancy, 6.0, (*grid.lake_map.origin[:2], yaw))
    found_angle, found_shift = lanes.lane_grid_of(lake_map, published.origin)
    turn = math.radians(found_angle - angle)
    assert (math.cos(turn), math.sin(turn)) == pytest.approx((1.0, 0.0), abs=1e-12)
    assert found_shift == (0 if angle % 90.0 == 0.0 else shift)
    assert lanes.aligned_map(lake_map, found_angle, found_shift).origin == pytest.approx(
        published.origin, abs=1e-9)
    expected = lanes.build_coverage_grid(lanes.aligned_map(truth, angle, shift), boat).navigable
    navigable = lanes.navigable_on_grid_of(published, lake_map, truth, boat)
    assert np.array_equal(navigable, expected)
    assert (grid.navigable & ~navigable).any()
    # Another boat's grid, or another map's, is not this one: no answer.
    assert lanes.navigable_on_grid_of(published, lake_map, truth,
                                      BoatGeometry(6.0, 4.0, 0.0)) is None
    moved = LakeMap(lake_map.occupancy, 2.0, (11.0, -5.0, 0.3))
    assert lanes.navigable_on_grid_of(published, moved, truth, boat) is None


@pytest.mark.parametrize('angle', [0.0, 37.5])
def test_a_grid_laid_with_a_surveyed_shoreline_is_found_only_with_it(angle):
    plain = long_lake(30.0, 2.0)
    # The surveyed water, half a metre inside the cells' squares all round.
    shore = lanes.water_polygon(plain.water, 2.0).buffer(-0.5)
    lake_map = LakeMap(plain.occupancy, 2.0, plain.origin, shore)
    truth = LakeMap(plain.occupancy.copy(), 2.0, plain.origin, shore)
    truth.occupancy[70:73, 95:98] = OCCUPIED
    boat = BoatGeometry(6.0, 4.0, 2.0)
    grid = lanes.build_coverage_grid(lanes.aligned_map(lake_map, angle, 1), boat)
    assert not np.array_equal(
        grid.navigable, lanes.build_coverage_grid(lanes.aligned_map(plain, angle, 1),
                                                  boat).navigable)
    assert lanes.navigable_on_grid_of(grid.lake_map, plain, truth, boat) is None
    assert np.array_equal(
        lanes.navigable_on_grid_of(grid.lake_map, lake_map, truth, boat),
        lanes.build_coverage_grid(lanes.aligned_map(truth, angle, 1), boat).navigable)


def test_water_polygon_is_the_union_of_the_water_squares():
    water = np.array([[1, 1, 0, 1], [0, 1, 1, 1], [0, 0, 0, 1]], dtype=bool)
    polygon = lanes.water_polygon(water, 2.0)
    assert polygon.area == water.sum() * 4.0
    assert polygon.contains(shapely.Point(7.0, 5.0)) and not polygon.contains(
        shapely.Point(5.0, 1.0))


def test_lanes_along_a_lake_at_40_degrees_are_chosen_and_sail_faster():
    lake_map = long_lake()
    boat = BoatGeometry(4.0, 2.0, 0.5)
    chosen, estimates = lanes.choose_angle(lake_map, boat)
    assert chosen.angle_deg == 40.0 and chosen.on_grid
    assert {estimate.angle_deg for estimate in estimates if estimate.on_grid} >= {0.0, 90.0}
    results = {}
    for angle in (0.0, 40.0):
        turned = lanes.aligned_map(lake_map, angle)
        route = plan_coverage(turned, boat=boat)
        results[angle] = sail_route(route, turned, BoatModel())
        assert route.metrics.coverage == 1.0
    along, across = results[40.0], results[0.0]
    assert along.estimated_time_s < 0.9 * across.estimated_time_s
    assert along.turning_deg < 0.25 * across.turning_deg
    assert along.too_close_m == 0.0


def test_turned_angles_are_not_measured_where_none_can_win():
    # 200 lanes of 600 m: their 6 s turns add 1.5 % to the sweep's time, so no turned angle can
    # beat lanes along x by TURN_GAIN, 3 %, however few its lanes.
    lake_map = lake_from(shapely.box(5, 5, 605, 205), 610, 210)
    model = BoatModel().resolved(1.0)
    floor = 1.0 / (model.speed_mps * 1.0)
    chosen, estimates = lanes.choose_angle(lake_map)
    assert chosen.angle_deg == 0.0 and chosen.on_grid
    assert chosen.seconds_per_m2 * (1.0 - lanes.TURN_GAIN) < floor
    assert all(estimate.seconds_per_m2 > floor for estimate in estimates)
    assert {estimate.angle_deg for estimate in estimates if estimate.on_grid} == {0.0, 90.0}
    # Measured as the second round would have, the three fastest turned angles lose.
    turned = sorted((estimate for estimate in estimates if estimate.angle_deg % 90.0),
                    key=lambda estimate: estimate.seconds_per_m2)[:3]
    for estimate in turned:
        grid = lanes.build_coverage_grid(lanes.aligned_map(lake_map, estimate.angle_deg),
                                         BoatGeometry().resolved(1.0))
        measured = lanes._estimate(estimate.angle_deg, grid.navigable, 1.0, 6.0, 1.5, True)
        assert measured.seconds_per_m2 >= chosen.seconds_per_m2 * (1.0 - lanes.TURN_GAIN)


def test_the_paper_lake_keeps_its_axis_lanes_and_0_revisits():
    lake_map = load_map(PAPER_LAKE_YAML)
    chosen, _ = lanes.choose_angle(lake_map)
    assert chosen.angle_deg == 0.0
    turned, angle, _ = lanes.align_lanes(lake_map, None)
    assert turned is lake_map and angle == 0.0
    assert plan_coverage(turned).metrics.revisits == 0


def test_parse_lane_angle():
    assert lanes.parse_lane_angle('auto') is None
    assert lanes.parse_lane_angle(' AUTO ') is None
    assert lanes.parse_lane_angle('42.5') == 42.5
    for bad in ('north', 'nan', 'inf', ''):
        with pytest.raises(PlanningInputError, match='--lane-angle must be auto or a number'):
            lanes.parse_lane_angle(bad)


def test_a_start_on_the_turned_grid():
    lake_map = long_lake()
    turned = lanes.aligned_map(lake_map, 40.0)
    x, y = lanes.aligned_start(lake_map, turned, (200, 160))
    assert turned.water[y, x]
    with pytest.raises(PlanningInputError, match='turned to the lane angle, which is not water'):
        lanes.aligned_start(lake_map, turned, (5, 5))
    assert lanes.aligned_start(lake_map, lake_map, (5, 5)) == (5, 5)


@st.composite
def lakes_boats_and_angles(draw):
    width, height = draw(st.integers(12, 40)), draw(st.integers(12, 40))
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    water = np.ones((height, width), dtype=bool)
    for _ in range(draw(st.integers(0, 6))):
        x, y = rng.integers(0, width), rng.integers(0, height)
        water[max(0, y - 2):y + rng.integers(1, 4), max(0, x - 2):x + rng.integers(1, 4)] = False
    water[[0, -1], :] = False
    water[:, [0, -1]] = False
    resolution = draw(st.sampled_from([0.5, 1.0, 2.0]))
    lake_map = LakeMap(np.where(water, FREE, OCCUPIED).astype(np.int8), resolution,
                       (draw(st.floats(-50, 50)), draw(st.floats(-50, 50)),
                        draw(st.floats(-np.pi, np.pi))))
    ratio = draw(st.integers(1, 3))
    boat = BoatGeometry(ratio * resolution, resolution * draw(st.sampled_from([1.0, 1.5])),
                        draw(st.sampled_from([0.0, 0.25 * resolution])))
    return lake_map, boat, draw(st.floats(0.0, 180.0))


@settings(max_examples=example_count(60))
@given(case=lakes_boats_and_angles())
def test_turned_lanes_keep_the_clearance_from_the_maps_own_land(case):
    lake_map, boat, angle = case
    turned = lanes.aligned_map(lake_map, angle)
    try:
        route = plan_coverage(turned, boat=boat)
    except PlanningInputError:
        record_reliability('lanes: random lakes, boats and angles', 1,
                           "refused with a reason, or sailed clear of the map's land")
        return
    sailed = sail_route(route, turned, BoatModel())
    # Measured against the map's own land squares, not the turned grid's: samples of at most
    # a tenth of a cell along the path.
    land = LandClearance(lake_map.water, lake_map.resolution)
    points = sailed.poses[:, :2]
    pieces = []
    for start, end in zip(points[:-1], points[1:]):
        count = max(1, int(np.ceil(np.hypot(*(end - start)) / (0.1 * lake_map.resolution))))
        pieces.append(start + np.linspace(0.0, 1.0, count + 1)[:, None] * (end - start))
    samples = np.vstack(pieces) if pieces else points
    distances = land.point_distances(map_to_grid(samples, lake_map.origin))
    assert distances.min() >= sailed.clearance_m - 1e-6
    assert sailed.too_close_m == 0.0 or sailed.lowest_clearance_m < sailed.clearance_m
    record_reliability('lanes: random lakes, boats and angles', 1,
                       "refused with a reason, or sailed clear of the map's land")


def test_plan_cli_prints_the_lane_angle_and_refuses_a_bad_one(tmp_path):
    result = run('plan', PAPER_LAKE_YAML, '--lane-angle', '90', '--json', tmp_path / 'r.json')
    assert result.returncode == 0, result.stderr
    assert 'lane angle         90 deg from the map x axis, as asked (--lane-angle)' \
        in result.stdout
    import json
    document = json.loads((tmp_path / 'r.json').read_text())
    assert document['lane_angle_deg'] == 90.0
    assert document['lane_grid_origin'][2] == pytest.approx(np.pi / 2)
    result = run('plan', PAPER_LAKE_YAML, '--lane-angle', 'sideways')
    assert result.returncode == 2
    assert "--lane-angle must be auto or a number of degrees, got 'sideways'" in result.stderr


def test_large_maps_take_turned_angles_from_the_sampled_round_and_a_choice_can_be_abandoned(
        monkeypatch):
    lake_map = long_lake()
    boat = BoatGeometry(4.0, 2.0, 0.5)
    monkeypatch.setattr(lanes, 'MEASURED_MAX_CELLS', 0)
    chosen, estimates = lanes.choose_angle(lake_map, boat)
    assert chosen.angle_deg == 40.0 and not chosen.on_grid
    # The axis angles are still measured on their grids: the map's cells, turned.
    assert {estimate.angle_deg for estimate in estimates if estimate.on_grid} == {0.0, 90.0}
    # But not on a map with a surveyed shoreline (here the map's water, on a turned grid), whose
    # grids would each measure the clearance from it.
    surveyed = lanes.aligned_map(lake_map, 10.0)
    assert surveyed.shore is not None
    chosen, estimates = lanes.choose_angle(surveyed, boat)
    assert chosen.angle_deg == 30.0 and not any(estimate.on_grid for estimate in estimates)
    # 500 samples an angle: rows 7 m apart stand for lanes 4 m apart, near enough.
    monkeypatch.setattr(lanes, 'SAMPLES_PER_ANGLE', 500)
    coarse, _ = lanes.choose_angle(lake_map, boat)
    assert 35.0 <= coarse.angle_deg <= 45.0
    with pytest.raises(PlanningCancelled):
        lanes.choose_angle(lake_map, boat, should_stop=lambda: True)


def test_the_kinematic_boat_steers_turned_lanes_off_the_maps_land():
    lake_map = long_lake()
    boat = BoatGeometry(4.0, 2.0, 0.5)
    turned = lanes.aligned_map(lake_map, 40.0)
    route = plan_coverage(turned, boat=boat)
    sailed = sail_route(route, turned, BoatModel())
    steered = steer(route, lake_map, sailed)
    assert steered.finished
    # The hull (1 m either side) keeps off the map's own land; the track follows the lanes.
    assert steered.lowest_clearance_m >= 1.0
    assert steered.max_cross_track_m <= 4.0 / 4.0
    assert steered.swept_coverage >= 0.98
    assert steered.coverage >= 0.99


def test_a_fixed_turned_angle_that_loses_water_says_how_much_and_auto_never_does():
    paper = load_map(PAPER_LAKE_YAML)
    plan = plan_and_sail(paper, 40.0, 'cell_boustrophedon', lambda grid_map: None)
    # The paper lake's 33 water cells keep 0.5 m from land; turned by 40 degrees, one does.
    assert (plan.axis_sweepable_m2, plan.lane_grid_sweepable_m2) == (33.0, 1.0)
    assert plan.route.metrics.coverage == 1.0
    assert plan.describe_lost_water() == (
        "at 40 deg the lanes' grid has 1.0 m2 of sweepable water (whole tool cells that keep "
        'the clearance), 3% of the 33.0 m2 that lanes along x have (--lane-angle 0); coverage '
        'is counted on that grid only, and --lane-angle auto turns the lanes only where their '
        'grid keeps 97%')
    assert plan.describe_lost_water('lane_angle_deg 0', 'lane_angle_deg NaN (auto)').endswith(
        'the 33.0 m2 that lanes along x have (lane_angle_deg 0); coverage is counted on that '
        'grid only, and lane_angle_deg NaN (auto) turns the lanes only where their grid keeps '
        '97%')
    for angle in (None, 0.0, 90.0, 180.0):
        other = plan_and_sail(paper, angle, 'cell_boustrophedon', lambda grid_map: None)
        assert other.axis_sweepable_m2 is None and other.describe_lost_water() == ''
    # The long lake's grid at its own 40 degrees keeps 98 % of the water: no warning.
    boat = BoatGeometry(4.0, 2.0, 0.5)
    kept = plan_and_sail(long_lake(), 40.0, 'cell_boustrophedon', lambda grid_map: None,
                         boat=boat)
    assert (kept.axis_sweepable_m2, kept.lane_grid_sweepable_m2) == (20800.0, 20384.0)
    assert kept.describe_lost_water() == ''
    with pytest.raises(PlanningInputError) as refused:
        plan_and_sail(paper, 45.0, 'cell_boustrophedon', lambda grid_map: None)
    assert str(refused.value).endswith(
        'on the grid turned to the lane angle of 45 deg; lanes along x (a lane angle of 0) have '
        '33.0 m2 of sweepable water')
    # Another refusal on a turned grid says which grid, but not what lanes along x would have:
    # that is no answer to it.
    with pytest.raises(PlanningInputError) as refused:
        plan_and_sail(long_lake(), 40.0, 'cell_boustrophedon', lambda grid_map: (0, 0),
                      boat=boat)
    assert str(refused.value) == (
        'start (0, 0) is not water (it is land or unknown), on the grid turned to the lane '
        'angle of 40 deg')


def test_plan_warns_of_a_fixed_angle_that_loses_water_and_writes_both_areas(tmp_path):
    result = run('plan', PAPER_LAKE_YAML, '--lane-angle', '40', '--json', tmp_path / 'r.json')
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[1].startswith(
        "warning            at 40 deg the lanes' grid has 1.0 m2 of sweepable water")
    document = json.loads((tmp_path / 'r.json').read_text())
    assert (document['lane_grid_sweepable_m2'], document['axis_sweepable_m2']) == (1.0, 33.0)
    result = run('plan', PAPER_LAKE_YAML, '--json', tmp_path / 'auto.json')
    assert result.returncode == 0 and 'warning' not in result.stdout
    document = json.loads((tmp_path / 'auto.json').read_text())
    assert (document['lane_grid_sweepable_m2'], document['axis_sweepable_m2']) == (33.0, None)

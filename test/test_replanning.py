"""Obstacles the map does not show: the generator, the sensor, the remainder and the sail."""

from dataclasses import replace
import json
import math
from pathlib import Path
import subprocess
import sys

from conftest import example_count
from hypothesis import given, HealthCheck, settings, strategies as st
from lake_coverage.benchmark import suite
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry, build_coverage_grid
from lake_coverage.errors import PlanningInputError
from lake_coverage.lanes import aligned_map
from lake_coverage.maps import FREE, LakeMap, load_map, OCCUPIED, save_map
from lake_coverage.obstacles import add_obstacles, KINDS
from lake_coverage.preparation import reachable_from
from lake_coverage.replanning import (
    path_ahead, path_ahead_nears_land, plan_remainder, remainder_for_observation,
    remainder_route, repair_route, sail_with_replanning)
from lake_coverage.route import route_length_cells
from lake_coverage.search import shortest_path, step_is_allowed
from lake_coverage.sensing import (
    LakeSensing, longest_sensor_range_m, Observations, Sensor, SensorRangeError)
from lake_coverage.synthetic import generate_lake
from mcap_ros2.reader import read_ros2_messages
import numpy as np
import pytest

COMMAND = Path(sys.executable).parent / 'lake-coverage'


def open_water(width, height):
    return LakeMap(np.full((height, width), FREE, dtype=np.int8), 1.0, (0.0, 0.0, 0.0))


def test_obstacles_are_seeded_in_the_water_and_keep_the_start_clear():
    lake = generate_lake(80, 60, 3)
    truth, obstacles = add_obstacles(lake, 12, 4.0, 7, start=(20, 53))
    again, _ = add_obstacles(lake, 12, 4.0, 7, start=(20, 53))
    other, _ = add_obstacles(lake, 12, 4.0, 8, start=(20, 53))
    assert np.array_equal(truth.occupancy, again.occupancy)
    assert not np.array_equal(truth.occupancy, other.occupancy)
    assert [o.kind for o in obstacles] == [KINDS[i % 3] for i in range(12)]
    made = truth.occupancy != lake.occupancy
    cells = np.concatenate([o.cells for o in obstacles])
    assert made.sum() == len(cells) == len({tuple(c) for c in cells.tolist()})
    assert lake.water[cells[:, 1], cells[:, 0]].all()
    assert (truth.occupancy[cells[:, 1], cells[:, 0]] == OCCUPIED).all()
    assert np.hypot(cells[:, 0] - 20, cells[:, 1] - 53).min() > 4.0 - 1.0
    assert add_obstacles(lake, 0, 4.0, 7)[0].occupancy.tolist() == lake.occupancy.tolist()
    # A wider disc kept clear: no obstacle cell's centre within 12 m of the start's.
    _, wide = add_obstacles(lake, 12, 4.0, 7, start=(20, 53), clear_radius_m=12.0)
    cells = np.concatenate([o.cells for o in wide])
    assert np.hypot(cells[:, 0] - 20, cells[:, 1] - 53).min() > 12.0


def test_every_obstacle_takes_cells_of_its_own_until_the_water_runs_out():
    # On pond-50, 40 obstacles of 6 m: seed 0 put a one-cell obstacle on a cell an earlier one
    # had taken, and counted that cell twice.
    pond = dict(suite())['pond-50']()
    truth, obstacles = add_obstacles(pond, 40, 6.0, 0)
    cells = np.concatenate([o.cells for o in obstacles])
    assert len(obstacles) == 40 and all(len(o.cells) for o in obstacles)
    assert len({tuple(c) for c in cells.tolist()}) == len(cells) == \
        int((truth.occupancy != pond.occupancy).sum())
    # A 4 x 3 pond with the three cells within 1 m of its corner cell's centre kept clear
    # holds 9 one-cell obstacles, and no more.
    truth, obstacles = add_obstacles(open_water(4, 3), 100, 0.5, 0, start=(0, 0),
                                     clear_radius_m=0.5)
    assert len(obstacles) == 9
    assert truth.water.tolist() == [[True, True, False, False], [True, False, False, False],
                                    [False] * 4]


@pytest.mark.parametrize('count, size, message', [
    (-1, 4.0, 'obstacle count must be a whole number, 0 or more, got -1'),
    (2.5, 4.0, 'obstacle count must be a whole number'),
    (3, 0.0, 'obstacle size must be a positive number of metres, got 0.0'),
    (3, float('nan'), 'obstacle size must be a positive number of metres'),
])
def test_bad_obstacle_requests_name_the_value(count, size, message):
    with pytest.raises(PlanningInputError, match=message):
        add_obstacles(open_water(10, 10), count, size, 0)


def test_the_sensor_sees_in_range_in_its_field_of_view_and_not_behind_land():
    occupancy = np.full((11, 11), FREE, dtype=np.int8)
    occupancy[3:8, 5] = OCCUPIED  # a wall at x = 5, y = 3..7
    truth = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    seen = {tuple(c) for c in Sensor(truth, 5.0).visible(2.5, 5.5, 0.0).tolist()}
    assert (2, 5) in seen and (5, 5) in seen  # its own cell, and the wall's face
    assert (6, 5) not in seen and (7, 6) not in seen  # behind the wall
    assert (2, 0) in seen and (1, 0) not in seen  # 5.0 m away, and 5.1 m
    assert (0, 5) in seen and (2, 10) in seen  # 2 m behind, 5 m to the side
    ahead = {tuple(c) for c in Sensor(truth, 5.0, 90.0).visible(2.5, 5.5, 0.0).tolist()}
    assert (0, 5) not in ahead and (2, 10) not in ahead and (4, 5) in ahead
    assert ahead <= seen
    with pytest.raises(PlanningInputError, match='sensor range must be a positive number'):
        Sensor(truth, 0.0)
    with pytest.raises(PlanningInputError, match='field of view must be more than 0'):
        Sensor(truth, 5.0, 0.0)


def test_a_sensor_range_beyond_the_map_sees_what_its_diagonal_does_and_a_huge_one_is_refused():
    # The 11 x 11 m lake with its wall: its diagonal is 15.56 m.  A range of 1e9 m was once
    # worked out for a billion cells each way, and took 7.45 GiB for its first array.
    occupancy = np.full((11, 11), FREE, dtype=np.int8)
    occupancy[3:8, 5] = OCCUPIED
    truth = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    for x, y, yaw in ((2.5, 5.5, 0.0), (0.5, 0.5, 1.0), (8.3, 2.9, 3.0)):
        far = Sensor(truth, 1e9).visible(x, y, yaw)
        assert far.tolist() == Sensor(truth, math.hypot(11.0, 11.0)).visible(x, y, yaw).tolist()
    # From the centre of cell (2, 5): the 55 cells west of the wall, its 5, and east of it
    # only the 4 that no line through the wall reaches, and the 6 of x = 5 beyond its ends.
    seen = {tuple(cell) for cell in Sensor(truth, 1e9).visible(2.5, 5.5, 0.0).tolist()}
    assert sorted(cell for cell in seen if cell[0] > 5) == [(6, 0), (6, 9), (6, 10), (7, 10)]
    assert len(seen) == 55 + 5 + 4 + 6
    # 2 pi r^3 points for a reach of r cells: 116.754 cells pass, 118 do not.
    assert longest_sensor_range_m(2.0) == 233.508
    wide = LakeMap(np.full((300, 300), FREE, dtype=np.int8), 2.0, (0.0, 0.0, 0.0))
    with pytest.raises(SensorRangeError) as refused:
        Sensor(wide, 1e9)
    assert str(refused.value) == (
        'sensor range 1e+09 m reaches 424 cells of 2 m (the diagonal of the map): its lines '
        'of sight would take about 479,831,357 points, over the 10,000,000 allowed; on this '
        'map the range may be up to 233.5 m: give a shorter range, or a map of coarser cells')
    with pytest.raises(SensorRangeError, match='sensor range 236 m reaches 118 cells of 2 m:'):
        Sensor(wide, 236.0)


def test_observations_count_obstacles_and_water_found_against_the_map():
    lake = open_water(6, 4)
    lake.occupancy[0, 0] = OCCUPIED
    truth = LakeMap(lake.occupancy.copy(), 1.0, (0.0, 0.0, 0.0))
    truth.occupancy[0, 0] = FREE
    truth.occupancy[2, 3] = OCCUPIED
    observations = Observations(lake)
    assert observations.add(truth, np.array([[0, 0], [3, 2], [1, 1]])) == (1, 1)
    assert observations.add(truth, np.array([[3, 2]])) == (0, 0)
    known = observations.known_map()
    assert known.water[0, 0] and not known.water[2, 3] and known.water[3, 5]
    obstacles, water = observations.found()
    assert obstacles.sum() == 1 and obstacles[2, 3] and water.sum() == 1 and water[0, 0]


@settings(max_examples=example_count(30), deadline=None)
@given(st.integers(0, 10 ** 6), st.floats(1.5, 8.0), st.sampled_from([360.0, 150.0]),
       st.booleans())
def test_looking_only_where_something_differs_sees_what_every_look_sees(
        seed, range_m, fov, moved_shore):
    # A truth with obstacles (and, half the time, land where the map had water and water where
    # it had land), and a boat wandering through it, off cell centres too: every look's answer,
    # the known map after each look, and in the end the observed grid and what was found must
    # be those of a sensor that looks every time.
    rng = np.random.default_rng(seed)
    lake = generate_lake(int(rng.integers(20, 45)), int(rng.integers(20, 45)), seed)
    truth, _ = add_obstacles(lake, int(rng.integers(0, 6)), 3.0, seed)
    if moved_shore:
        occupancy = truth.occupancy.copy()
        flip = rng.random(occupancy.shape) < 0.02
        occupancy[flip] = np.where(occupancy[flip] == FREE, OCCUPIED, FREE)
        truth = LakeMap(occupancy, lake.resolution, lake.origin)
    lazy = LakeSensing(lake, truth, range_m, fov)
    looked = []
    visible = lazy.sensor.visible
    lazy.sensor.visible = lambda *pose: looked.append(pose) or visible(*pose)
    every, observations = Sensor(truth, range_m, fov), Observations(lake)
    bounded = LakeSensing(lake, truth, range_m, fov)
    bounded._KEPT_LOOKS = 4  # makes the looks it keeps every few poses
    height, width = lake.occupancy.shape
    x, y = width / 2, height / 2
    poses = 0
    for _ in range(120):
        x = float(np.clip(x + rng.normal(0.0, 1.5), 0.0, width - 1e-6))
        y = float(np.clip(y + rng.normal(0.0, 1.5), 0.0, height - 1e-6))
        if rng.random() < 0.5:
            x, y = np.floor(x) + 0.5, np.floor(y) + 0.5  # where the sail loop looks from
        yaw = float(rng.uniform(-math.pi, math.pi))
        new = any(observations.add(truth, every.visible(x, y, yaw)))
        assert lazy.sense(x, y, yaw) == new == bounded.sense(x, y, yaw)
        assert np.array_equal(lazy.known_map().occupancy, observations.known_map().occupancy)
        poses += 1
    for mine, theirs in zip(lazy.found(), observations.found()):
        assert np.array_equal(mine, theirs)
    if not (truth.occupancy != lake.occupancy).any():
        assert not looked  # nothing to find: no look was needed until the grid is asked for
    made_at_once = len(looked)
    assert np.array_equal(lazy.observations.grid, observations.grid)
    assert np.array_equal(lazy.observed_map().occupancy, observations.grid)
    assert np.array_equal(bounded.observations.grid, observations.grid)
    assert made_at_once <= len(looked) <= poses


def lakes(draw_size=st.integers(12, 40)):
    return st.tuples(draw_size, draw_size, st.integers(0, 10 ** 6))


@settings(max_examples=example_count(40), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(lakes(), st.floats(0.05, 1.0), st.sampled_from([4, 8]))
def test_the_remainder_starts_where_asked_and_visits_every_reachable_target(
        lake, share, connectivity):
    width, height, seed = lake
    water = generate_lake(width, height, seed).water
    rng = np.random.default_rng(seed)
    start = tuple(int(v) for v in np.argwhere(water)[0][::-1])
    targets = water & (rng.random(water.shape) < share)
    cells = plan_remainder(water, targets, start, 'cell_boustrophedon', connectivity)
    assert tuple(cells[0]) == start
    for (x, y), (nx, ny) in zip(cells[:-1].tolist(), cells[1:].tolist()):
        assert max(abs(nx - x), abs(ny - y)) == 1
        assert connectivity == 8 or abs(nx - x) + abs(ny - y) == 1
        assert step_is_allowed(water, x, y, nx - x, ny - y)
    visited = np.zeros_like(water)
    visited[cells[:, 1], cells[:, 0]] = True
    assert not (targets & reachable_from(water, start) & ~visited).any()


def test_the_remainder_prices_its_lanes_as_the_first_plan_did(monkeypatch):
    # pond-50 from its default start, all of it left: the planner is given the price,
    # and at the default boat's (8) it plans another route than at its own.
    from lake_coverage import replanning
    from lake_coverage.preparation import default_start, prepare_problem
    water = dict(suite())['pond-50']().water
    given_prices = []

    def recording(*arguments):
        given_prices.append(arguments[5])
        return prepare_problem(*arguments)

    monkeypatch.setattr(replanning, 'prepare_problem', recording)
    routes = {worth: plan_remainder(water, water.copy(), default_start(water),
                                    'cell_boustrophedon', 8, lane_worth=worth)
              for worth in (None, 8.0)}
    assert given_prices == [None, 8.0]
    assert not np.array_equal(routes[None], routes[8.0])


def check_sail(lake, truth, result):
    """Check the invariants of every sail whose truth only adds land to the map."""
    truth_grid = build_coverage_grid(truth)
    track = [tuple(c) for c in np.floor(result.track[:, :2]).astype(int).tolist()]
    for (x, y), (nx, ny) in zip(track[:-1], track[1:]):
        assert truth_grid.navigable[ny, nx]
        assert step_is_allowed(truth_grid.navigable, x, y, nx - x, ny - y)
    counts = np.zeros_like(result.visit_counts)
    np.add.at(counts, (np.array(track)[:, 1], np.array(track)[:, 0]), 1)
    assert np.array_equal(counts, result.visit_counts)
    assert result.truth_entries == 0
    # The known map holds at least the truth's water, so every cell the truth lets the boat
    # reach is one it knows it can reach: the sail covers all of them.
    assert result.coverage == 1.0
    assert result.length_m == pytest.approx(
        float(np.hypot(*np.diff(result.track[:, :2], axis=0).T).sum()), abs=1e-6)


#: The random sails' lakes, cells a side; their obstacles (count, size in cells), sensor
#: ranges (m), fields of view (degrees) and examples.  With lakes of up to 36 cells a side a
#: sail among 12 obstacles of 6 cells with a 3 m sensor took up to 10.9 s (53 replans; 4.0 s
#: on 28 x 28), and one run of this test 54 s.  ``tools/test_budget.py --sails`` bounds it now
#: at 58 s of CPU: 4.9 s for the worst of its sails, with their checks, times 12.
SAIL_SIDES, SAIL_OBSTACLES, SAIL_SIZES = (16, 28), (0, 12), (1.5, 6.0)
SAIL_SENSOR_RANGES, SAIL_FIELDS_OF_VIEW, SAIL_EXAMPLES = (3.0, 6.0, 12.0), (360.0, 120.0), 12


def check_random_sail(width, height, seed, count, size, sensor_range, fov):
    """Sail a random lake among random obstacles, and check it (or its one refusal)."""
    lake_map = generate_lake(width, height, seed)
    truth, _ = add_obstacles(lake_map, count, size, seed)
    try:
        result = sail_with_replanning(lake_map, truth, sensor_range, lane_angle_deg=0.0,
                                      sensor_fov_deg=fov)
    except PlanningInputError as error:
        # An obstacle on the default start: the one refusal a sail may give here.
        assert 'in the truth map: the boat cannot set off there' in str(error)
        return
    check_sail(lake_map, truth, result)


@settings(max_examples=example_count(SAIL_EXAMPLES), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(lakes(st.integers(*SAIL_SIDES)), st.integers(*SAIL_OBSTACLES), st.floats(*SAIL_SIZES),
       st.sampled_from(SAIL_SENSOR_RANGES), st.sampled_from(SAIL_FIELDS_OF_VIEW))
def test_a_sail_never_enters_the_truths_land_and_covers_all_it_can_reach(
        lake, count, size, sensor_range, fov):
    check_random_sail(*lake, count, size, sensor_range, fov)


def test_a_corridor_sealed_by_an_obstacle_is_reported_and_the_rest_covered():
    occupancy = np.full((9, 21), OCCUPIED, dtype=np.int8)
    occupancy[1:8, 1:9] = FREE      # the basin the boat starts in
    occupancy[4, 9:12] = FREE       # a corridor, one cell wide
    occupancy[1:8, 12:20] = FREE    # the basin behind it
    lake = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    truth = LakeMap(occupancy.copy(), 1.0, (0.0, 0.0, 0.0))
    truth.occupancy[4, 10] = OCCUPIED
    result = sail_with_replanning(lake, truth, 4.0, start=(1, 7), lane_angle_deg=0.0)
    check_sail(lake, truth, result)
    report = result.report()
    assert report['unreachable_cells'] == 8 * 7 + 1  # the far basin and the corridor's end
    assert report['unreachable_m2'] == 57.0
    assert result.unreachable[1:8, 12:20].all()
    assert report['replans'] >= 1 and report['obstacle_cells_found'] == 1


def two_basins():
    """Return two basins and a corridor, and a route of the near basin row by row, then the far."""
    occupancy = np.full((9, 21), OCCUPIED, dtype=np.int8)
    occupancy[1:8, 1:9] = FREE
    occupancy[4, 9:12] = FREE
    occupancy[1:8, 12:20] = FREE
    route = [(x if y % 2 else 9 - x, y) for y in range(1, 8) for x in range(1, 9)]
    route += [(x, 4) for x in range(9, 12)]
    route += [(x if y % 2 else 31 - x, y) for y in range(1, 8) for x in range(12, 20)]
    return LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0)), np.array(route)


def test_an_observation_of_land_on_the_route_is_sailed_round_from_the_boat():
    lake, route = two_basins()
    occupancy = lake.occupancy
    counts = np.zeros(occupancy.shape, dtype=np.int64)
    counts[1:3, 1:9] = 1  # the boat swept two rows and is at (1, 2)
    observed = np.full(occupancy.shape, -1, dtype=np.int8)
    observed[5, 4] = OCCUPIED  # land on a row not yet swept
    remainder = remainder_for_observation(lake, observed, 0.0, 0, None, route, counts,
                                          (1.5, 2.5), 'cell_boustrophedon', 8)
    assert remainder.reason == 'land on the route: detour' and remainder.start == (1, 2)
    cells = [tuple(c) for c in remainder.cells.tolist()]
    unswept = [tuple(c) for c in route.tolist() if counts[c[1], c[0]] == 0 and c != [4, 5]]
    assert cells[0] == (1, 2)
    following = iter(cells)  # every unswept cell, in the route's order (transits between)
    assert all(any(c == cell for c in following) for cell in unswept)
    assert (4, 5) not in cells and not remainder.unreachable.any()
    navigable = lake.water.copy()
    navigable[5, 4] = False
    for (x, y), (nx, ny) in zip(cells[:-1], cells[1:]):
        assert step_is_allowed(navigable, x, y, nx - x, ny - y)
    # The corridor closed: the far basin is reported, and the route stays in the near one.
    observed[4, 10] = OCCUPIED
    remainder = remainder_for_observation(lake, observed, 0.0, 0, None, route, counts,
                                          (1.5, 2.5), 'cell_boustrophedon', 8)
    assert remainder.unreachable.sum() == 8 * 7 + 1
    assert max(x for x, _ in remainder.cells.tolist()) == 9
    # Sailed as a path within the turning radius, it keeps the clearance from the land as
    # the boat now knows it (a fillet round a land corner exactly at it, to rounding), and
    # starts at the boat's cell.
    sailed = remainder.sailed(BoatModel(turn_radius_m=1.0))
    assert np.array_equal(remainder.smoothed(BoatModel(turn_radius_m=1.0)).poses, sailed.poses)
    assert sailed.too_close_m == 0.0
    assert sailed.lowest_clearance_m == pytest.approx(sailed.clearance_m) or \
        sailed.lowest_clearance_m > sailed.clearance_m
    assert sailed.poses[0, :2].tolist() == [1.5, 2.5]
    assert sailed.tightest_radius_m is None or sailed.tightest_radius_m >= 1.0 - 1e-9
    # With the shore pass the rest sails round the shores the boat has not met: the land it
    # found at (4, 5), not the basin's shore, which it sailed along in its first two rows.
    with_pass = remainder.sailed(BoatModel(turn_radius_m=1.0), shore_pass=True)
    assert with_pass.shore_loops == 1 and with_pass.too_close_m == 0.0
    assert with_pass.swept_m2 > sailed.swept_m2
    met = remainder.visited.copy()
    met[4, 4] = True  # as if it had sailed past the new land already
    assert replace(remainder, visited=met).sailed(
        BoatModel(turn_radius_m=1.0), shore_pass=True).shore_loops == 0
    # Without the boat's visit counts, the unswept water is planned anew; with nothing on
    # what is left to sail, not at all.
    anew = remainder_for_observation(lake, observed, 0.0, 0, None, route, None, (1.5, 2.5),
                                     'cell_boustrophedon', 8)
    assert anew.reason == 'land on the route' and len(anew.cells) > len(remainder.cells)
    observed[:] = -1
    observed[1, 1] = OCCUPIED  # swept already
    assert remainder_for_observation(lake, observed, 0.0, 0, None, route, counts, (1.5, 2.5),
                                     'cell_boustrophedon', 8).cells is None


def test_the_path_ahead_begins_at_the_boats_foot_on_the_earlier_of_two_near_lanes():
    lanes = [(0.0, 0.0), (10.0, 0.0), (10.0, 1.0), (0.0, 1.0)]
    assert path_ahead(lanes, (4.0, 0.2), 1.0).tolist() == [
        [4.0, 0.0], [10.0, 0.0], [10.0, 1.0], [0.0, 1.0]]
    # Nearer the second lane, but within half a tool width of as near the first: the first.
    assert path_ahead(lanes, (4.0, 0.6), 1.0)[0].tolist() == [4.0, 0.0]
    assert path_ahead(lanes, (4.0, 0.9), 1.0).tolist() == [[4.0, 1.0], [0.0, 1.0]]
    # Off the end of the first lane, as near its end as the second lane's start: the first.
    assert path_ahead(lanes, (12.0, -3.0), 1.0).tolist() == [[10.0, 0.0], [10.0, 0.0],
                                                             [10.0, 1.0], [0.0, 1.0]]
    assert path_ahead([(2.0, 3.0)], (0.0, 0.0), 1.0).tolist() == [[2.0, 3.0]]


def test_land_seen_beside_the_route_but_near_the_path_ahead_gets_the_rest_sailed_round_it():
    # The two basins of the test above; the boat swept rows 1 and 2 and is at (1.5, 2.5).  Its
    # path then runs on a diagonal to (4.5, 5.5), through the corner (2, 3) of cell (2, 2).
    lake, route = two_basins()
    occupancy = lake.occupancy
    counts = np.zeros(occupancy.shape, dtype=np.int64)
    counts[1:3, 1:9] = 1
    path = np.array([[1.5, 1.5], [8.5, 1.5], [8.5, 2.5], [1.5, 2.5], [4.5, 5.5], [8.5, 5.5]])
    observed = np.full(occupancy.shape, -1, dtype=np.int8)
    observed[2, 2] = OCCUPIED  # swept already, and no unswept cell loses its clearance of 0.5

    def remainder(path_points):
        return remainder_for_observation(lake, observed, 0.0, 0, None, route, counts,
                                         (1.5, 2.5), 'cell_boustrophedon', 8,
                                         path_points=path_points)
    # A path through cell centres is not checked; this one is, and it meets the land.
    assert remainder(None).cells is None
    rest = remainder(path)
    assert rest.reason == 'land near the path: detour' and rest.start == (1, 2)
    unswept = [tuple(c) for c in route.tolist() if counts[c[1], c[0]] == 0]
    cells = [tuple(c) for c in rest.cells.tolist()]
    following = iter(cells)  # every unswept cell, in the route's order (transits between)
    assert cells[0] == (1, 2) and all(any(c == cell for c in following) for cell in unswept)
    sailed = rest.sailed(BoatModel(turn_radius_m=0.0))
    assert sailed.too_close_m == 0.0 and sailed.lowest_clearance_m >= 0.5 - 1e-9
    # Land beside the part of the path already sailed changes nothing ahead.
    observed[2, 2] = -1
    observed[2, 5] = OCCUPIED
    assert remainder(path).cells is None
    # Nor does land exactly the clearance from where the path ahead begins, (1.5, 2.5).
    observed[2, 5] = -1
    observed[1, 1] = OCCUPIED
    assert remainder(path).cells is None


def test_the_path_ahead_is_checked_on_the_lanes_grid_turned_in_the_map():
    # A map of 10 x 6 cells of 1 m with one land cell, [6, 7] x [2, 3] in the map frame; the
    # lanes' grid turned a quarter turn, as lanes along y are planned.
    occupancy = np.zeros((6, 10), dtype=np.int8)
    occupancy[2, 6] = OCCUPIED
    turned = aligned_map(LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0)), 90.0)
    assert turned.origin[2] == pytest.approx(math.pi / 2)
    boat = BoatGeometry(1.0, 1.0, 0.5).resolved(1.0)  # keeps 1 m from land
    # Map-frame paths along y, 1.5 m from the map's edges: at x = 5.5, 0.5 m from the land
    # square; at x = 4.5, 1.5 m.
    assert path_ahead_nears_land([(5.5, 1.5), (5.5, 4.5)], (5.5, 1.5), turned, boat)
    assert not path_ahead_nears_land([(4.5, 1.5), (4.5, 4.5)], (4.5, 1.5), turned, boat)
    # Past the land already: the part ahead of the boat keeps its distance.
    assert not path_ahead_nears_land([(5.5, 1.5), (5.5, 4.5)], (5.5, 4.4), turned, boat)


def test_the_rest_is_mended_unless_a_fresh_plan_of_the_unswept_water_is_shorter():
    # An open lake swept along y = 0..1; the route then sweeps rows 2..5 and back along
    # rows it already swept.  A rock at (4, 3).
    navigable = np.ones((6, 10), dtype=bool)
    route = [(x if y % 2 == 0 else 9 - x, y) for y in range(6) for x in range(10)]
    route += [(9 - x, 0) for x in range(10)]  # back over swept water: no need now
    route = np.array(route)
    counts = np.zeros(navigable.shape, dtype=np.int64)
    counts[0:2, :] = 1
    navigable[3, 4] = False
    rest = route[19:]  # from (0, 1), where the boat is
    mended, how = remainder_route(rest, navigable, counts, 'cell_boustrophedon', 8,
                                  slack=math.inf)
    assert how == 'detour' and tuple(mended[0]) == (0, 1)
    # Every unswept cell, in the route's order; none of the swept row at the end.
    unswept = [tuple(c) for c in route[20:60].tolist() if c != [4, 3]]
    following = iter(tuple(c) for c in mended.tolist())
    assert all(any(c == cell for c in following) for cell in unswept)
    assert tuple(mended[-1]) == (0, 5) and (4, 3) not in {tuple(c) for c in mended.tolist()}
    # 4 rows of 9 steps and 4 steps up; the rock costs two diagonals for two straight steps.
    assert route_length_cells(mended) == pytest.approx(4 * 9 + 4 - 2 + 2 * math.sqrt(2))
    # With no slack the fresh plan is made too, and the shorter of the two is sailed.
    chosen, how = remainder_route(rest, navigable, counts, 'cell_boustrophedon', 8, slack=0.0)
    fresh = plan_remainder(navigable, navigable & (counts == 0), (0, 1), 'cell_boustrophedon',
                           8)
    assert route_length_cells(chosen) == min(route_length_cells(mended),
                                             route_length_cells(fresh))
    assert how == ('detour' if route_length_cells(mended) <= route_length_cells(fresh)
                   else 'planned anew')
    assert route_length_cells([(0, 0), (1, 1), (1, 2)]) == pytest.approx(1 + math.sqrt(2))


@settings(max_examples=example_count(40), deadline=None)
@given(st.integers(0, 10 ** 6), st.sampled_from([4, 8]))
def test_mended_transits_are_as_short_as_the_shortest_path(seed, connectivity):
    rng = np.random.default_rng(seed)
    navigable = rng.random((9, 9)) < 0.7
    cells = np.argwhere(navigable)[:, ::-1]
    for _ in range(20):
        a, b = (tuple(c) for c in cells[rng.integers(0, len(cells), 2)].tolist())
        path = shortest_path(navigable, a, b, connectivity)
        mended = repair_route(np.array([a, b]), navigable, connectivity)
        if path is None:
            assert mended.tolist() == [list(a)]  # b is sealed off from a
            continue
        assert tuple(mended[0]) == a and tuple(mended[-1]) == b
        assert route_length_cells(mended) == pytest.approx(route_length_cells(path))
        for (x, y), (nx, ny) in zip(mended[:-1].tolist(), mended[1:].tolist()):
            assert step_is_allowed(navigable, x, y, nx - x, ny - y)
            assert connectivity == 8 or abs(nx - x) + abs(ny - y) == 1


def test_water_found_where_the_map_had_land_is_swept_too():
    occupancy = np.full((9, 21), OCCUPIED, dtype=np.int8)
    occupancy[1:8, 1:20] = FREE
    lake = LakeMap(occupancy.copy(), 1.0, (0.0, 0.0, 0.0))
    lake.occupancy[1:8, 10:13] = OCCUPIED  # the map thinks a spit of land cuts the lake
    truth = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    truth.occupancy[1:7, 10:13] = OCCUPIED  # the water level fell: a channel at y = 7
    result = sail_with_replanning(lake, truth, 5.0, start=(1, 1), lane_angle_deg=0.0)
    assert result.report()['water_cells_found'] >= 3
    visited = result.visit_counts > 0
    assert visited[1:8, 13:20].all() and visited[7, 10:13].all()
    assert result.coverage == 1.0


def test_sail_refuses_a_truth_on_another_grid_a_start_on_its_land_and_a_blind_sensor():
    lake = open_water(10, 8)
    with pytest.raises(PlanningInputError, match='the truth map is 10 x 9 cells, the map 10 x 8'):
        sail_with_replanning(lake, open_water(10, 9), 5.0)
    moved = LakeMap(lake.occupancy.copy(), 1.0, (1.0, 0.0, 0.0))
    with pytest.raises(PlanningInputError, match="truth map's origin is"):
        sail_with_replanning(lake, moved, 5.0)
    truth = LakeMap(lake.occupancy.copy(), 1.0, (0.0, 0.0, 0.0))
    truth.occupancy[3, 2] = OCCUPIED
    with pytest.raises(PlanningInputError, match=r'the start, coverage cell \(2, 3\), is on land'):
        sail_with_replanning(lake, truth, 5.0, start=(2, 3), lane_angle_deg=0.0)
    with pytest.raises(PlanningInputError, match='sensor range must be a positive number'):
        sail_with_replanning(lake, lake, 0.0)


def load_grid_water(yaml_path):
    """Return the water of a map, flat in OccupancyGrid order (the default boat's grid)."""
    return load_map(yaml_path).water.ravel().tolist()


def test_obstacles_and_sail_on_the_command_line(tmp_path):
    save_map(generate_lake(60, 44, 5), tmp_path / 'lake.yaml')
    made = subprocess.run([str(COMMAND), 'obstacles', str(tmp_path / 'lake.yaml'), '-o',
                           str(tmp_path / 'truth.yaml'), '--count', '8', '--size', '3',
                           '--seed', '4'], capture_output=True, text=True, timeout=120)
    assert made.returncode == 0, made.stderr
    assert made.stdout.startswith('8 obstacles (3 x moored boat, 3 x buoy, 2 x reed patch): ')
    again = subprocess.run([str(COMMAND), 'obstacles', str(tmp_path / 'lake.yaml'), '-o',
                            str(tmp_path / 'truth.yaml'), '--count', '8', '--size', '3'],
                           capture_output=True, text=True, timeout=120)
    assert again.returncode == 2 and 'exists; choose a new name' in again.stderr
    # More than the water holds: as many as it does, and the line says so.
    save_map(open_water(3, 2), tmp_path / 'puddle.yaml')
    full = subprocess.run([str(COMMAND), 'obstacles', str(tmp_path / 'puddle.yaml'), '-o',
                           str(tmp_path / 'full.yaml'), '--count', '50', '--size', '0.5'],
                          capture_output=True, text=True, timeout=120)
    assert full.returncode == 0, full.stderr
    assert full.stdout.startswith('6 obstacles of the 50 asked for: no water was left for more '
                                  '(2 x moored boat, 2 x buoy, 2 x reed patch): 6 cells, 6.0 m2 '
                                  'of the water\n')
    sailed = subprocess.run([str(COMMAND), 'sail', str(tmp_path / 'lake.yaml'), '--truth',
                             str(tmp_path / 'truth.yaml'), '--lane-angle', '0', '--json',
                             str(tmp_path / 'sail.json'), '--png', str(tmp_path / 'sail.png'),
                             '--bag', str(tmp_path / 'sail_bag')],
                            capture_output=True, text=True, timeout=300)
    assert sailed.returncode == 0, sailed.stderr
    assert "coverage       100.00% of the truth's reachable sweepable water" in sailed.stdout
    assert "0 entries into the truth's land" in sailed.stdout
    document = json.loads((tmp_path / 'sail.json').read_text())
    assert document['sensor_range_m'] == 10.0  # 10 of the map's 1 m cells
    points = np.array(document['track']['points'])
    assert points.shape[1] == 3 and document['track']['frame'] == 'map'
    counts = document['visit_counts']
    assert sum(counts['data']) == len(points)
    assert len(document['replans']) == document['metrics']['replans'] > 0
    assert all(replan['latency_s'] >= 0 for replan in document['replans'])
    assert (tmp_path / 'sail.png').stat().st_size > 10000
    # The recording, read by mcap-ros2-support: the track as the path, the last visit counts.
    recorded = list(read_ros2_messages(str(tmp_path / 'sail_bag' / 'sail_bag.mcap')))
    last = {m.channel.topic: m.ros_msg for m in recorded}
    assert set(last) == {'/map', '/coverage_grid', '/coverage_path', '/boat/pose',
                         '/coverage/visit_counts', '/coverage/progress',
                         '/coverage/repetition_rate', '/coverage/observed_map'}
    assert len(last['/coverage_path'].poses) == len(points)
    assert list(last['/coverage/visit_counts'].data) == [
        count if count else (0 if water else -1) for count, water in
        zip(counts['data'], load_grid_water(tmp_path / 'lake.yaml'))]
    assert last['/coverage/progress'].data == 1.0
    other = LakeMap(np.zeros((10, 10), dtype=np.int8), 1.0, (0.0, 0.0, 0.0))
    save_map(other, tmp_path / 'small.yaml')
    wrong = subprocess.run([str(COMMAND), 'sail', str(tmp_path / 'lake.yaml'), '--truth',
                            str(tmp_path / 'small.yaml')], capture_output=True, text=True,
                           timeout=120)
    assert wrong.returncode == 2
    assert wrong.stderr == 'lake-coverage: error: the truth map is 10 x 10 cells, the map ' \
        '60 x 44: they must be the same grid\n'
    # The sail follows the route's cells: an option of the sailed path is refused, not dropped.
    refused = subprocess.run([str(COMMAND), 'sail', str(tmp_path / 'lake.yaml'), '--truth',
                              str(tmp_path / 'lake.yaml'), '--no-pivot'], capture_output=True,
                             text=True, timeout=120)
    assert refused.returncode == 2
    assert refused.stderr == 'lake-coverage: error: --no-pivot does nothing with sail: it ' \
        "sails the route's cells, not a sailed path (add --steer)\n"


def test_a_route_is_mended_round_cells_no_longer_navigable_keeping_the_rest_in_order():
    # Cells are (x, y); the route runs along y = 2, then back along y = 3.
    navigable = np.ones((5, 7), dtype=bool)
    cells = np.array([[x, 2] for x in range(7)] + [[6, 3], [5, 3]])
    navigable[2, 3] = False  # an obstacle on the lane
    mended = repair_route(cells, navigable, 8)
    kept = [tuple(c) for c in cells.tolist() if c != [3, 2]]
    assert [tuple(c) for c in mended.tolist() if tuple(c) in kept] == kept
    assert len(mended) == len(cells)  # one diagonal step round the cell each way
    for (x, y), (nx, ny) in zip(mended[:-1].tolist(), mended[1:].tolist()):
        assert step_is_allowed(navigable, x, y, nx - x, ny - y)
    assert repair_route(cells, np.ones((5, 7), dtype=bool), 8).tolist() == cells.tolist()
    navigable[:, 3] = False  # a wall across the lake: what lies behind it is left out
    assert repair_route(cells, navigable, 8).tolist() == [[0, 2], [1, 2], [2, 2]]
    navigable[2, 0] = False  # the first cell itself: the rest must be planned again
    assert repair_route(cells, navigable, 8) is None
    # Out to a cell and back again: with that cell gone the boat stays put, once.
    navigable = np.ones((5, 7), dtype=bool)
    navigable[2, 1] = False
    assert repair_route(np.array([[0, 2], [1, 2], [0, 2], [0, 3]]), navigable, 8).tolist() == \
        [[0, 2], [0, 3]]


def test_looking_from_a_cell_centre_sees_what_the_general_sensor_sees():
    # The sail loop looks from cell centres with lines worked out once: the same cells as the
    # lines worked out for each position, on random lakes, ranges and fields of view.
    for seed in range(4):
        lake = generate_lake(50, 40, seed)
        truth, _ = add_obstacles(lake, 12, 3.0, seed)
        rng = np.random.default_rng(seed)
        for range_m, fov in ((6.0, 360.0), (10.0, 120.0), (3.3, 90.0)):
            sensor = Sensor(truth, range_m, fov)
            for _ in range(25):
                x, y = int(rng.integers(0, 50)) + 0.5, int(rng.integers(0, 40)) + 0.5
                yaw = float(rng.uniform(-4.0, 4.0))
                fast = {tuple(c) for c in sensor.visible(x, y, yaw).tolist()}
                slow = {tuple(c) for c in sensor._visible_from(x, y, yaw).tolist()}
                assert fast == slow, (seed, x, y, yaw, fov)

"""The lane angle auto keeps, of the estimate's angle and lanes along x, the faster sailed path."""

from pathlib import Path
import subprocess
import sys

from lake_coverage import benchmark, sailed_plan
from lake_coverage.boat_model import BoatModel
from lake_coverage.errors import PlanningInputError
from lake_coverage.lanes import aligned_map, choose_angle, route_lanes
from lake_coverage.maps import save_map
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.replanning import sail_with_replanning
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import sail_route
import numpy as np
import pytest

LAKES = dict(benchmark.suite())
COMMAND = Path(sys.executable).parent / 'lake-coverage'


def default_start(grid_map):
    return None


def seconds_per_m2(plan):
    # Angles are compared by the area their routes' cells sweep.
    return plan.sailed.estimated_time_s / plan.route.sweep.swept_m2


def test_a_fixed_angle_is_planned_once_and_sailed_as_the_stages_do():
    lake_map = LAKES['tall-pond-40x90']()
    plan = plan_and_sail(lake_map, 90.0, DEFAULT_PLANNER, default_start)
    turned = aligned_map(lake_map, 90.0)
    route = plan_coverage(turned, DEFAULT_PLANNER)
    assert plan.chosen is None and plan.angle_deg == 90.0 and plan.shift_cells == 0
    assert np.array_equal(plan.route.cells, route.cells)
    assert plan.sailed.estimated_time_s == sail_route(route, turned, BoatModel()).estimated_time_s
    assert [c.angle_deg for c in plan.candidates] == [90.0]
    assert plan.describe_choice() == '' and plan.comparison_s == 0.0
    assert plan.angle_reason('as asked') == 'as asked'


def test_auto_keeps_lanes_along_x_where_they_sail_in_less_time_per_m2():
    lake_map = LAKES['tall-pond-40x90']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    along_y = plan_and_sail(lake_map, 90.0, DEFAULT_PLANNER, default_start)
    along_x = plan_and_sail(lake_map, 0.0, DEFAULT_PLANNER, default_start)
    assert plan.chosen == choose_angle(lake_map)[0] and plan.chosen.angle_deg == 90.0
    assert seconds_per_m2(along_x) < seconds_per_m2(along_y)
    assert plan.angle_deg == 0.0 and plan.lanes_map is lake_map and plan.shift_cells == 0
    assert plan.sailed.estimated_time_s == along_x.sailed.estimated_time_s
    assert np.array_equal(plan.sailed.poses, along_x.sailed.poses)
    # The unmeasured path's estimate is the measured one's, to the rounding of the map frame.
    assert [(c.angle_deg, c.estimated_time_s, c.swept_m2) for c in plan.candidates] == [
        (90.0, pytest.approx(along_y.sailed.estimated_time_s, rel=1e-12),
         along_y.route.sweep.swept_m2),
        (0.0, pytest.approx(along_x.sailed.estimated_time_s, rel=1e-12),
         along_x.route.sweep.swept_m2)]
    # The kept path is measured as it was made to compare: comparing cost the other angle.
    assert plan.comparison_s == plan.candidates[0].seconds > 0.0
    assert plan.angle_reason('x').startswith('auto: the estimate chose 90 deg, but lanes along x')
    assert plan.describe_choice().startswith(
        f"compared the estimate's angle with lanes along x (90 deg "
        f'{along_y.sailed.estimated_time_s:,.1f} s, 0 deg {along_x.sailed.estimated_time_s:,.1f} '
        's); kept 0 deg')


def test_auto_keeps_the_estimates_angle_where_it_sails_in_less_time_per_m2():
    lake_map = LAKES['bays-90']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    along_x = plan_and_sail(lake_map, 0.0, DEFAULT_PLANNER, default_start)
    assert plan.angle_deg == plan.chosen.angle_deg == 90.0
    assert seconds_per_m2(plan) < seconds_per_m2(along_x)
    assert plan.shift_cells == plan.chosen.shift_cells
    assert plan.comparison_s == plan.candidates[1].seconds > 0.0


def test_lanes_along_x_are_not_planned_to_compare_on_a_lake_over_the_limit(monkeypatch):
    lake_map = LAKES['tall-pond-40x90']()
    along_y = plan_and_sail(lake_map, 90.0, DEFAULT_PLANNER, default_start)
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 1439)
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    # The estimate's 90 degrees stand, though lanes along x sail this lake in less time.
    assert plan.angle_deg == 90.0 and [c.angle_deg for c in plan.candidates] == [90.0]
    assert plan.sailed.estimated_time_s == along_y.sailed.estimated_time_s
    assert plan.comparison_s == 0.0 and plan.angle_time_s == plan.aligning_s > 0.0
    assert plan.describe_choice() == (
        'lanes along x were not planned to compare: 1,440 reachable cells, over the 1,439 that '
        'comparing is kept to (lake_coverage.sailed_plan.COMPARED_MAX_CELLS)')
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 1440)
    assert plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start,
                         measure=False).angle_deg == 0.0


def test_an_angle_whose_grid_refuses_the_start_gives_way_to_the_other():
    lake_map = LAKES['tall-pond-40x90']()

    def start_only_along_x(grid_map):
        if grid_map is not lake_map:
            raise PlanningInputError('start not on the turned grid')
        return None

    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, start_only_along_x)
    assert plan.angle_deg == 0.0
    assert [(c.angle_deg, c.refused) for c in plan.candidates] == [
        (90.0, 'start not on the turned grid'), (0.0, None)]
    assert '90 deg refused: start not on the turned grid' in plan.describe_choice()
    assert plan.angle_reason('x') == 'auto: the estimate chose 90 deg, which was refused; ' \
        'lanes along x'

    def nowhere(grid_map):
        raise PlanningInputError(f'no start on a {grid_map.width} x {grid_map.height} grid')

    # Both refused: the estimate's angle's reason is the one raised.
    with pytest.raises(PlanningInputError, match='no start on a 90 x 40 grid'):
        plan_and_sail(lake_map, None, DEFAULT_PLANNER, nowhere)


def test_plan_says_which_angle_auto_kept_and_both_times(tmp_path):
    lake_map = LAKES['tall-pond-40x90']()
    save_map(lake_map, tmp_path / 'tall.yaml')
    expected = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    result = subprocess.run([str(COMMAND), 'plan', str(tmp_path / 'tall.yaml')],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    first, second = result.stdout.splitlines()[:2]
    assert first.startswith('lane angle         0 deg from the map x axis, auto: the estimate '
                            'chose 90 deg, but lanes along x sail in less time per m2 swept')
    times = ', '.join(f'{c.angle_deg:g} deg {c.estimated_time_s:,.1f} s'
                      for c in expected.candidates)
    assert second.startswith(f"{'':<18} compared the estimate's angle with lanes along x "
                             f'({times}); kept 0 deg; comparing took ')
    assert f'estimated time     {expected.sailed.estimated_time_s:,.1f} s' in result.stdout


def test_a_route_swept_across_the_lanes_grid_is_said_so(tmp_path):
    # A long thin lake: auto keeps lanes along x (64 of them, the estimate), but the planner
    # sweeps it along y, where it revisits less.
    lake_map = LAKES['long-thin-400x40']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert (plan.angle_deg, plan.chosen.lanes) == (0.0, 64)
    axis, runs = route_lanes(plan.route.cells)
    assert axis == 90 and runs > 64 and plan.route_lane_angle_deg == 90.0
    save_map(lake_map, tmp_path / 'thin.yaml')
    result = subprocess.run([str(COMMAND), 'plan', str(tmp_path / 'thin.yaml'), '--json',
                             str(tmp_path / 'thin.json')], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[1] == (
        f"{'':<18} the route's lanes run across the lanes' grid, at 90 deg ({runs:,} runs "
        'along it): the planner chose that way by its own cost, not by the estimate')
    import json
    document = json.loads((tmp_path / 'thin.json').read_text())
    assert (document['lane_angle_deg'], document['route_lane_angle_deg']) == (0.0, 90.0)
    # Lanes along the grid's lanes: no such line.
    tall = plan_and_sail(LAKES['tall-pond-40x90'](), None, DEFAULT_PLANNER, default_start,
                         measure=False)
    assert tall.describe_route_lanes() == '' and tall.route_lane_angle_deg == tall.angle_deg


def test_route_lanes_are_the_axis_of_more_steps_and_its_runs():
    along_y = [(0, 0), (0, 1), (0, 2), (1, 2), (1, 1), (1, 0), (2, 0), (2, 1)]
    assert route_lanes(along_y) == (90, 3)
    assert route_lanes([(y, x) for x, y in along_y]) == (0, 3)
    # Diagonal steps are neither; a route of one cell has no lanes.
    assert route_lanes([(0, 0), (1, 1), (2, 2)]) == (0, 0)
    assert route_lanes([(4, 4)]) == (0, 0)


def test_an_unmeasured_plan_and_an_offline_sail_keep_the_angle_plan_keeps():
    lake_map = LAKES['tall-pond-40x90']()
    measured = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    unmeasured = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert unmeasured.sailed is None and unmeasured.angle_deg == measured.angle_deg == 0.0
    assert np.array_equal(unmeasured.route.cells, measured.route.cells)
    assert plan_and_sail(lake_map, 90.0, DEFAULT_PLANNER, default_start,
                         measure=False).sailed is None
    sailed = sail_with_replanning(lake_map, lake_map, 10.0, DEFAULT_PLANNER)
    assert sailed.planning['lane_angle_deg'] == 0.0

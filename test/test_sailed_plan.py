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


def test_auto_keeps_the_fastest_of_the_planners_way_the_estimates_lanes_and_lanes_along_x():
    lake_map = LAKES['tall-pond-40x90']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    across = plan_and_sail(lake_map, 90.0, DEFAULT_PLANNER, default_start)
    along_x = plan_and_sail(lake_map, 0.0, DEFAULT_PLANNER, default_start)
    assert plan.chosen == choose_angle(lake_map)[0] and plan.chosen.angle_deg == 90.0
    # At 90 degrees the planner sweeps across the estimate's lanes, so auto also plans the
    # estimate's lanes, along the grid's x: the fastest of the three per m2 swept.
    assert route_lanes(across.route.cells)[0] == 90
    along_lanes = plan_coverage(across.lanes_map, DEFAULT_PLANNER,
                                default_start(across.lanes_map), lanes_along_x=True)
    along = sail_route(along_lanes, across.lanes_map, BoatModel())
    assert route_lanes(along_lanes.cells)[0] == 0
    assert (plan.angle_deg, plan.along_lanes) == (90.0, True) and plan.lanes_map is not lake_map
    assert np.array_equal(plan.sailed.poses, along.poses)
    assert [(c.angle_deg, c.along_lanes, c.estimated_time_s, c.swept_m2)
            for c in plan.candidates] == [
        (90.0, False, pytest.approx(across.sailed.estimated_time_s, rel=1e-12),
         across.route.sweep.swept_m2),
        (90.0, True, pytest.approx(along.estimated_time_s, rel=1e-12),
         along_lanes.sweep.swept_m2),
        (0.0, False, pytest.approx(along_x.sailed.estimated_time_s, rel=1e-12),
         along_x.route.sweep.swept_m2)]
    assert seconds_per_m2(plan) < min(seconds_per_m2(across), seconds_per_m2(along_x))
    # Comparing cost the two ways not kept.
    assert plan.comparison_s == pytest.approx(plan.candidates[0].seconds
                                              + plan.candidates[2].seconds, rel=1e-12)
    assert plan.angle_reason('x').startswith('auto: 44 lanes, the least estimated time')
    assert plan.describe_choice().startswith(
        "compared the planner's own route with one along the estimate's lanes and the "
        f"estimate's angle with lanes along x (90 deg {across.sailed.estimated_time_s:,.1f} s, "
        f"90 deg along the estimate's lanes {along.estimated_time_s:,.1f} s, 0 deg "
        f"{along_x.sailed.estimated_time_s:,.1f} s); kept 90 deg along the estimate's lanes")
    assert plan.describe_route_lanes() == ''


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
    # The estimate's 90 degrees stand the planner's way, though its lanes sail faster.
    assert plan.angle_deg == 90.0 and [c.angle_deg for c in plan.candidates] == [90.0]
    assert plan.sailed.estimated_time_s == along_y.sailed.estimated_time_s
    assert plan.comparison_s == 0.0 and plan.angle_time_s == plan.aligning_s > 0.0
    assert plan.describe_choice() == (
        'no other way was planned to compare: 1,440 reachable cells, over the 1,439 that '
        'comparing is kept to (lake_coverage.sailed_plan.COMPARED_MAX_CELLS)')
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 1440)
    compared = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert (compared.angle_deg, compared.along_lanes) == (90.0, True)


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
    assert first.startswith('lane angle         90 deg from the map x axis, auto: 44 lanes, the '
                            'least estimated time per m2 swept')
    times = ', '.join(f'{c.label} {c.estimated_time_s:,.1f} s' for c in expected.candidates)
    assert second.startswith(f"{'':<18} compared the planner's own route with one along the "
                             f"estimate's lanes and the estimate's angle with lanes along x "
                             f"({times}); kept 90 deg along the estimate's lanes; comparing "
                             'took ')
    assert f'estimated time     {expected.sailed.estimated_time_s:,.1f} s' in result.stdout


def test_a_route_swept_across_the_lanes_grid_is_said_so_or_planned_along_them(
        monkeypatch, tmp_path):
    # A long thin lake: auto keeps lanes along x (64 of them, the estimate), but the planner
    # sweeps it along y, where it revisits less.  Planned along the estimate's lanes too, it
    # sails in less time per m2 swept, and that route is kept.
    from lake_coverage.cli import format_lanes
    lake_map = LAKES['long-thin-400x40']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert (plan.angle_deg, plan.chosen.lanes, plan.along_lanes) == (0.0, 64, True)
    across, along = plan.candidates
    assert (across.along_lanes, along.along_lanes) == (False, True)
    assert along.estimated_time_s / along.swept_m2 < across.estimated_time_s / across.swept_m2
    assert route_lanes(plan.route.cells)[0] == 0 and plan.describe_route_lanes() == ''
    # Over the comparing limit the planner's own way stands, and is said to run across.
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 100)
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    axis, runs = route_lanes(plan.route.cells)
    assert axis == 90 and runs > 64 and plan.route_lane_angle_deg == 90.0
    lines = format_lanes(plan).splitlines()
    assert lines[1:] == [
        f"{'':<18} no other way was planned to compare: "
        f'{plan.route.metrics.reachable_water_cells:,} reachable cells, over the 100 that '
        'comparing is kept to (lake_coverage.sailed_plan.COMPARED_MAX_CELLS)',
        f"{'':<18} the route's lanes run across the lanes' grid, at 90 deg ({runs:,} runs "
        'along it): the planner chose that way by its own cost, not by the estimate']
    monkeypatch.undo()
    save_map(lake_map, tmp_path / 'thin.yaml')
    result = subprocess.run([str(COMMAND), 'plan', str(tmp_path / 'thin.yaml'), '--lane-angle',
                             '0', '--json', str(tmp_path / 'thin.json')], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    import json
    document = json.loads((tmp_path / 'thin.json').read_text())
    # A fixed angle is swept the planner's way: here across the lake, and the grid's lanes.
    assert (document['lane_angle_deg'], document['route_lane_angle_deg']) == (0.0, 90.0)
    assert "the route's lanes run across the lanes' grid, at 90 deg" in result.stdout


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
    assert unmeasured.sailed is None and unmeasured.angle_deg == measured.angle_deg == 90.0
    assert unmeasured.along_lanes and measured.along_lanes
    assert np.array_equal(unmeasured.route.cells, measured.route.cells)
    assert plan_and_sail(lake_map, 90.0, DEFAULT_PLANNER, default_start,
                         measure=False).sailed is None
    sailed = sail_with_replanning(lake_map, lake_map, 10.0, DEFAULT_PLANNER)
    assert sailed.planning['lane_angle_deg'] == 90.0

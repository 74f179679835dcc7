"""The way auto keeps, of every angle and price of a lane it planned: the fastest sailed path."""

from pathlib import Path
import subprocess
import sys

from conftest import example_count
from hypothesis import given, settings
from lake_coverage import benchmark, sailed_plan
from lake_coverage.boat_model import BoatModel, lane_worth_cells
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
from test_sailing import sailing_boats_on_lakes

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


def boat_price(lake_map):
    """Return the price of a lane auto plans by: the default boat's come-about, in cells."""
    return lane_worth_cells(BoatModel().resolved(lake_map.resolution), lake_map.resolution)


def planned_way(grid_map, along_lanes=False, lane_worth=None):
    """Plan and sail one way auto may plan, on its own: return (route, sailed path)."""
    route = plan_coverage(grid_map, DEFAULT_PLANNER, None, lanes_along_x=along_lanes,
                          lane_worth=lane_worth)
    return route, sail_route(route, grid_map, BoatModel())


def test_auto_keeps_the_fastest_of_every_way_and_price_of_a_lane_it_plans():
    lake_map = LAKES['tall-pond-40x90']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    worth = boat_price(lake_map)
    assert worth == pytest.approx(8.0, abs=1e-12)
    assert plan.chosen == choose_angle(lake_map)[0] and plan.chosen.angle_deg == 90.0
    turned = aligned_map(lake_map, 90.0)
    ways = {(90.0, along, price): planned_way(turned, along, price)
            for along in (False, True) for price in (worth, None)}
    ways.update({(0.0, False, price): planned_way(lake_map, False, price)
                 for price in (worth, None)})
    # At its own price the planner sweeps across the estimate's lanes at 90 degrees, so auto
    # also plans along them.  There, at the boat's price, it comes to the route it planned its
    # own way at that price: that one is not sailed twice.
    assert route_lanes(ways[90.0, False, None][0].cells)[0] == 90
    assert route_lanes(ways[90.0, False, worth][0].cells)[0] == 0
    assert np.array_equal(ways[90.0, True, worth][0].cells, ways[90.0, False, worth][0].cells)
    tried = [(90.0, False, worth), (90.0, False, None), (90.0, True, None), (0.0, False, worth),
             (0.0, False, None)]
    assert [c.key for c in plan.candidates] == tried
    for candidate in plan.candidates:
        route, sailed = ways[candidate.key]
        assert candidate.estimated_time_s == pytest.approx(sailed.estimated_time_s, rel=1e-12)
        assert candidate.swept_m2 == route.sweep.swept_m2
    fastest = min(tried, key=lambda key: ways[key][1].estimated_time_s
                  / ways[key][0].sweep.swept_m2)
    assert (plan.angle_deg, plan.along_lanes, plan.lane_worth) == fastest == (90.0, True, None)
    assert plan.lanes_map is not lake_map
    assert np.array_equal(plan.sailed.poses, ways[fastest][1].poses)
    # Comparing cost the ways not kept, and the plan that came to a route planned already.
    assert plan.same_route_s > 0.0
    assert plan.comparison_s == pytest.approx(
        plan.same_route_s + sum(c.seconds for c in plan.candidates if c.key != fastest),
        rel=1e-12)
    assert plan.angle_reason('x').startswith('auto: 44 lanes, the least estimated time')
    times = ', '.join(f'{c.label} {c.estimated_time_s:,.1f} s' for c in plan.candidates)
    assert times.startswith("90 deg 1,550.7 s, 90 deg at the planner's lane price 1,866.9 s, "
                            "90 deg along the estimate's lanes at the planner's lane price "
                            '1,549.4 s, 0 deg ')
    assert plan.describe_choice().startswith(
        "compared the planner's own route with one along the estimate's lanes, the estimate's "
        "angle with lanes along x and the boat's time per lane with the planner's lane price "
        f"({times}); kept 90 deg along the estimate's lanes at the planner's lane price")
    assert plan.describe_route_lanes() == ''


def test_auto_keeps_the_estimates_angle_where_it_sails_in_less_time_per_m2():
    lake_map = LAKES['bays-90']()
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    along_x = plan_and_sail(lake_map, 0.0, DEFAULT_PLANNER, default_start)
    worth = boat_price(lake_map)
    assert plan.angle_deg == plan.chosen.angle_deg == 90.0 and plan.lane_worth == worth
    assert [c.key for c in plan.candidates] == [(90.0, False, worth), (90.0, False, None),
                                                (0.0, False, worth), (0.0, False, None)]
    assert seconds_per_m2(plan) < seconds_per_m2(along_x)
    assert plan.shift_cells == plan.chosen.shift_cells
    assert plan.same_route_s == 0.0
    assert plan.comparison_s == pytest.approx(sum(c.seconds for c in plan.candidates[1:]),
                                              rel=1e-12) and plan.comparison_s > 0.0


def test_over_the_limit_a_turned_estimate_is_compared_with_todays_way_alone(monkeypatch):
    lake_map = LAKES['tall-pond-40x90']()
    worth = boat_price(lake_map)
    _, priced = planned_way(aligned_map(lake_map, 90.0), False, worth)
    _, today = planned_way(lake_map)
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 1439)
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    # The estimate's 90 degrees the planner's way at the boat's price of a lane, and today's
    # way: no lanes along the estimate's, and no second price at 90 degrees, though those
    # sail faster (below).  The estimate's way is the faster of the two, and is kept.
    assert [c.key for c in plan.candidates] == [(90.0, False, worth), (0.0, False, None)]
    assert plan.over_compare_limit and plan.key == (90.0, False, worth)
    assert plan.sailed.estimated_time_s == priced.estimated_time_s < today.estimated_time_s
    assert plan.candidates[1].estimated_time_s == pytest.approx(today.estimated_time_s,
                                                                rel=1e-12)
    assert plan.comparison_s == plan.candidates[1].seconds > 0.0
    assert plan.describe_choice() == (
        "compared the estimate's angle with today's way alone, lanes along x at the planner's "
        'lane price, as the 1,440 reachable cells are over the 1,439 that comparing every way '
        f"is kept to (90 deg {priced.estimated_time_s:,.1f} s, 0 deg at the planner's lane price "
        f'{plan.candidates[1].estimated_time_s:,.1f} s); kept 90 deg; comparing took '
        f'{plan.comparison_s:.2f} s')
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 1440)
    compared = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert compared.key == (90.0, True, None) and not compared.over_compare_limit
    # ragged-128: the estimate turns the lanes, and today's route sails faster per m2 swept.
    ragged = LAKES['ragged-128']()
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 100)
    plan = plan_and_sail(ragged, None, DEFAULT_PLANNER, default_start)
    assert plan.chosen.angle_deg == 90.0 and plan.key == (0.0, False, None)
    assert np.array_equal(plan.route.cells, plan_coverage(ragged, DEFAULT_PLANNER).cells)
    turned = plan.candidates[0]
    assert plan.sailed.estimated_time_s / plan.route.sweep.swept_m2 < \
        turned.estimated_time_s / turned.swept_m2


def test_a_fixed_angle_and_a_planner_that_prices_no_lanes_are_planned_at_its_own_price():
    lake_map = LAKES['rocky-pond-50']()
    fixed = plan_and_sail(lake_map, 0.0, DEFAULT_PLANNER, default_start)
    auto = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start)
    assert auto.angle_deg == 0.0 and fixed.lane_worth is None
    assert np.array_equal(fixed.route.cells, plan_coverage(lake_map, DEFAULT_PLANNER).cells)
    # Priced by the boat's time the planner takes fewer lanes here, and sails faster.
    assert auto.lane_worth == boat_price(lake_map)
    assert [c.key for c in auto.candidates] == [(0.0, False, auto.lane_worth), (0.0, False, None)]
    assert auto.sailed.estimated_time_s < fixed.sailed.estimated_time_s
    # zigzag reads no price: it is planned once.
    zigzag = plan_and_sail(lake_map, None, 'zigzag', default_start)
    assert [c.key for c in zigzag.candidates] == [(0.0, False, auto.lane_worth)]
    assert zigzag.same_route_s == 0.0 and zigzag.describe_choice() == ''
    # bay-64: at both prices the planner takes one tour, so nothing is compared, and it says so.
    bay = plan_and_sail(LAKES['bay-64'](), None, DEFAULT_PLANNER, default_start)
    assert len(bay.candidates) == 1 and bay.same_route_s > 0.0
    assert bay.describe_choice() == \
        f'the other ways planned came to this route ({bay.same_route_s:.2f} s)'


@settings(max_examples=example_count(40), deadline=None)
@given(case=sailing_boats_on_lakes())
def test_auto_keeps_the_fastest_way_it_planned_at_either_price_of_a_lane(case):
    lake_map, boat, model, shore_pass = case
    try:
        plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, boat=boat,
                             model=model, measure=False, shore_pass=shore_pass)
    except PlanningInputError:
        return  # no sweepable water for this boat: test_coverage_grid covers the refusal
    tool_width = boat.resolved(lake_map.resolution).tool_width_m
    worth = lane_worth_cells(model.resolved(tool_width), tool_width)
    keys = [c.key for c in plan.candidates]
    assert len(set(keys)) == len(keys) and plan.lane_worth in (worth, None)
    kept = plan.candidates[keys.index((plan.angle_deg, plan.along_lanes, plan.lane_worth))]
    rates = [sailed_plan._seconds_per_m2(c) for c in plan.candidates if c.refused is None]
    assert sailed_plan._seconds_per_m2(kept) == min(rates)
    # Every way planned at the boat's price was planned at the planner's own too; where that
    # is not a candidate, its route was one planned already.
    for angle_deg, along_lanes, price in keys:
        assert price in (worth, None)
        if (angle_deg, along_lanes, None) not in keys:
            assert plan.same_route_s > 0.0


def test_an_angle_whose_grid_refuses_the_start_gives_way_to_the_other():
    lake_map = LAKES['tall-pond-40x90']()

    def start_only_along_x(grid_map):
        if grid_map is not lake_map:
            raise PlanningInputError('start not on the turned grid')
        return None

    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, start_only_along_x)
    assert plan.angle_deg == 0.0
    # Lanes along x are planned at both prices of a lane.
    worth = boat_price(lake_map)
    assert [(c.key, c.refused) for c in plan.candidates] == [
        ((90.0, False, worth), 'start not on the turned grid'), ((0.0, False, worth), None),
        ((0.0, False, None), None)]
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
                             f"estimate's lanes, the estimate's angle with lanes along x and "
                             f"the boat's time per lane with the planner's lane price "
                             f"({times}); kept 90 deg along the estimate's lanes at the "
                             "planner's lane price; comparing took ")
    assert f'estimated time     {expected.sailed.estimated_time_s:,.1f} s' in result.stdout


def test_a_route_swept_across_the_lanes_grid_is_said_so_or_planned_along_them(
        monkeypatch, tmp_path):
    # A long thin lake: auto keeps lanes along x (64 of them, the estimate).  At its own price
    # of a lane the planner sweeps it along y, where it revisits less; priced by the boat's
    # time it sweeps along the estimate's lanes, in less time per m2 swept, and that is kept.
    from lake_coverage.cli import format_lanes
    lake_map = LAKES['long-thin-400x40']()
    worth = boat_price(lake_map)
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert (plan.angle_deg, plan.chosen.lanes, plan.along_lanes, plan.lane_worth) == (
        0.0, 64, False, worth)
    timed, own = plan.candidates
    assert (timed.key, own.key) == ((0.0, False, worth), (0.0, False, None))
    assert timed.estimated_time_s / timed.swept_m2 < own.estimated_time_s / own.swept_m2
    assert route_lanes(plan.route.cells)[0] == 0 and plan.describe_route_lanes() == ''
    own_route = plan_coverage(lake_map, DEFAULT_PLANNER)
    assert route_lanes(own_route.cells)[0] == 90
    # The route across queues the estimate's lanes, at both prices; each comes to the route
    # planned at the boat's price, so neither is sailed.
    for price in (worth, None):
        assert np.array_equal(plan_coverage(lake_map, DEFAULT_PLANNER, lanes_along_x=True,
                                            lane_worth=price).cells, plan.route.cells)
    assert plan.same_route_s > 0.0
    # Over the comparing limit the boat's price stands alone.
    monkeypatch.setattr(sailed_plan, 'COMPARED_MAX_CELLS', 100)
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, default_start, measure=False)
    assert [c.key for c in plan.candidates] == [(0.0, False, worth)]
    assert format_lanes(plan).splitlines()[1:] == [
        f"{'':<18} no other way was planned to compare: "
        f'{plan.route.metrics.reachable_water_cells:,} reachable cells, over the 100 that '
        'comparing is kept to (lake_coverage.sailed_plan.COMPARED_MAX_CELLS)']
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

"""The benchmark suite, its target checks, and ``lake-coverage bench --quick`` as CI runs it."""

from dataclasses import replace
from pathlib import Path
import subprocess
import sys

from conftest import PAPER_LAKE_YAML
from lake_coverage import benchmark
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.geometry import cell_centres, points_to_cells
from lake_coverage.lanes import choose_angle
from lake_coverage.obstacles import add_obstacles
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import default_start
from lake_coverage.replanning import sail_with_replanning
from lake_coverage.route import RouteMetrics
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import sail_route
from lake_coverage.steered_sail import steer_with_replanning
import numpy as np
import pytest

COMMAND = Path(sys.executable).parent / 'lake-coverage'


def test_the_suite_has_thirty_seeded_lakes_from_50_to_2000_cells_a_side():
    lakes = benchmark.suite(paper_map=PAPER_LAKE_YAML)
    names = [name for name, _ in lakes]
    assert len(names) >= 31 and len(set(names)) == len(names)
    assert names[0] == benchmark.PAPER
    sides = [side for spec in benchmark.SUITE for side in (spec.width, spec.height)]
    assert min(sides) <= 50 and max(sides) == 2000
    assert set(benchmark.SCALING_NAMES) <= set(names)
    assert set(benchmark.QUICK_NAMES) <= set(names)
    assert set(benchmark.DRAWN_NAMES) <= set(names)
    quick = [name for name, _ in benchmark.suite(True, PAPER_LAKE_YAML)]
    assert quick == [name for name in names if name in benchmark.QUICK_NAMES]


def result(lake, planner, revisits, turns, length, time_s=0.1, forced=0, distinct=1000,
           reachable=1000):
    metrics = RouteMetrics(
        route_points=distinct + revisits, distinct_cells=distinct, revisits=revisits,
        repetition_rate=revisits / distinct, reachable_water_cells=reachable,
        covered_water_cells=distinct, coverage=distinct / reachable, path_length_m=length,
        turns=turns, turning_angle_deg=90.0 * turns, unreachable_water_cells=0,
        planning_time_s=time_s)
    return benchmark.Result(lake, 10, 10, planner, reachable, forced, metrics, [time_s],
                            2 ** 20)


def checks_by_name(results):
    return {check.name: check for check in benchmark.targets(results, 'ours', 'theirs')}


def test_targets_are_met_and_missed_by_the_figures_themselves():
    results = [result('a', 'ours', 10, 5, 90.0), result('a', 'theirs', 300, 10, 100.0),
               result('b', 'ours', 20, 5, 90.0, forced=15), result('b', 'theirs', 300, 10, 100.0)]
    checks = checks_by_name(results)
    # Excess over the forced minimum: 1.0 % and 0.5 %.
    assert checks['excess repetition on average at most 1.5 %'].met
    assert checks['excess repetition on average at most 1.5 %'].measured.startswith('0.75%')
    assert checks['excess repetition at most 5 % on every lake'].met
    assert checks['fewer turns than theirs over the suite'].met
    assert checks['total path length no longer than theirs'].met

    results[2] = result('b', 'ours', 80, 12, 120.0)
    checks = checks_by_name(results)
    assert not checks['excess repetition at most 5 % on every lake'].met
    assert checks['excess repetition at most 5 % on every lake'].measured == '8.00% (b)'
    assert not checks['fewer turns than theirs on at least 90 % of lakes'].met
    assert not checks['total path length no longer than theirs'].met


def test_speed_targets_are_checked_per_million_cells():
    big = [result('big', 'ours', 0, 1, 1.0, time_s=4.0, distinct=2_000_000,
                  reachable=2_000_000)]
    check = checks_by_name(big)['at most 3 s per 1,000,000 reachable cells on the largest lakes']
    # 4 s for 2 M cells is 2 s per million.
    assert check.met and check.measured.startswith('2.00 s per million')


def test_bench_quick_prints_every_table_and_meets_coverage(tmp_path):
    markdown = tmp_path / 'bench.md'
    completed = subprocess.run(
        [str(COMMAND), 'bench', '--quick', '--repeat', '1', '--markdown', str(markdown),
         '--png-dir', str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    output = completed.stdout
    for heading in ('## Targets', '## Every planner on every lake', '## Scaling',
                    '## cell_boustrophedon against zigzag_turn'):
        assert heading in output
    assert markdown.read_text() == output
    planned, sailed = output.split('## The sailed path of cell_boustrophedon')
    rows = [line.split(' | ') for line in planned.splitlines()
            if line.startswith('| ') and ' | cell_boustrophedon | ' in line]
    assert len(rows) == len(benchmark.QUICK_NAMES)
    # The sailed path: one row per lake, and no path closer to land than the clearance.
    sailed_rows = [line.split(' | ') for line in sailed.splitlines()
                   if line.startswith('| ') and ' | cell_boustrophedon | ' in line]
    assert [row[0][2:] for row in sailed_rows] == list(benchmark.QUICK_NAMES)
    header = next(line.split(' | ') for line in sailed.splitlines()
                  if line.startswith('| lake | planner | time (s)'))
    too_close, reach = header.index('too close (m)'), header.index('tool reach')
    assert all(row[too_close] == '0.00' for row in sailed_rows)
    # What the tool can reach bounds what it swept, with curves or pivoting.
    for swept in (header.index('swept coverage'), header.index('swept pivoting')):
        assert all(float(row[swept][:-1]) <= float(row[reach][:-1]) for row in sailed_rows)
    assert '| 0 m of path closer to land than the clearance, on every lake | 0 lakes with ' \
        'some; most 0.00 m (paper) | yes |' in sailed
    assert all(row[4] == '100.00%' for row in rows)
    paper = next(row for row in rows if row[0] == '| paper')
    assert paper[5] == '0.00%'
    assert '| coverage 100 % of reachable water on every lake | lowest 100.00% | yes |' in output
    assert '| paper lake: 0 revisits | 0 | yes |' in output
    drawn = sorted(path.name for path in tmp_path.glob('*.png'))
    assert 'islands-100_cell_boustrophedon.png' in drawn
    assert len(drawn) == 2 * 3


def test_bench_with_a_boat_plans_every_lake_on_its_coverage_grid():
    lakes = [lake for lake in benchmark.suite(paper_map=PAPER_LAKE_YAML)
             if lake[0] in (benchmark.PAPER, 'pond-50')]
    lines = []
    results = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1, progress=lines.append,
                            boat=BoatGeometry(2.0, 2.0, 1.0))
    # The paper lake (1 m cells, 8 x 5) has no water 2 m from its shore.
    assert lines[0].startswith('paper: left out: no water is sweepable')
    pond, = results
    assert (pond.lake, pond.width, pond.height) == ('pond-50', 25, 25)
    assert pond.metrics.coverage == 1.0
    assert pond.sweep.sweepable_m2 == pond.reachable * 4.0
    areas = pond.sweep.areas
    assert areas.clearance_m2 + areas.footprint_m2 + areas.navigable_m2 == areas.water_m2
    table = benchmark.boat_table(results, DEFAULT_PLANNER)
    assert table.splitlines()[2].startswith(
        f'| pond-50 | 25x25 | 2 | {areas.water_m2:,.0f} | {areas.clearance_m2:,.0f} | '
        f'{areas.footprint_m2:,.0f} | 0 | {pond.sweep.sweepable_m2:,.0f} | '
        f'{pond.sweep.swept_m2:,.0f} | 100.00% | ')


def test_bench_plans_every_lake_on_the_lanes_grid_of_its_lane_angle():
    lakes = [lake for lake in benchmark.suite() if lake[0] == 'tall-pond-40x90']
    along_x, = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1, sail=(DEFAULT_PLANNER,))
    along_y, = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1, sail=(DEFAULT_PLANNER,),
                             lane_angle_deg=90.0)
    # A quarter turn lays the 40 x 90 lake's cells onto a 90 x 40 grid, the same water.
    assert (along_x.width, along_x.height, along_x.lane_angle_deg) == (40, 90, 0.0)
    assert (along_y.width, along_y.height, along_y.lane_angle_deg) == (90, 40, 90.0)
    assert along_y.reachable == along_x.reachable and along_y.metrics.coverage == 1.0
    assert along_y.metrics.turning_angle_deg != along_x.metrics.turning_angle_deg
    header, _, *rows = benchmark.sailing_table([along_x, along_y]).splitlines()
    column = header.split(' | ').index('lane angle (deg)')
    assert [row.split(' | ')[column] for row in rows] == ['0', '90']
    # Auto: the estimate turns this lake's lanes to 90 degrees.  The planner would sweep
    # that grid across its lanes, and along x the sailed path takes less time per square metre
    # swept; but along the estimate's lanes it takes less still, and bench plans it so.
    assert choose_angle(lakes[0][1]())[0].angle_deg == 90.0
    assert along_x.sailed.estimated_time_s / along_x.sailed.swept_m2 < \
        along_y.sailed.estimated_time_s / along_y.sailed.swept_m2
    chosen, = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1, lane_angle_deg=None,
                            sail=(DEFAULT_PLANNER,), keep=('tall-pond-40x90',))
    kept = plan_and_sail(lakes[0][1](), None, DEFAULT_PLANNER, lambda grid_map: None)
    assert kept.along_lanes and chosen.lane_angle_deg == 90.0 and chosen.angle_time_s > 0.0
    assert np.array_equal(chosen.route.cells, kept.route.cells)
    assert chosen.sailed.estimated_time_s == kept.sailed.estimated_time_s < \
        along_x.sailed.estimated_time_s
    # Today's route is lanes along x, the planner's way, sailed pivoting: the first run's
    # own, and planned again for the other two.
    assert along_x.today == benchmark.TodaysRoute(along_x.metrics.turning_angle_deg,
                                                  along_x.pivoting.estimated_time_s)
    for other in (along_y, chosen):
        assert other.today.route_turning_deg == along_x.metrics.turning_angle_deg
        assert other.today.pivoting_time_s == pytest.approx(along_x.pivoting.estimated_time_s,
                                                            rel=1e-12)
        assert other.today.route_turning_deg != other.metrics.turning_angle_deg


@pytest.mark.parametrize('arguments, message', [
    (['--lane-angle', 'steep'], '--lane-angle must be auto or a number of degrees'),
    (['--seeds', '2'], '--seeds does nothing without --obstacles'),
    (['--tool-width', '-1'], 'tool width (tool_width_m) must be more than 0 m'),
    (['--planners', 'spiral'], "unknown planner 'spiral'"),
    (['--repeat', '0'], '--repeat must be at least 1'),
    (['--baseline-repeat', '0'], '--baseline-repeat must be at least 1'),
    (['--png-dir', '/no/such/folder'], 'no such folder for --png-dir'),
    (['--obstacles', '--planners', 'cell_boustrophedon', 'zigzag'],
     '--obstacles sails one planner'),
    (['--obstacles', '--lakes', 'atlantis'], "unknown lake 'atlantis' for --lakes"),
    (['--obstacles', '--seeds', '0'], '--seeds must be at least 1'),
    (['--obstacles', '--png-dir', '.'], '--obstacles draws nothing'),
    (['--obstacles', '--lane-angle', '30'], '--obstacles sails lanes along x'),
    (['--obstacles', '--repeat', '2'], '--repeat does nothing with --obstacles'),
    (['--obstacles', '--current-speed', '0.3'], '--current-speed does nothing with --obstacles'),
    (['--obstacles', '--shore-pass'], '--shore-pass does nothing with --obstacles'),
    (['--obstacles', '--no-pivot'], '--no-pivot does nothing with --obstacles'),
    (['--steer'], '--steer does nothing without --obstacles'),
    (['--obstacles', '--steer', '--current-speed', '0.3'],
     '--current-speed does nothing with --obstacles'),
    (['--current-speed', '1.5'], 'current (current_mps) must be a number of m/s from 0 up to, '
     'not including, the speed (1.5 m/s)'),
])
def test_bench_bad_arguments_are_one_line_and_exit_2(arguments, message):
    completed = subprocess.run([str(COMMAND), 'bench', '--quick', *arguments],
                               capture_output=True, text=True, timeout=60)
    assert completed.returncode == 2
    assert message in completed.stderr
    assert 'Traceback' not in completed.stderr


def test_bench_current_speed_widens_the_sailed_turns_as_the_planner_node_does():
    arguments = ['bench', '--lakes', 'pond-50', '--planners', DEFAULT_PLANNER, '--repeat', '1']
    figures = {}
    for current in ('0', '0.3'):
        completed = subprocess.run([str(COMMAND), *arguments, '--current-speed', current],
                                   capture_output=True, text=True, timeout=120)
        assert completed.returncode == 0, completed.stderr
        row, = (line for line in completed.stdout.splitlines()
                if line.startswith(f'| pond-50 | {DEFAULT_PLANNER} | ') and line.count('|') > 20)
        figures[current] = (completed.stdout, row.split(' | ')[2])
    assert 'paths held in a current of up to 0.3 m/s (turns as wide as the boat holds in it, ' \
        '`BoatModel.path_turn_radius_m`)' in figures['0.3'][0]
    assert 'held in a current' not in figures['0'][0]
    # The time column is that of the path planned for the current, and of none without it.
    lake_map = dict(benchmark.suite())['pond-50']()
    route = plan_coverage(lake_map, DEFAULT_PLANNER)
    for current in ('0', '0.3'):
        sailed = sail_route(route, lake_map, BoatModel(current_mps=float(current)))
        assert figures[current][1] == f'{sailed.estimated_time_s:,.0f}'
    assert figures['0'][1] != figures['0.3'][1]


def test_bench_shore_pass_sails_both_boats_round_the_shores():
    arguments = ['bench', '--lakes', 'pond-50', '--planners', DEFAULT_PLANNER, '--repeat', '1']
    figures = {}
    for option in ([], ['--shore-pass']):
        completed = subprocess.run([str(COMMAND), *arguments, *option], capture_output=True,
                                   text=True, timeout=120)
        assert completed.returncode == 0, completed.stderr
        sailed = completed.stdout.split('## The sailed path of cell_boustrophedon')[1]
        header = next(line.split(' | ') for line in sailed.splitlines()
                      if line.startswith('| lake | planner | time (s)'))
        row, = (line.split(' | ') for line in sailed.splitlines()
                if line.startswith(f'| pond-50 | {DEFAULT_PLANNER} | '))
        figures[bool(option)] = (sailed, {name: row[header.index(name)] for name in (
            'time (s)', 'time pivoting (s)', 'swept coverage', 'swept pivoting')})
    assert 'with the shore pass (--shore-pass' in figures[True][0]
    assert 'with the shore pass' not in figures[False][0]
    # The columns are those of the route sailed with the pass, by both boats.
    lake_map = dict(benchmark.suite())['pond-50']()
    route = plan_coverage(lake_map, DEFAULT_PLANNER)
    for shore_pass in (False, True):
        sailed, pivoting = (sail_route(route, lake_map, model, shore_pass) for model in
                            (BoatModel(), BoatModel(turn_radius_m=0.0)))
        assert figures[shore_pass][1] == {
            'time (s)': f'{sailed.estimated_time_s:,.0f}',
            'time pivoting (s)': f'{pivoting.estimated_time_s:,.0f}',
            'swept coverage': f'{sailed.swept_coverage:.2%}',
            'swept pivoting': f'{pivoting.swept_coverage:.2%}'}
    assert figures[True][1]['swept coverage'] != figures[False][1]['swept coverage']


def sail(lake, cells, length, omniscient, latencies, coverage=1.0, entries=0, seed=0):
    report = {'coverage': coverage, 'length_m': length, 'replans': len(latencies),
              'stops_at_unseen_obstacles': 0, 'truth_land_entries': entries,
              'unreachable_m2': 0.0}
    return benchmark.ObstacleSail(lake, cells, seed, 10, report, latencies, omniscient, 1.0)


def test_obstacle_sail_targets_are_met_and_missed_by_the_figures_themselves():
    sails = [sail('a', 1000, 105.0, 100.0, [0.2, 0.4, 3.0]),
             sail('b', 2_000_000, 110.0, 100.0, [5.0])]
    checks = {check.name: check for check in benchmark.obstacle_sail_targets(sails)}
    length = checks['sailed length at most 110 % of the omniscient plans, over the suite']
    assert length.met and length.measured == '107.5% (215 m against 200 m)'
    # The median of a's replans is 0.4 s; b is over a million cells, so its 5 s is not held.
    latency = checks['median replan latency at most 1 s, on lakes up to 1,000,000 cells']
    assert latency.met
    assert latency.measured == 'at most 0.4000 s (a seed 0, 1,000 cells); the longest replan ' \
        '3.000 s'
    assert checks["the boat enters the truth's land 0 times, on every sail"].met
    sails = [sail('a', 1000, 130.0, 100.0, [1.5], coverage=0.985, entries=1)]
    checks = {check.name: check for check in benchmark.obstacle_sail_targets(sails)}
    assert not any(check.met for check in checks.values())
    assert checks["coverage at least 99 % of the truth's reachable water, on every sail"] \
        .measured == 'lowest 98.50% (a seed 0)'


def test_sails_among_obstacles_are_those_of_the_sail_loop_and_the_planner():
    lakes = [lake for lake in benchmark.suite() if lake[0] == 'pond-50']
    first, = benchmark.sail_among_obstacles(lakes, seeds=1)
    lake_map = lakes[0][1]()
    start = default_start(lake_map.water)
    for seed, row in enumerate((first,)):
        truth, obstacles = add_obstacles(lake_map, benchmark.OBSTACLE_COUNTS[seed], 6.0, seed,
                                         start)
        again = sail_with_replanning(lake_map, truth, 20.0, start=start, lane_angle_deg=0.0)
        report = again.report()
        assert row.obstacles == len(obstacles) and row.seed == seed
        assert (row.report['length_m'], row.report['coverage'], row.report['replans']) == \
            (report['length_m'], report['coverage'], report['replans'])
        assert len(row.latencies_s) == report['replans']
        assert row.omniscient_m == plan_coverage(truth, start=start).metrics.path_length_m
    table = benchmark.obstacle_sail_table([first]).splitlines()
    assert table[2].startswith(f'| pond-50 | 970 | 0 | {first.obstacles} | '
                               f'{first.report["coverage"]:.2%} | ')


def test_bench_obstacles_prints_the_sails_and_their_targets(tmp_path):
    markdown = tmp_path / 'sails.md'
    completed = subprocess.run(
        [str(COMMAND), 'bench', '--obstacles', '--lakes', 'pond-50', 'bay-64', '--seeds', '1',
         '--markdown', str(markdown)], capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    output = completed.stdout
    assert markdown.read_text() == output
    targets, sails = output.split('## Every sail')
    rows = [line for line in sails.splitlines() if line.startswith('| ') and ' | 0 | ' in line]
    assert [row.split(' | ')[0][2:] for row in rows] == ['pond-50', 'bay-64']
    assert "| the boat enters the truth's land 0 times, on every sail | 0 at most, over 2 " \
        'sails | yes |' in targets
    assert '| median replan latency at most 1 s, on lakes up to 1,000,000 cells | at most ' \
        in targets
    assert completed.stderr.splitlines()[0].startswith('pond-50 seed 0: ')


def steered(lake, clearance, half_hull, coverage=1.0, ended='the path is done', seed=0):
    report = {'lowest_clearance_m': clearance, 'half_hull_m': half_hull, 'coverage': coverage,
              'ended': ended}
    return benchmark.SteeredObstacleSail(lake, 1000, seed, 10, report, 1.0)


def test_steered_obstacle_targets_are_met_and_missed_by_the_figures_themselves():
    checks = benchmark.steered_obstacle_targets([steered('a', 2.5, 1.0),
                                                 steered('b', 1.25, 1.0, seed=2)])
    assert [check.met for check in checks] == [True, True, True]
    assert checks[0].measured == '+0.250 m beyond half the hull at the least (b seed 2)'
    assert checks[2].measured == '2 of 2'
    checks = benchmark.steered_obstacle_targets(
        [steered('a', 0.9, 1.0, coverage=0.98, ended='it stopped twice at (1.0, 2.0): x')])
    assert [check.met for check in checks] == [False, False, False]
    assert checks[0].measured == '-0.100 m beyond half the hull at the least (a seed 0)'
    assert checks[1].measured == 'lowest 98.00% (a seed 0)'
    assert checks[2].measured == '0 of 1; a seed 0: it stopped twice at (1.0, 2.0): x'


def test_bench_obstacles_steer_sails_what_sail_steer_sails(tmp_path):
    boat, model = BoatGeometry(3.0, 2.0, 1.0), BoatModel(turn_radius_m=3.0)
    lakes = [lake for lake in benchmark.suite() if lake[0] == 'bay-64']
    first, = benchmark.steer_among_obstacles(lakes, seeds=1, boat=boat, model=model)
    lake_map = lakes[0][1]()
    route = plan_coverage(lake_map, boat=boat)
    start, = points_to_cells(cell_centres([route.start], route.grid.lake_map), lake_map)
    # The disc kept clear: the obstacles' 6 m, the boat's 2 m clearance and its 3 m tool.
    truth, obstacles = add_obstacles(lake_map, benchmark.OBSTACLE_COUNTS[0], 6.0, 0,
                                     tuple(start), clear_radius_m=11.0)
    again = steer_with_replanning(lake_map, truth, 20.0, start=tuple(start), boat=boat,
                                  model=model, lane_angle_deg=0.0)
    # The same sail but for the wall time its replans took.
    figures = {key: value for key, value in again.report().items()
               if key != 'median_replan_latency_s'}
    assert first.obstacles == len(obstacles)
    assert {key: first.report[key] for key in figures} == figures
    markdown = tmp_path / 'steered.md'
    completed = subprocess.run(
        [str(COMMAND), 'bench', '--obstacles', '--steer', '--lakes', 'bay-64', '--seeds', '1',
         '--tool-width', '3', '--hull-width', '2', '--safety-margin', '1', '--turn-radius', '3',
         '--markdown', str(markdown)], capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    assert markdown.read_text() == completed.stdout
    targets, sails = completed.stdout.split('## Every sail')
    report = first.report
    assert f"| the hull keeps off the truth's land along every track | " \
        f"{report['lowest_clearance_m'] - 1.0:+.3f} m beyond half the hull at the least " \
        '(bay-64 seed 0) | yes |' in targets
    row, = [line for line in sails.splitlines() if line.startswith('| bay-64 ')]
    assert row.startswith(f'| bay-64 | {first.cells:,} | 0 | {len(obstacles)} | '
                          f"{report['ended']} | {report['swept_coverage']:.2%} | ")


def test_bench_obstacles_steer_sails_a_boat_with_no_margin_to_the_end_and_says_how():
    completed = subprocess.run(
        [str(COMMAND), 'bench', '--obstacles', '--steer', '--lakes', 'pond-50', '--seeds', '1'],
        capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    # The default boat: hull one cell, no margin. Its path runs exactly half the hull from
    # the shore; where pursuit would cut inside it, the boat sails the path itself.
    assert 'The boat has no safety margin: its paths run exactly half the hull from land' \
        in completed.stdout
    assert '| every sail ends with its path done | 1 of 1 | yes |' in completed.stdout
    assert "| the hull keeps off the truth's land along every track | +0.000 m beyond half " \
        'the hull at the least (pond-50 seed 0) | yes |' in completed.stdout


def test_the_turning_and_time_targets_are_against_todays_routes():
    lakes = [lake for lake in benchmark.suite() if lake[0] == 'pond-50']
    sailed, = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1, sail=(DEFAULT_PLANNER,),
                            lane_angle_deg=90.0)
    turning, time_s = sailed.sailed.turning_deg, sailed.pivoting.estimated_time_s
    own = sailed.metrics.turning_angle_deg

    def checks(today):
        return {target.name: target for target in
                benchmark.sailing_targets([replace(sailed, today=today)])}

    turning_name = "total turning at most 60 % of today's routes'"
    today_name = "no lake slower than today's route, both sailed by a boat that pivots"
    met = checks(benchmark.TodaysRoute(turning / 0.5, time_s * 1.25))
    assert met[turning_name].met and met[turning_name].measured == (
        f"{turning:,.0f} deg against today's {turning / 0.5:,.0f} (50%; the routes' own "
        f'{own:,.0f}, {turning / own:.0%})')
    assert met[today_name].met and met[today_name].measured == '0 slower; the suite x0.8000'
    missed = checks(benchmark.TodaysRoute(turning / 0.7, time_s / 1.25))
    assert not missed[turning_name].met and missed[turning_name].measured.startswith(
        f"{turning:,.0f} deg against today's {turning / 0.7:,.0f} (70%;")
    assert not missed[today_name].met
    assert missed[today_name].measured == '1 slower (pond-50 by 25.00%); the suite x1.2500'
    # The route's own pivoting is a target of its own, which today's route does not move.
    own_name = 'no lake slower than the same route sailed by a boat that pivots'
    assert met[own_name] == missed[own_name]


def test_the_peak_memory_of_planning_and_smoothing_is_measured_and_checked():
    lakes = [lake for lake in benchmark.suite() if lake[0] == 'pond-50']
    sailed, = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1, sail=(DEFAULT_PLANNER,))
    plain, = benchmark.run(lakes, [DEFAULT_PLANNER], repeat=1)
    # The child that smooths has planned first, so its peak is at least planning's.
    assert sailed.smoothing_peak_bytes >= sailed.peak_bytes > 0
    assert plain.smoothing_peak_bytes is None
    name = ('planning and smoothing at most 1.5 GB peak memory on lakes of 900 reachable '
            'cells or more')
    check = {target.name: target for target in
             benchmark.sailing_targets([sailed], million=900)}[name]
    assert check.met and check.measured.startswith(
        f'{sailed.smoothing_peak_bytes / 1e9:.2f} GB (pond-50, {sailed.reachable:,} cells; '
        f'planning alone {sailed.peak_bytes / 1e9:.2f} GB)')
    heavy = replace(sailed, smoothing_peak_bytes=int(1.6e9))
    assert not {target.name: target for target in
                benchmark.sailing_targets([heavy], million=900)}[name].met

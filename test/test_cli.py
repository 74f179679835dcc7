"""The ``lake-coverage`` command as a user runs it, in a separate process."""

import json
from pathlib import Path
import re
import resource
import signal
import subprocess
import sys

from conftest import PAPER_LAKE_YAML
from lake_coverage.maps import load_map
from lake_coverage.route import measure_route
import numpy as np
import pytest

COMMAND = Path(sys.executable).parent / 'lake-coverage'


def run(*arguments):
    return subprocess.run([str(COMMAND), *map(str, arguments)], capture_output=True, text=True,
                          timeout=120)


def test_console_script_is_installed():
    assert COMMAND.is_file(), f'{COMMAND} missing: run make venv'


def test_planners_lists_each_planner_on_one_line():
    result = run('planners')
    assert result.returncode == 0
    names = [line.split()[0] for line in result.stdout.splitlines()]
    assert names == ['cell_boustrophedon', 'zigzag', 'zigzag_turn']


def test_plan_prints_the_table_and_writes_json_and_png(tmp_path):
    result = run('plan', PAPER_LAKE_YAML, '--planner', 'zigzag_turn', '--json',
                 tmp_path / 'route.json', '--png', tmp_path / 'route.png')
    assert result.returncode == 0, result.stderr
    assert 'repetition rate    21.2% (7 revisits / 33 distinct cells)' in result.stdout
    assert 'coverage           100.0% (33 / 33 reachable water cells)' in result.stdout
    document = json.loads((tmp_path / 'route.json').read_text())
    assert document['planner'] == 'zigzag_turn'
    assert document['start'] == [0, 4]
    assert document['cells'][0] == [0, 4]
    # Every metric can be recomputed from the file and the map alone.
    lake_map = load_map(PAPER_LAKE_YAML)
    recomputed = measure_route(np.array(document['cells']), lake_map.water,
                               document['resolution'], document['metrics']['planning_time_s'])
    assert recomputed.as_dict() == document['metrics']
    assert (tmp_path / 'route.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_start_and_connectivity_are_honoured(tmp_path):
    result = run('plan', PAPER_LAKE_YAML, '--planner', 'zigzag', '--start', '7', '0',
                 '--connectivity', '8', '--json', tmp_path / 'r.json')
    assert result.returncode == 0, result.stderr
    document = json.loads((tmp_path / 'r.json').read_text())
    assert document['start'] == [7, 0]
    assert document['connectivity'] == 8


def test_boat_widths_make_the_coverage_grid_and_the_sweep_report(tmp_path):
    demo = PAPER_LAKE_YAML.parent / 'demo_lake.yaml'
    result = run('plan', demo, '--tool-width', '6', '--hull-width', '3', '--safety-margin',
                 '1.5', '--json', tmp_path / 'route.json')
    assert result.returncode == 0, result.stderr
    assert 'boat               tool 6 m, hull 3 m, safety margin 1.5 m: keeps 3 m from land' \
        in result.stdout
    assert 'coverage grid      107 x 74 cells of 6 m\n' in result.stdout
    document = json.loads((tmp_path / 'route.json').read_text())
    sweep = document['sweep']
    assert document['coverage_grid'] == {'width': 107, 'height': 74, 'cell_m': 6.0,
                                         'origin': [0.0, 0.0, 0.0]}
    metrics = document['metrics']
    assert sweep['swept_m2'] == metrics['covered_water_cells'] * 36.0
    assert f'swept area         {sweep["swept_m2"]:,.1f} of {sweep["sweepable_m2"]:,.1f} m2 ' \
        'sweepable (100.0%)' in result.stdout
    assert f'unsweepable water  {sweep["unsweepable_m2"]:,.1f} of 134,828.0 m2: ' \
        f'{sweep["clearance_m2"]:,.1f} within the clearance' in result.stdout
    assert sweep['unsweepable_m2'] > 0 and sweep['clearance_m2'] > 0


@pytest.mark.parametrize('arguments, message', [
    (['plan', PAPER_LAKE_YAML, '--tool-width', '0'],
     'tool width (tool_width_m) must be more than 0 m, got 0'),
    (['plan', PAPER_LAKE_YAML, '--hull-width', '3'], 'no water is sweepable'),
    (['plan', PAPER_LAKE_YAML.parent / 'demo_lake.yaml', '--hull-width', '10', '--start', '165',
      '209'], 'start (165, 209) is water, but not sweepable: it is within 5 m'),
    (['plan', 'no/such/map.yaml'], 'no/such/map.yaml: map file does not exist'),
    (['plan', PAPER_LAKE_YAML, '--start', '8', '0'], 'start (8, 0) is outside the map'),
    (['plan', PAPER_LAKE_YAML, '--start', '3', '4'], 'start (3, 4) is not water'),
    (['plan', PAPER_LAKE_YAML, '--speed', '0'],
     'speed (speed_mps) must be a positive number of m/s, got 0.0'),
    (['plan', PAPER_LAKE_YAML, '--turn-radius', '-2'],
     'turning radius (turn_radius_m) must be a number of metres, 0 or more, got -2.0'),
    (['plan', PAPER_LAKE_YAML, '--steer', '--current', 'inf', '0'],
     'the current must be two finite numbers of m/s, got (inf, 0.0)'),
    (['plan', PAPER_LAKE_YAML, '--current', '0.9', '1.2'],
     'current (current_mps) must be a number of m/s from 0 up to, not including, the speed '
     '(1.5 m/s)'),
    (['plan', PAPER_LAKE_YAML, '--max-map-cells', '-5'],
     '--max-map-cells must be a whole number of at least 1, got -5'),
    (['import', PAPER_LAKE_YAML, '--resolution', '1', '-o', 'x.yaml', '--max-map-cells', '0'],
     '--max-map-cells must be a whole number of at least 1, got 0'),
    (['bench', '--quick', '--yaw-rate', 'nan'],
     'yaw rate (yaw_rate_dps) must be a positive number of deg/s, got nan'),
])
def test_bad_input_is_one_line_and_exit_2(arguments, message):
    result = run(*arguments)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith(f'lake-coverage: error: {message}')
    assert 'Traceback' not in result.stderr


def _in_two_gigabytes():
    # Address space, not resident memory: a run that tried to allocate tens of gigabytes
    # fails at once instead of pressing the machine.
    resource.setrlimit(resource.RLIMIT_AS, (2 * 2 ** 30, 2 * 2 ** 30))


def test_a_tool_or_a_turning_radius_far_beyond_the_map_is_planned_in_bounded_memory():
    # Both took gigabytes: the turned grids of a 1e9 m tool grew by three quarters of its cell
    # (the process was killed), and OMPL's Dubins curves of a 1e9 m radius were sampled.
    tool = subprocess.run([str(COMMAND), 'plan', str(PAPER_LAKE_YAML), '--tool-width', '1e9'],
                          capture_output=True, text=True, timeout=120,
                          preexec_fn=_in_two_gigabytes)
    assert tool.returncode == 2, tool.stderr
    assert tool.stderr == ('lake-coverage: error: no water is sweepable: no 1e+09 m tool cell '
                           'fits on water that keeps 0.5 m (half the hull width plus the safety '
                           'margin) from land and the map edge\n')
    radius = subprocess.run([str(COMMAND), 'plan', str(PAPER_LAKE_YAML), '--turn-radius', '1e9'],
                            capture_output=True, text=True, timeout=120,
                            preexec_fn=_in_two_gigabytes)
    assert radius.returncode == 0, radius.stderr
    assert 'sailed turning     2,430 deg: 0 fillets, 0 Dubins turns, 24 pivots\n' in \
        radius.stdout


def test_a_reader_that_stops_reading_ends_the_command_quietly():
    # As `lake-coverage plan MAP | head -1` does once head has its line.  The reader is gone
    # before the table's first line (planning takes a second), so that line is the one that
    # finds the pipe closed, every time.
    process = subprocess.Popen([str(COMMAND), 'plan', str(PAPER_LAKE_YAML)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    process.stdout.close()
    assert process.wait(timeout=120) == 128 + signal.SIGPIPE
    assert process.stderr.read() == ''


def test_plan_sails_the_route_and_writes_the_path_as_json(tmp_path):
    result = run('plan', PAPER_LAKE_YAML.parent / 'demo_lake.yaml', '--tool-width', '6',
                 '--hull-width', '3', '--safety-margin', '1.5', '--turn-radius', '3',
                 '--json', tmp_path / 'route.json')
    assert result.returncode == 0, result.stderr
    document = json.loads((tmp_path / 'route.json').read_text())
    sailing, path = document['sailing'], document['path']
    assert path['frame'] == 'map' and len(path['points'][0]) == 3
    assert sailing['boat_model'] == {'speed_mps': 1.5, 'turn_radius_m': 3.0,
                                     'yaw_rate_dps': 30.0, 'current_mps': 0.0,
                                     'can_pivot': True}
    assert sailing['too_close_m'] == 0.0 and sailing['lowest_clearance_m'] >= 3.0
    # The figures are the path's own: its length, and the time of the time model.
    points = np.array(path['points'])
    assert sailing['length_m'] == pytest.approx(np.hypot(*np.diff(points[:, :2], axis=0).T).sum())
    assert f'estimated time     {sailing["estimated_time_s"]:,.1f} s' in result.stdout
    assert f'lowest clearance   {sailing["lowest_clearance_m"]:.3f} m' in result.stdout


def test_a_boat_at_1e300_m_per_s_gets_a_time_line_that_can_be_read(tmp_path):
    result = run('plan', PAPER_LAKE_YAML, '--speed', '1e300', '--json', tmp_path / 'r.json')
    assert result.returncode == 0, result.stderr
    sailing = json.loads((tmp_path / 'r.json').read_text())['sailing']
    # The JSON keeps every digit; the table gives 3 where its decimals would give 0.0 or 301.
    assert sailing['time_floor_s'] < 1e-290 and sailing['time_over_floor'] > 1e290
    line = next(line for line in result.stdout.splitlines()
                if line.startswith('estimated time'))
    assert line.startswith(f'estimated time     {sailing["estimated_time_s"]:,.1f} s, '
                           f'{sailing["time_over_floor"]:.3g} x the floor of '
                           f'{sailing["time_floor_s"]:.3g} s (')
    assert len(line) < 200


def test_the_sailed_turning_line_says_why_the_boat_pivots_where_it_chose_to():
    from types import SimpleNamespace
    from lake_coverage.cli import _pivot_reasons
    every = SimpleNamespace(quicker_pivots=3, shore_corner_pivots=2, sweeping_pivots=4)
    assert _pivot_reasons(every) == (' (3 of them where a Dubins turn fits but takes longer, 2 on '
                                     'convex corners of the shore pass, which only a pivot '
                                     'sweeps, 4 on corners of lane ends whose outer corner a '
                                     'fillet would leave unswept)')
    assert _pivot_reasons(SimpleNamespace(quicker_pivots=0, shore_corner_pivots=2,
                                          sweeping_pivots=0)) == \
        ' (2 of them on convex corners of the shore pass, which only a pivot sweeps)'
    assert _pivot_reasons(SimpleNamespace(quicker_pivots=0, shore_corner_pivots=0,
                                          sweeping_pivots=1)) == \
        ' (1 of them on corners of lane ends whose outer corner a fillet would leave unswept)'
    assert _pivot_reasons(SimpleNamespace(quicker_pivots=0, shore_corner_pivots=0,
                                          sweeping_pivots=0)) == ''


def test_plan_shore_pass_sails_round_every_shore_and_says_so(tmp_path):
    from lake_coverage.boat_model import BoatModel
    from lake_coverage.planning import plan_coverage
    from lake_coverage.sailing import sail_route
    documents = {}
    for option in ([], ['--shore-pass']):
        result = run('plan', PAPER_LAKE_YAML, *option, '--json', tmp_path / 'route.json')
        assert result.returncode == 0, result.stderr
        documents[bool(option)] = (result.stdout,
                                   json.loads((tmp_path / 'route.json').read_text()))
        (tmp_path / 'route.json').unlink()
    lake_map = load_map(PAPER_LAKE_YAML)
    sailed = sail_route(plan_coverage(lake_map), lake_map, BoatModel(), shore_pass=True)
    stdout, document = documents[True]
    # The paper lake: its outer shore and the shores of its five islands.
    assert sailed.shore_loops == 6
    assert 'and 6 shores sailed right round (--shore-pass)' in stdout
    assert document['sailing']['shore_loops'] == 6
    # The default boat pivots, so it pivots on the pass's convex corners, and says so.
    assert sailed.shore_corner_pivots == 12
    # No Dubins turn fits on this lake, so none of its pivots is there for being quicker.
    assert sailed.quicker_pivots == 0
    assert (f'{sailed.pivots} pivots (12 of them on convex corners of the shore pass, which '
            'only a pivot sweeps)') in stdout
    assert document['sailing']['shore_corner_pivots'] == 12
    assert document['sailing']['swept_m2'] == pytest.approx(sailed.swept_m2)
    assert np.allclose(document['path']['points'], sailed.poses)
    stdout, document = documents[False]
    assert 'shores sailed right round' not in stdout and 'convex corners' not in stdout
    assert document['sailing']['shore_loops'] == 0
    assert document['sailing']['shore_corner_pivots'] == 0
    assert document['sailing']['swept_m2'] < sailed.swept_m2


def test_plan_no_pivot_cuts_lane_ends_short_instead_and_says_so(tmp_path):
    from lake_coverage.boat_model import BoatModel
    from lake_coverage.coverage_grid import BoatGeometry
    from lake_coverage.planning import plan_coverage
    from lake_coverage.sailing import sail_route
    demo = PAPER_LAKE_YAML.parent / 'demo_lake.yaml'
    boat = ['--tool-width', '6', '--hull-width', '4', '--safety-margin', '2', '--turn-radius',
            '6', '--lane-angle', '0']
    result = run('plan', demo, *boat, '--no-pivot', '--json', tmp_path / 'route.json')
    assert result.returncode == 0, result.stderr
    document = json.loads((tmp_path / 'route.json').read_text())
    lake_map = load_map(demo)
    route = plan_coverage(lake_map, boat=BoatGeometry(6.0, 4.0, 2.0))
    pivoting, cut = (sail_route(route, lake_map, BoatModel(turn_radius_m=6.0, can_pivot=flag))
                     for flag in (True, False))
    assert document['sailing']['boat_model']['can_pivot'] is False
    assert (document['sailing']['cut_turns'], document['sailing']['pivots']) == \
        (cut.cut_turns, cut.pivots)
    assert np.allclose(document['path']['points'], cut.poses)
    # Lanes 6 m apart are closer than twice the 6 m radius: most U-turns at the shore pivot
    # unless a curve begins before the lane's end.
    assert cut.cut_turns > 0 and cut.pivots < pivoting.pivots / 2
    assert f'({cut.cut_turns} of them cut short of a corner), {cut.pivots} pivots where no ' \
        'curve fits' in result.stdout
    assert 'it cannot pivot (--no-pivot)' in result.stdout
    # Where no curve fits it still pivots, and says that this boat cannot sail those corners.
    count, (x, y) = cut.unsailable_pivots
    assert count == cut.pivots > 0 and document['sailing']['unsailable_pivots'] == count
    first = np.flatnonzero(np.all(cut.poses[1:, :2] == cut.poses[:-1, :2], axis=1)
                           & (cut.poses[1:, 2] != cut.poses[:-1, 2]))[0]
    assert (x, y) == tuple(cut.poses[first, :2])
    assert (f'warning            {count} pivots where no curve fits, which a boat that cannot '
            f'pivot must turn some other way (reversing, say) or leave out; the first at '
            f'({x:.1f}, {y:.1f}) m') in result.stdout
    assert pivoting.unsailable_pivots == (0, None) and pivoting.pivots > 0
    refused = run('plan', demo, '--turn-radius', '0', '--no-pivot')
    assert refused.returncode == 2
    assert 'can_pivot) is false, but the turning radius (turn_radius_m) is 0' in refused.stderr
    assert 'Traceback' not in refused.stderr


def test_plan_steer_sails_the_path_with_the_kinematic_boat(tmp_path):
    result = run('plan', PAPER_LAKE_YAML.parent / 'demo_lake.yaml', '--tool-width', '6',
                 '--hull-width', '4', '--safety-margin', '2', '--turn-radius', '6', '--steer',
                 '--current', '0.3', '0', '--json', tmp_path / 'route.json')
    assert result.returncode == 0, result.stderr
    steering = json.loads((tmp_path / 'route.json').read_text())['steering']
    assert steering['finished'] and steering['current'] == [0.3, 0.0]
    # The hull keeps its 2 m from land along the real track.
    assert steering['lowest_clearance_m'] >= 2.0
    # The turns were planned for the current: 6 m x (1 + 0.3 / 1.5)^2.
    assert 'in a current of 0.3 m/s the path turns no tighter than 8.64 m' in result.stdout
    assert steering['max_cross_track_m'] <= 3.0
    assert 'steered boat       current (0.3, 0) m/s; reached the end' in result.stdout
    assert f'max {steering["max_cross_track_m"]:.3f} m' in result.stdout


def test_plan_steer_with_no_margin_holds_its_path_in_a_current_and_stops_in_a_strong_one():
    # The default boat's path runs exactly half the hull from land.  In still water, where
    # pursuit would cut inside it, the boat sails the path itself or turns on the spot to it.
    result = run('plan', PAPER_LAKE_YAML, '--steer')
    assert result.returncode == 0, result.stderr
    assert 'steered boat       current (0, 0) m/s; reached the end\n' in result.stdout
    assert re.search(r'^recovery turns     [1-9]\d*: turned on the spot off the path\'s pivots, '
                     'where no step toward or along the path kept its hull off land$',
                     result.stdout, re.MULTILINE), result.stdout
    assert re.search(r'^track clearance    0\.500 m from land at the least$', result.stdout,
                     re.MULTILINE), result.stdout
    # A current sets it off the path toward land.  It crabs back to the path, or turns on
    # the spot to do so, and never comes nearer land than half its hull.
    result = run('plan', PAPER_LAKE_YAML, '--steer', '--current', '0', '0.3')
    assert result.returncode == 0, result.stderr
    assert 'steered boat       current (0, 0.3) m/s; reached the end\n' in result.stdout
    assert re.search(r'^track clearance    0\.500 m from land at the least$', result.stdout,
                     re.MULTILINE), result.stdout
    # So it does in a current of two thirds of its speed: its pivots end on the heading that
    # holds the next piece's line.
    result = run('plan', PAPER_LAKE_YAML, '--steer', '--current', '0', '1')
    assert result.returncode == 0, result.stderr
    assert 'steered boat       current (0, 1) m/s; reached the end\n' in result.stdout
    assert re.search(r'^track clearance    0\.500 m from land at the least$', result.stdout,
                     re.MULTILINE), result.stdout
    # A current of 1.41 m/s, nearly its 1.5 m/s, sets it on land at a lane's end: it stops
    # short, and says what would help.
    result = run('plan', PAPER_LAKE_YAML, '--steer', '--current', '-1', '-1')
    assert result.returncode == 0, result.stderr
    line = next(line for line in result.stdout.splitlines() if line.startswith('steered boat'))
    assert re.fullmatch(r'steered boat       current \(-1, -1\) m/s; stopped: the next step would '
                        r'bring its hull within 0.5 m of land at \([0-9.]+, [0-9.]+\); with no '
                        r'safety margin the path runs exactly half the hull from land, so any '
                        r'tracking error there is contact: give the boat a margin '
                        r'\(--safety-margin\)', line), line


def test_malformed_yaml_and_unreadable_image(tmp_path):
    (tmp_path / 'bad.yaml').write_text('image: [oops')
    result = run('plan', tmp_path / 'bad.yaml')
    assert result.returncode == 2
    assert 'malformed YAML' in result.stderr and len(result.stderr.strip().splitlines()) == 1
    (tmp_path / 'img.pgm').write_bytes(b'P5\n8 5\n255\n')
    (tmp_path / 'img.yaml').write_text(
        'image: img.pgm\nresolution: 1\norigin: [0, 0, 0]\nnegate: 0\n'
        'occupied_thresh: 0.65\nfree_thresh: 0.196\n')
    result = run('plan', tmp_path / 'img.yaml')
    assert result.returncode == 2
    assert 'img.pgm: cannot read map image' in result.stderr
    assert 'Traceback' not in result.stderr


def test_unwritable_output_is_reported(tmp_path):
    result = run('plan', PAPER_LAKE_YAML, '--json', tmp_path / 'missing' / 'r.json')
    assert result.returncode == 2
    assert 'does not exist' in result.stderr


UNWRITABLE_OUTPUTS = [
    # matplotlib added .png to a name without a suffix and wrote other formats by theirs.
    ('--png', 'picture', 'picture: --png writes a PNG picture; give a name ending in .png'),
    ('--png', 'picture.svg',
     'picture.svg: --png writes a PNG picture; give a name ending in .png'),
    ('--png', 'folder.png', 'folder.png: is a folder, not a file to write'),
    ('--png', 'missing/p.png', 'missing/p.png: folder missing does not exist'),
    ('--json', 'folder.png', 'folder.png: is a folder, not a file to write'),
    ('--json', 'missing/r.json', 'missing/r.json: folder missing does not exist'),
]


@pytest.mark.parametrize('command, option, name, message', [
    (command, *output) for command in (
        ['plan', PAPER_LAKE_YAML], ['sail', PAPER_LAKE_YAML, '--truth', PAPER_LAKE_YAML],
        ['replay', 'no-recording'])
    for output in UNWRITABLE_OUTPUTS if command[0] != 'replay' or output[0] == '--png'])
def test_an_output_that_cannot_be_written_as_named_is_refused_before_any_work(
        tmp_path, monkeypatch, capsys, command, option, name, message):
    # In this process: the console script's own exit and one line are test_bad_input's.
    from lake_coverage.cli import main
    (tmp_path / 'folder.png').mkdir()
    monkeypatch.chdir(tmp_path)
    assert main([*map(str, command), option, name]) == 2
    # Refused before the map is planned (or the recording read): nothing is printed.
    printed = capsys.readouterr()
    assert (printed.out, printed.err) == ('', f'lake-coverage: error: {message}\n')
    assert sorted(path.name for path in tmp_path.iterdir()) == ['folder.png']


def test_bench_refuses_a_markdown_file_it_cannot_write_before_it_runs(tmp_path):
    result = run('bench', '--quick', '--markdown', tmp_path / 'missing' / 'bench.md')
    assert (result.returncode, result.stdout) == (2, '')
    assert result.stderr == (f'lake-coverage: error: {tmp_path / "missing" / "bench.md"}: '
                             f'folder {tmp_path / "missing"} does not exist\n')


def test_obstacles_writes_a_map_named_as_nav2_names_one_or_refuses_it(tmp_path):
    # -o x.pgm wrote the image to x.pgm, and then the YAML over it.
    for name in ('truth.pgm', 'truth'):
        result = run('obstacles', PAPER_LAKE_YAML, '-o', tmp_path / name, '--count', '1',
                     '--size', '1')
        assert (result.returncode, result.stdout) == (2, '')
        assert result.stderr == (f'lake-coverage: error: {tmp_path / name}: the map to write '
                                 'must end in .yaml\n')
    assert list(tmp_path.iterdir()) == []
    result = run('obstacles', PAPER_LAKE_YAML, '-o', tmp_path / 'truth.yaml', '--count', '1',
                 '--size', '1')
    assert result.returncode == 0, result.stderr
    assert load_map(tmp_path / 'truth.yaml').water.shape == load_map(PAPER_LAKE_YAML).water.shape

"""
Nodes under faults, as real processes.

Huge and bursting maps, bad paths, restarts, and bad parameter values.  Each case checks the
process (alive), the log (one clear line) and the topic (the last good state kept).
"""

import math
import re
import signal
import time

from conftest import PAPER_LAKE_YAML, record_reliability
from lake_coverage.geometry import points_to_cells
from lake_coverage.maps import LakeMap, load_map, OCCUPIED, save_map
from lake_coverage.messages import lake_map_to_occupancy_grid, path_to_points, route_to_path
from lake_coverage.nodes import common
from lake_coverage.nodes.common import decimal_point_hint, LATCHED_QOS, nan_for_auto_hint
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.route import cells_between_waypoints
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.synthetic import walled_lake
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.parameter import Parameter
from std_msgs.msg import Float32

pytestmark = pytest.mark.ros


def grid_message(graph, lake_map, frame_id='map'):
    return lake_map_to_occupancy_grid(lake_map, frame_id, graph.node.get_clock().now().to_msg())


def received_path(graph, condition=lambda message: True):
    return path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS, condition))


def received_route(graph, lake_map):
    """Return every cell of the latched path, its poses joined by straight 8-connected lines."""
    return cells_between_waypoints(points_to_cells(received_path(graph), lake_map))


def sailed_points(lake_map):
    """Return x, y (map metres) of the path the planner publishes by default: the sailed one."""
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, lambda grid_map: None)
    return plan.sailed.poses[:, :2]


def test_newest_map_wins_over_a_huge_plan_and_parameters_stay_answered(graph, paper_lake):
    # zigzag_turn plans an open 4000 x 4000 map for minutes: long enough to interrupt.
    planner = graph.start('planner', '-p', 'planner:=zigzag_turn')
    publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    huge = LakeMap(np.zeros((4000, 4000), dtype=np.int8), 1.0)
    publisher.publish(grid_message(graph, huge))
    planner.wait_for_log(r'planning zigzag_turn on a 4000 x 4000 map', timeout=120)
    began = time.monotonic()
    results = graph.set_parameters('planner', [Parameter('connectivity',
                                                         Parameter.Type.INTEGER, 4)])
    answered = time.monotonic() - began
    assert results[0].successful and answered < 10.0, answered
    publisher.publish(grid_message(graph, paper_lake))
    planner.wait_for_log(r'abandoned a plan: a newer map or parameter arrived', timeout=60)
    planner.wait_for_log(r'planned zigzag_turn \(4-connected\)', timeout=60)
    expected = plan_coverage(paper_lake, 'zigzag_turn', None, 4)
    assert np.array_equal(received_route(graph, paper_lake), expected.cells)
    assert planner.alive()
    record_reliability('planner: 4000 x 4000 map while planning, then a new map', 1,
                       'newest map planned, parameters answered while planning')


def test_a_burst_of_50_maps_ends_with_the_path_of_the_last(graph):
    planner = graph.start('planner', '-p', 'planner:=zigzag', '-p', 'path_mode:=cells')
    publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    graph.spin_until(lambda: publisher.get_subscription_count() > 0, 30)
    maps = [LakeMap(np.zeros((3 + index % 5, 4 + index // 5), dtype=np.int8), 1.0)
            for index in range(50)]
    for lake_map in maps:
        publisher.publish(grid_message(graph, lake_map))
        time.sleep(0.02)
    last = maps[-1]
    expected = plan_coverage(last, 'zigzag')
    path = received_path(graph, lambda message: len(message.poses) == len(expected.cells))
    assert np.allclose(path, (expected.cells + 0.5))
    planner.wait_for_log(r'planned zigzag')
    assert planner.alive()
    plans = planner.log().count('planned zigzag')
    assert 1 <= plans <= 50
    record_reliability('planner: burst of 50 maps in one second', 50,
                       'the last map planned, node alive')


def publish_paper_path(graph, paper_lake, frame_id='map'):
    publisher = graph.node.create_publisher(Path, '/coverage_path', LATCHED_QOS)
    route = plan_coverage(paper_lake, 'zigzag_turn')
    message = route_to_path(route.cells, paper_lake, frame_id,
                            graph.node.get_clock().now().to_msg())
    publisher.publish(message)
    return publisher, message


def test_boat_refuses_nan_and_far_away_poses_and_keeps_up_with_new_paths(graph, paper_lake):
    boat = graph.start('boat', '-p', 'speed_mps:=0.5')
    map_publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    map_publisher.publish(grid_message(graph, paper_lake))
    publisher, good = publish_paper_path(graph, paper_lake)
    boat.wait_for_log(r'sailing a new path of 40 poses')
    for change, reason in [(lambda pose: setattr(pose.pose.position, 'x', math.nan),
                            r'poses that are not finite'),
                           (lambda pose: setattr(pose.pose.position, 'y', 1e6),
                            r'is outside the map')]:
        bad = route_to_path(np.array([[0, 4], [1, 4], [2, 4]]), paper_lake, 'map',
                            graph.node.get_clock().now().to_msg())
        change(bad.poses[1])
        publisher.publish(bad)
        boat.wait_for_log(r'\[ERROR\].*ignored path: .*' + reason)
        record_reliability('boat: path with NaN or far-away poses', 1,
                           'refused with the reason, current path kept')
    assert boat.alive()
    cells = plan_coverage(paper_lake, 'zigzag_turn').cells
    for index in range(30):
        # A new, different path every 100 ms: each starts one cell further along.
        publisher.publish(route_to_path(cells[index % 10:], paper_lake, 'map',
                                        graph.node.get_clock().now().to_msg()))
        graph.spin_until(lambda: False, 0.1)
    boat.wait_for_log(r'sailing a new path', count=10)
    assert boat.alive()
    graph.receive(Float32, '/coverage/progress', 10)
    record_reliability('boat: a new path every 100 ms for 3 s', 30, 'each taken, node alive')


def test_restarted_planner_and_map_server_leave_the_boat_sailing(graph, paper_lake):
    map_server = graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'speed_mps:=0.5')
    boat.wait_for_log(r'sailing a new path of \d+ poses', timeout=60)
    before = graph.receive(Float32, '/coverage/progress', 10, lambda m: m.data > 0.05).data

    assert planner.stop(signal.SIGKILL) == -signal.SIGKILL
    planner = graph.start('planner')
    planner.wait_for_log(rf'planned {DEFAULT_PLANNER}')
    boat.wait_for_log(r'got the path being sailed again; sailing on')
    after = graph.receive(Float32, '/coverage/progress', 10).data
    assert after >= before
    assert boat.log().count('sailing a new path') == 1
    # A late subscriber gets the latched map and path again.
    assert len(graph.receive(OccupancyGrid, '/map', LATCHED_QOS).data) == 40
    assert np.allclose(received_path(graph), sailed_points(paper_lake))
    record_reliability('restart: planner killed (SIGKILL) while the boat sails', 1,
                       'boat keeps path and visit counts, latched map and path served again')

    assert map_server.stop(signal.SIGINT) == 0
    map_server = graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    planner.wait_for_log(rf'planned {DEFAULT_PLANNER}', count=2)
    time.sleep(2.0)
    assert planner.log().count(f'planned {DEFAULT_PLANNER}') == 2
    assert boat.log().count('sailing a new path') == 1 and boat.alive()
    record_reliability('restart: map_server restarted', 1, 'planner replans once, boat sails on')


def test_a_new_lake_at_run_time_is_planned_and_sailed_afresh_with_no_error(graph, tmp_path):
    # The paper lake with a rock at its far corner: the same grid size, and the old path's
    # first pose still on water.
    edited = load_map(PAPER_LAKE_YAML)
    edited.occupancy[0, 7] = OCCUPIED
    edited_yaml = tmp_path / 'edited.yaml'
    save_map(edited, edited_yaml)
    map_server = graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'time_scale:=50.0')
    boat.wait_for_log(r'path done', timeout=120)
    results = graph.set_parameters('map_server', [Parameter('yaml_filename',
                                                            value=str(edited_yaml))])
    assert results[0].successful
    map_server.wait_for_log(r'serving .*edited.yaml: 8 x 5 cells at 1 m, 32 water cells')
    boat.wait_for_log(r'path done: coverage 100\.0% of 32 reachable', timeout=60)
    graph.spin_until(lambda: False, 2.0)
    log = boat.log()
    # The old plan's path is not sailed on the new grid: only the one planned on it is.
    old, new = (len(sailed_points(lake_map)) for lake_map in (load_map(PAPER_LAKE_YAML), edited))
    assert old != new
    before, after = log.split('visit counts start afresh')
    assert re.findall(r'sailing a new path of (\d+) poses', before) == [str(old)], log
    assert set(re.findall(r'sailing a new path of (\d+) poses', after)) == {str(new)}, log
    if 'the last path is older than the new /coverage_grid: waiting for the path planned on ' \
            'it' in after:
        # The grid came before its path, as the planner sends them (topics are not ordered
        # across each other, so the path may come first): the boat starts on the new path's
        # first pose, and says how far that was from where it was.
        assert after.count('sailing a new path') == 1, log
        assert re.search(r'\[WARN\].*put the boat on the first pose of the new path, 0\.50 m '
                         r'from where it was: the first path on a new grid starts afresh on '
                         r'its first pose, as its visit counts do', after), log
        assert 'put on the first pose of 1 new path, 0.5 m in all, not sailed' in after, log
    for node in (map_server, planner, boat):
        assert '[ERROR]' not in node.log(), node.log()
        assert node.alive()
    record_reliability('map_server: a new lake set at run time', 1,
                       "planned and sailed afresh, the old plan's path not sailed, no error")


def test_a_path_of_the_last_map_that_does_not_fit_a_new_one_is_dropped_and_said(graph,
                                                                                paper_lake):
    # No planner: the boat counts on /map, and sails the path it was given again on a new one.
    boat = graph.start('boat', '-p', 'steer:=false')
    maps = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    paths = graph.node.create_publisher(Path, '/coverage_path', LATCHED_QOS)
    maps.publish(grid_message(graph, paper_lake))
    boat.wait_for_log(r'counting visits on /map: 8 x 5 cells')
    paths.publish(route_to_path(plan_coverage(paper_lake).cells, paper_lake, 'map',
                                graph.node.get_clock().now().to_msg(), 'waypoints'))
    boat.wait_for_log(r'sailing a new path')
    # A lake of 6 x 4 m inside a wall: the path's first pose, (0.5, 4.5) m, is on the wall.
    maps.publish(grid_message(graph, walled_lake(6, 4)))
    boat.wait_for_log(r'\[WARN\].*the last path does not fit the new grid: the path starts '
                      r'on cell \(0, 4\), which is not water; waiting for a path on it')
    assert '[ERROR]' not in boat.log() and boat.alive()


def test_a_boat_says_how_far_it_got_on_the_way_and_when_stopped_short(graph):
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    graph.start('planner')
    # 0.05 m/s at 20 times real time: the paper lake's path of about 36 m takes some 36 s.
    boat = graph.start('boat', '-p', 'speed_mps:=0.05', '-p', 'time_scale:=20.0')
    boat.wait_for_log(r'sailing a new path of \d+ poses', timeout=60)
    # Each time its coverage passes another tenth of the water, it logs its figures.
    boat.wait_for_log(r'under way: coverage (1\d|20)\.\d% of 33 reachable water cells of 1 m '
                      r'\(from the tool footprint\), repetition rate \d+\.\d%, sailed \d+\.\d m '
                      r'in \d+\.\d s of boat time, cross-track error max', timeout=60)
    last = graph.receive(Float32, '/coverage/progress', 10).data
    assert last < 0.5 and boat.stop(signal.SIGINT) == 0
    stopped = re.search(r'stopped before the end of its path: coverage (\d+\.\d)% of 33 '
                        r'reachable water cells of 1 m \(from the tool footprint\), repetition '
                        r'rate \d+\.\d%, sailed \d+\.\d m in \d+\.\d s of boat time', boat.log())
    assert stopped, boat.log()
    assert float(stopped.group(1)) >= round(100 * last, 1)
    assert 'path done' not in boat.log() and 'Traceback' not in boat.log()


BAD_PARAMETERS = [
    ('map_server', 'max_map_cells', Parameter.Type.INTEGER, 0, 25000000),
    ('map_server', 'frame_id', Parameter.Type.INTEGER, 5, 'map'),
    ('map_server', 'topic_name', Parameter.Type.STRING, 'elsewhere', 'map'),
    ('planner', 'connectivity', Parameter.Type.INTEGER, 6, 0),
    ('planner', 'connectivity', Parameter.Type.STRING, 'eight', 0),
    ('planner', 'planner', Parameter.Type.STRING, 'no_such_planner', DEFAULT_PLANNER),
    ('planner', 'start_x', Parameter.Type.STRING, 'left', None),
    ('planner', 'start_y', Parameter.Type.DOUBLE, math.inf, None),
    ('planner', 'path_mode', Parameter.Type.STRING, 'every_other_cell', 'sailed'),
    ('boat', 'speed_mps', Parameter.Type.DOUBLE, -1.0, 1.5),
    ('boat', 'rate_hz', Parameter.Type.STRING, 'fast', 10.0),
    ('boat', 'time_scale', Parameter.Type.DOUBLE, 0.0, 1.0),
]


def test_a_bad_parameter_given_at_start_is_one_error_and_exit_1(graph):
    # Those rclpy refuses (out of range, of the wrong type) once ended in a traceback of its
    # InvalidParameterValueException or InvalidParameterTypeException, raised where the node
    # declares the parameter; the nodes' own checks started and refused only later changes;
    # the last ended in rcl's RCLError.
    cases = (('planner', 'tool_width_m:=1e9',
              'cannot start: Invalid parameter value (1000000000.0) for parameter. Reason: '
              'Parameter tool_width_m out of range Min: 0.0, Max: 1000000.0, value: '
              '1000000000.0: tool_width_m'),
             ('boat', 'time_scale:=fast',
              "cannot start: Trying to set parameter 'time_scale' to 'fast' of type 'STRING', "
              "expecting type 'DOUBLE': time_scale"),
             # A whole number for a double, as ROS users often write one.
             ('boat', 'speed_mps:=2',
              "cannot start: Trying to set parameter 'speed_mps' to '2' of type 'INTEGER', "
              "expecting type 'DOUBLE': speed_mps; a double is written with a decimal point: "
              '-p speed_mps:=2.0'),
             # auto, as the CLI's --lane-angle takes it: a node's automatic value is NaN.
             ('planner', 'lane_angle_deg:=auto',
              "cannot start: Trying to set parameter 'lane_angle_deg' to 'auto' of type "
              "'STRING', expecting type 'DOUBLE': lane_angle_deg; a double parameter's "
              'automatic value is nan: -p lane_angle_deg:=nan'),
             ('map_server', 'max_map_cells:=0',
              'cannot start: Invalid parameter value (0) for parameter. Reason: Parameter '
              'max_map_cells out of range. Min: 1, Max: 1099511627776, value: 0: max_map_cells'),
             # The nodes' own checks, which rclpy applies only to later changes.
             ('planner', 'planner:=nosuch',
              "cannot start: unknown planner 'nosuch'; known planners: cell_boustrophedon, "
              'zigzag, zigzag_turn'),
             ('boat', 'turn_radius_m:=-1.0',
              'cannot start: turn_radius_m must be 0 or more metres, or NaN (half the tool '
              'width), got -1.0'),
             ('map_server', "frame_id:=''", 'cannot start: frame_id must not be empty'),
             # A rule rcl cannot parse.
             ('map_server', 'frame_id:=',
              "cannot start: failed to initialize rcl: Couldn't parse parameter override rule: "
              "'-p frame_id:='"))
    started = [(graph.start(node, '-p', override), line) for node, override, line in cases]
    for process, line in started:
        # A bound, not a timing: a dozen starts at once share the machine with other tests.
        assert process.process.wait(90) == 1
        assert '[ERROR]' in process.log() and line in process.log(), process.log()
        assert 'Traceback' not in process.log()
        record_reliability('parameters at start: out of range, wrong type, refused, unparsed',
                           1, 'one error naming the parameter and why, exit code 1')


def test_a_boat_that_can_neither_pivot_nor_turn_is_refused_at_start_and_when_set(graph):
    # It once logged an error on its first grid and slid along the path instead: another
    # boat than the one asked for.
    refused = ('pivoting (can_pivot) is false, but the turning radius (turn_radius_m) is 0: a '
               'boat with no turning radius turns only on the spot')
    at_start = graph.start('boat', '-p', 'can_pivot:=false', '-p', 'turn_radius_m:=0.0')
    assert at_start.process.wait(30) == 1
    assert f'cannot start: {refused}' in at_start.log() and 'Traceback' not in at_start.log()
    boat = graph.start('boat', '-p', 'can_pivot:=false')
    boat.wait_for_log(r'waiting for /map and /coverage_path')
    results = graph.set_parameters('boat', [Parameter('turn_radius_m', value=0.0)])
    assert not results[0].successful and refused in results[0].reason, results
    assert math.isnan(graph.get_parameters('boat', ['turn_radius_m'])[0])
    # The sliding boat has no turning radius to keep.
    sliding = graph.start('boat', '-p', 'steer:=false', '-p', 'can_pivot:=false',
                          '-p', 'turn_radius_m:=0.0')
    sliding.wait_for_log(r'waiting for /map and /coverage_path')
    assert boat.alive() and sliding.alive()
    record_reliability('boat: a kinematic boat that can neither pivot nor turn', 2,
                       'refused at start (exit 1) and when set (old value kept)')


@pytest.mark.parametrize('value, expected, hint', [
    (60, Parameter.Type.DOUBLE, '; a double is written with a decimal point: -p x:=60.0'),
    ([1, -2], Parameter.Type.DOUBLE_ARRAY,
     '; a double is written with a decimal point: -p x:=[1.0, -2.0]'),
    ('fast', Parameter.Type.DOUBLE, ''),
    (3, Parameter.Type.STRING, ''),
])
def test_a_whole_number_for_a_double_is_told_how_to_write_it(value, expected, hint):
    error = InvalidParameterTypeException(Parameter('x', value=value), expected)
    assert decimal_point_hint(str(error)) == hint


@pytest.mark.parametrize('value, hint', [
    ('auto', "; a double parameter's automatic value is nan: -p x:=nan"),
    ('AUTO', "; a double parameter's automatic value is nan: -p x:=nan"),
    ('fast', ''),
    (60, ''),
])
def test_auto_for_a_double_is_told_to_write_nan(value, hint):
    error = InvalidParameterTypeException(Parameter('x', value=value), Parameter.Type.DOUBLE)
    assert nan_for_auto_hint(str(error)) == hint


class SpinsThenFails:
    """An executor whose second spin fails as rclpy's C++ does when a signal cuts into it."""

    def __init__(self, signal_first):
        self.signal_first, self.spins = signal_first, 0

    def spin_once(self, timeout_sec):
        self.spins += 1
        if self.spins == 2:
            if self.signal_first:
                # The handler's KeyboardInterrupt, raised inside pybind11's conversion.
                with pytest.raises(KeyboardInterrupt):
                    common._interrupt(signal.SIGINT, None)
            raise RuntimeError("Unable to convert call argument '0' to Python object")


def test_a_signal_that_cuts_into_a_spin_stops_the_node_as_ctrl_c_does(monkeypatch):
    monkeypatch.setattr(common._Interrupts, 'received', False)
    # No signal: the error is the node's, and it is raised as it is.
    executor = SpinsThenFails(signal_first=False)
    with pytest.raises(RuntimeError, match='Unable to convert'):
        common.spin_until_stopped(executor, ok=lambda: True)
    assert executor.spins == 2
    # After a signal, the error the interrupt became is the interrupt (run_node exits 0).
    executor = SpinsThenFails(signal_first=True)
    with pytest.raises(KeyboardInterrupt):
        common.spin_until_stopped(executor, ok=lambda: True)
    assert executor.spins == 2 and common._Interrupts.received
    # A context shut down ends the spinning without a spin.
    executor = SpinsThenFails(signal_first=False)
    common.spin_until_stopped(executor, ok=lambda: False)
    assert executor.spins == 0


def test_bad_parameter_values_are_rejected_and_the_old_value_stays(graph, paper_lake):
    processes = {'map_server': graph.start('map_server', '-p',
                                           f'yaml_filename:={PAPER_LAKE_YAML}'),
                 'planner': graph.start('planner'), 'boat': graph.start('boat')}
    for node_name, name, kind, value, old in BAD_PARAMETERS:
        results = graph.set_parameters(node_name, [Parameter(name, kind, value)])
        assert not results[0].successful and results[0].reason, (node_name, name, value)
        kept, = graph.get_parameters(node_name, [name])
        if old is None:
            assert math.isnan(kept)
        else:
            assert kept == old
        processes[node_name].wait_for_log(rf'\[ERROR\].*rejected parameter change \({name}\)')
        assert processes[node_name].alive()
        record_reliability('parameters: out of range, wrong type, read-only, unknown planner',
                           1, 'rejected with the reason, logged, old value kept')
    assert np.allclose(received_path(graph), sailed_points(paper_lake))

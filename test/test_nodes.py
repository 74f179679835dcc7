"""The three nodes as separate ``ros2 run`` processes, read from an independent subscriber."""

import math
import re
import signal
import subprocess
import time

from builtin_interfaces.msg import Time
from conftest import PAPER_LAKE_YAML, record_reliability, REPOSITORY
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.geometry import cell_centres, points_to_cells
from lake_coverage.maps import LakeMap, load_map
from lake_coverage.messages import (
    lake_map_to_occupancy_grid, occupancy_grid_to_lake_map, path_to_points, path_to_poses,
    route_to_path)
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.planners import DEFAULT_PLANNER
from lake_coverage.planning import plan_coverage
from lake_coverage.route import waypoints_of
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import LandClearance, sail_route
from lake_coverage.steering import legs_nearer_land, steer
from nav_msgs.msg import OccupancyGrid, Odometry, Path
import numpy as np
import pytest
from rclpy.parameter import Parameter
from ros_harness import claim_domain_id, ROS2
from std_msgs.msg import Float32
import yaml

pytestmark = pytest.mark.ros

DEMO_LAKE_YAML = REPOSITORY / 'config' / 'maps' / 'demo_lake.yaml'


def assert_plan_refused_and_path_kept(graph, planner, parameter, error_pattern, kept_points):
    """Set a parameter the planner takes but cannot plan with: one error, the path stays."""
    results = graph.set_parameters('planner', [parameter])
    assert results[0].successful
    planner.wait_for_log(r'\[ERROR\].*' + error_pattern)
    assert planner.alive()
    assert np.array_equal(path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS)),
                          kept_points)


def test_three_nodes_cover_the_lake_and_stop_cleanly(graph):
    map_server = graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    planner = graph.start('planner')
    # The sliding boat (steer false), whose counts are the sailing stage's; the default
    # kinematic boat is the one below that sails the paper lake.
    boat = graph.start('boat', '-p', 'steer:=false', '-p', 'time_scale:=20000.0',
                       '-p', 'speed_mps:=5.0')
    planner.wait_for_log(rf'planned {DEFAULT_PLANNER}', timeout=120)

    # An independent subscriber that joins late still gets the map and the path.
    grid = graph.receive(OccupancyGrid, '/map', LATCHED_QOS)
    lake_map = occupancy_grid_to_lake_map(grid)
    assert np.array_equal(lake_map.occupancy, load_map(DEMO_LAKE_YAML).occupancy)
    path = graph.receive(Path, '/coverage_path', LATCHED_QOS)
    assert path.header.frame_id == 'map'
    # The planner's default lane angle is auto: the route plan_and_sail keeps (along x here,
    # with lanes priced at the boat's come-about: 6 s over a 2 m cell's 1.33 s, less one).
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, lambda grid_map: None)
    assert (plan.angle_deg, plan.along_lanes) == (0.0, False)
    assert plan.lane_worth == pytest.approx(3.5, abs=1e-12)
    # At its own price the planner swept across the estimate's lanes, so they were compared,
    # and so were the two prices.
    planner.wait_for_log(re.escape(
        "compared the planner's own route with one along the estimate's lanes and the boat's "
        "time per lane with the planner's lane price (0 deg ") + '.*' + re.escape(
        '; kept 0 deg; comparing took'), timeout=10)
    # The default path_mode publishes the sailed path, with its headings: it keeps the
    # clearance along the whole polyline, which the route's waypoints do not.
    sailed = plan.sailed
    assert np.allclose(path_to_points(path), sailed.poses[:, :2])
    yaws = [2.0 * math.atan2(pose.pose.orientation.z, pose.pose.orientation.w)
            for pose in path.poses]
    assert np.allclose(np.cos(yaws), np.cos(sailed.poses[:, 2]), atol=1e-6)
    assert np.allclose(np.sin(yaws), np.sin(sailed.poses[:, 2]), atol=1e-6)
    assert sailed.too_close_m == 0.0

    graph.receive(Float32, '/coverage/progress', 10, lambda m: m.data == 1.0, timeout=120)
    # The boat counts the polyline's cells as the sailing stage does (2.3 % here, where the
    # route's cells alone revisit 1.5 %: the detours round land corners).
    rate = graph.receive(Float32, '/coverage/repetition_rate', 10)
    assert rate.data == pytest.approx(sailed.boat_repetition_rate, abs=1e-6)
    assert sailed.boat_repetition_rate > plan.route.metrics.repetition_rate
    boat.wait_for_log(r'path done: coverage 100\.0%')

    # SIGUSR1 prints where each thread is, for a node that hangs, and the node goes on.
    boat.process.send_signal(signal.SIGUSR1)
    boat.wait_for_log(r'Current thread 0x[0-9a-f]+ \(most recent call first\):\n'
                      r'(?:  File .*\n)*  File ".*common\.py", line \d+ in run_node')
    graph.receive(Float32, '/coverage/progress', 10, lambda m: m.data == 1.0)
    assert boat.alive()

    assert map_server.stop(signal.SIGINT) == 0
    assert planner.stop(signal.SIGTERM) == 0
    assert boat.stop(signal.SIGINT) == 0
    for process in (map_server, planner, boat):
        assert 'Traceback' not in process.log()
    record_reliability('SIGINT and SIGTERM to running nodes', 3, 'exit code 0, no traceback')


def test_a_boat_with_a_size_is_planned_and_sailed_on_the_tool_width_grid(graph):
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    # The route's waypoints, sailed by the sliding boat: its counts are then the route's own.
    planner = graph.start('planner', '-p', 'tool_width_m:=6.0', '-p', 'hull_width_m:=3.0',
                          '-p', 'safety_margin_m:=1.5', '-p', 'path_mode:=waypoints')
    boat = graph.start('boat', '-p', 'steer:=false', '-p', 'time_scale:=20000.0',
                       '-p', 'speed_mps:=5.0')
    planner.wait_for_log(r'planned .* of a 107 x 74 coverage grid of 6 m cells \(tool 6 m, '
                         r'hull 3 m, margin 1\.5 m\).* unsweepable water \d', timeout=120)
    lake_map = load_map(DEMO_LAKE_YAML)
    # The route auto keeps: along x, with lanes at the boat's price (a half circle of its 3 m
    # radius, 2 pi s, over a 6 m cell's 4 s, less one).
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, lambda grid_map: None,
                         boat=BoatGeometry(6.0, 3.0, 1.5), measure=False)
    assert (plan.angle_deg, plan.lane_worth) == (0.0, pytest.approx(math.pi / 2 - 1, abs=1e-12))
    expected = plan.route
    coverage_map = occupancy_grid_to_lake_map(
        graph.receive(OccupancyGrid, '/coverage_grid', LATCHED_QOS))
    assert coverage_map.resolution == 6.0 and coverage_map.origin == lake_map.origin
    assert np.array_equal(coverage_map.water, expected.grid.navigable)
    points = path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS))
    assert np.allclose(points, cell_centres(waypoints_of(expected.cells), coverage_map))
    # Every pose keeps the clearance: it lies in a safe cell of the map.
    map_cells = points_to_cells(points, lake_map)
    assert expected.grid.safe[map_cells[:, 1], map_cells[:, 0]].all()
    boat.wait_for_log(r'counting visits on /coverage_grid: 107 x 74 cells of 6 m')
    boat.wait_for_log(re.escape(
        f'path done: coverage 100.0% of {expected.metrics.reachable_water_cells} reachable '
        f'water cells of 6 m, repetition rate {expected.metrics.repetition_rate:.1%}'))

    # Back to the map's own resolution: replanned, and the boat counts on the new grid.
    results = graph.set_parameters('planner', [Parameter('tool_width_m', value=0.0)])
    assert results[0].successful
    planner.wait_for_log(r'planned .* of a 320 x 220 coverage grid of 2 m cells \(tool 2 m')
    boat.wait_for_log(r'counting visits on /coverage_grid: 320 x 220 cells of 2 m; visit '
                      r'counts start afresh')
    boat.wait_for_log(r'path done: coverage 100\.0%', count=2)
    last_good = path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS))
    results = graph.set_parameters('planner', [Parameter('hull_width_m', value=-1.0)])
    assert not results[0].successful
    assert_plan_refused_and_path_kept(
        graph, planner, Parameter('hull_width_m', value=1000.0),
        r'cannot plan: no water is sweepable: no 2 m tool cell fits on water that keeps '
        r'501\.5 m', last_good)
    record_reliability('planner: hull too wide for any water', 1,
                       'one error line, last good path kept')


def test_the_boats_hull_is_the_planners_by_default_the_maps_resolution(graph):
    # A tool of 6 m on 2 m map cells, both hulls left at 0: the planner's path keeps 1 m from
    # land.  The boat's hull was the coverage grid's cell, 6 m, whose 3 m the path does not
    # keep: it refused the path ("the boat put there would have its hull on land (1.00 m from
    # it, under half the hull, 3 m)") and sailed nothing.
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    planner = graph.start('planner', '-p', 'tool_width_m:=6.0')
    boat = graph.start('boat', '-p', 'time_scale:=20000.0')
    planner.wait_for_log(r'lowest clearance 1\.000 m of 1 m', timeout=120)
    done = boat.wait_for_log(r'path done: .*', timeout=120)
    assert 'stopped' not in done and 'nearer the land of /map' not in boat.log(), done
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0


def test_every_node_starts_with_the_packaged_parameter_file_whose_boat_both_nodes_take(
        graph, tmp_path):
    # The packaged file, its boat edited once under /** as a user would: the planner plans
    # for that hull and the boat keeps it off land.  The live view serves on any free port.
    document = yaml.safe_load((REPOSITORY / 'config' / 'params.yaml').read_text())
    document['/**']['ros__parameters'].update(hull_width_m=4.0, speed_mps=2.0)
    document['map_server']['ros__parameters']['yaml_filename'] = str(DEMO_LAKE_YAML)
    (tmp_path / 'params.yaml').write_text(yaml.safe_dump(document))
    given = ('--params-file', str(tmp_path / 'params.yaml'))
    graph.start('map_server', *given).wait_for_log(r'serving .*demo_lake\.yaml')
    view = graph.start('foxglove', *given, '-p', 'port:=0')
    planner = graph.start('planner', *given)
    boat = graph.start('boat', *given, '-p', 'time_scale:=20000.0')
    view.wait_for_log(r'serving Foxglove on ws://', timeout=60)
    # Speed 2 m/s: 127,804 m2 of sweepable water over a 2 m tool at 2 m/s.
    planner.wait_for_log(r'its floor of 31,951\.0 s; .* lowest clearance [\d.]+ m of 2 m, 0\.0 m '
                         'of path closer', timeout=120)
    boat.wait_for_log(r'sailing a new path of \d+ poses', timeout=60)
    shared = ['hull_width_m', 'speed_mps', 'yaw_rate_dps', 'can_pivot']
    assert graph.get_parameters('planner', shared) == [4.0, 2.0, 30.0, True]
    assert graph.get_parameters('boat', shared) == graph.get_parameters('planner', shared)
    assert 'nearer the land of /map' not in boat.log()
    for process in graph.processes:
        assert process.stop(signal.SIGINT) == 0


def test_the_planner_publishes_the_sailed_path_and_logs_its_time_and_clearance(graph):
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    # Lanes along x, as asked: the route is the planner's own (auto's ways are compared in
    # test_sailed_plan), and each plan below is one plan.
    planner = graph.start('planner', '-p', 'tool_width_m:=6.0', '-p', 'hull_width_m:=3.0',
                          '-p', 'safety_margin_m:=1.5', '-p', 'turn_radius_m:=3.0',
                          '-p', 'path_mode:=sailed', '-p', 'lane_angle_deg:=0.0')
    boat = graph.start('boat', '-p', 'time_scale:=20000.0', '-p', 'speed_mps:=5.0')
    lake_map = load_map(DEMO_LAKE_YAML)
    route = plan_coverage(lake_map, boat=BoatGeometry(6.0, 3.0, 1.5))
    sailed = sail_route(route, lake_map, BoatModel(turn_radius_m=3.0))
    planner.wait_for_log(re.escape(
        f'sailed path: estimated time {sailed.estimated_time_s:,.1f} s, '
        f'{sailed.time_over_floor:.3f} x its floor of {sailed.time_floor_s:,.1f} s') + '.*'
        + re.escape(f'{sailed.pivots} pivots, {sailed.quicker_pivots} of them where a Dubins '
                    f'turn fits but takes longer and {sailed.sweeping_pivots} where a fillet '
                    f'would leave the outer corner unswept); lowest clearance '
                    f'{sailed.lowest_clearance_m:.3f} m of 3 m, 0.0 m of path closer'),
        timeout=120)
    assert sailed.quicker_pivots > 0 and sailed.sweeping_pivots > 0
    path = graph.receive(Path, '/coverage_path', LATCHED_QOS)
    assert np.allclose(path_to_points(path), sailed.poses[:, :2])
    yaws = [2.0 * math.atan2(pose.pose.orientation.z, pose.pose.orientation.w)
            for pose in path.poses]
    assert np.allclose(np.cos(yaws), np.cos(sailed.poses[:, 2]))
    assert np.allclose(np.sin(yaws), np.sin(sailed.poses[:, 2]))
    boat.wait_for_log(r'path done: coverage \d', timeout=120)
    # With the shore pass the planner publishes that path, and says how many shores it sails.
    results = graph.set_parameters('planner', [Parameter('shore_pass', value=True)])
    assert results[0].successful
    with_pass = sail_route(route, lake_map, BoatModel(turn_radius_m=3.0), shore_pass=True)
    planner.wait_for_log(re.escape(
        f'sailed path: estimated time {with_pass.estimated_time_s:,.1f} s') + '.*'
        + re.escape(f'; {with_pass.shore_loops} shores sailed right round (shore_pass), '
                    f'pivoting on {with_pass.shore_corner_pivots} of their convex corners'),
        timeout=120)
    assert with_pass.shore_corner_pivots > 0
    graph.receive(Path, '/coverage_path', LATCHED_QOS, lambda message: len(
        message.poses) == len(with_pass.poses) and np.allclose(
        path_to_points(message), with_pass.poses[:, :2]))
    # A boat that cannot pivot: the lane ends cut short where it would, counted in the log.
    results = graph.set_parameters('planner', [Parameter('shore_pass', value=False),
                                               Parameter('can_pivot', value=False)])
    assert all(result.successful for result in results)
    cut = sail_route(route, lake_map, BoatModel(turn_radius_m=3.0, can_pivot=False))
    assert cut.cut_turns > 0
    planner.wait_for_log(re.escape(
        f'sailed path: estimated time {cut.estimated_time_s:,.1f} s') + '.*' + re.escape(
        f'{cut.dubins_turns} Dubins turns ({cut.cut_turns} cut short of a corner, can_pivot '
        f'false), {cut.pivots} pivots)'), timeout=120)
    # Where no curve fits it still pivots, and warns that this boat cannot sail those corners.
    count, first = cut.unsailable_pivots
    assert count > 0
    planner.wait_for_log(re.escape(
        f'the sailed path pivots at {count} corners where no curve fits, which a boat that '
        f'cannot pivot (can_pivot false) must turn some other way (reversing, say) or leave '
        f'out; the first at ({first[0]:.1f}, {first[1]:.1f}) m'), timeout=60)
    cut_path = graph.receive(Path, '/coverage_path', LATCHED_QOS, lambda message: len(
        message.poses) == len(cut.poses) and np.allclose(path_to_points(message),
                                                         cut.poses[:, :2]))
    # Radius 0 and no pivots is no boat: refused, and the last good path stays.
    assert_plan_refused_and_path_kept(
        graph, planner, Parameter('turn_radius_m', value=0.0),
        r'pivoting \(can_pivot\) is false, but the turning radius \(turn_radius_m\) is 0',
        path_to_points(cut_path))
    graph.set_parameters('planner', [Parameter('turn_radius_m', value=3.0)])
    for name, value in (('turn_radius_m', -1.0), ('yaw_rate_dps', 0.0), ('speed_mps', 0.0)):
        results = graph.set_parameters('planner', [Parameter(name, value=value)])
        assert not results[0].successful, name
    assert graph.get_parameters('planner', ['turn_radius_m']) == [3.0]
    record_reliability('planner: turning radius, yaw rate or speed out of range', 3,
                       'rejected with the reason, old value kept')


def test_a_kinematic_boat_set_faster_and_in_a_current_as_it_sails_sails_on_so(graph):
    # 0.05 m/s at 20 times real time: the paper lake's 36.5 m would take some 40 s of wall clock.
    boat = graph.start('boat', '-p', 'speed_mps:=0.05', '-p', 'time_scale:=20.0')
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    graph.start('planner')
    boat.wait_for_log(r'sailing a new path of \d+ poses', timeout=60)
    results = graph.set_parameters('boat', [Parameter('speed_mps', value=0.5),
                                            Parameter('current_y_mps', value=0.02)])
    assert all(result.successful for result in results)
    boat.wait_for_log(r'the kinematic boat sails on as set: 0\.5 m/s, turning radius 0\.5 m, '
                      r'yaw rate 30 deg/s, it can pivot, current \(0, 0\.02\) m/s')
    # Ten times as fast, it is done in a few seconds.
    boat.wait_for_log(r'path done: coverage 100\.0%', timeout=25)
    # Set wider than the path's turns, it says it would run wide of them.
    assert graph.set_parameters('boat', [Parameter('turn_radius_m', value=2.0)])[0].successful
    boat.wait_for_log(r'\[WARN\].*this path turns as tight as 0\.51 m, and this boat holds '
                      r'turns of 2\.\d\d m or wider')
    assert boat.alive() and '[ERROR]' not in boat.log()


def test_a_start_is_both_coordinates_or_neither():
    from lake_coverage.errors import PlanningInputError
    from lake_coverage.nodes.planner import check_start_pair
    assert check_start_pair(math.nan, math.nan) is False
    assert check_start_pair(3.0, -1.0) is True
    for pair in ((3.0, math.nan), (math.nan, 0.0)):
        with pytest.raises(PlanningInputError) as refused:
            check_start_pair(*pair)
        assert str(refused.value) == 'set both start_x and start_y, or neither (NaN)'


def test_the_boats_rates_set_at_run_time_are_its_timers_periods():
    # In this process, on a domain of its own: the timers' periods are read off the node.
    import rclpy
    from lake_coverage.nodes.boat import Boat
    domain_id, lock = claim_domain_id()
    rclpy.init(args=[], domain_id=domain_id)
    try:
        boat = Boat()
        assert (boat.timer.timer_period_ns, boat.observed_timer.timer_period_ns) == \
            (100_000_000, 500_000_000)
        results = boat.set_parameters([Parameter('rate_hz', value=20.0),
                                       Parameter('observed_map_rate_hz', value=10.0)])
        assert all(result.successful for result in results)
        # Until it was taken up, observed_map_rate_hz was answered as set and kept at 2 Hz.
        assert (boat.timer.timer_period_ns, boat.observed_timer.timer_period_ns) == \
            (50_000_000, 100_000_000)
        boat.destroy_node()
    finally:
        rclpy.try_shutdown()
        lock.close()


def test_a_paused_boat_holds_where_it_is_and_sails_on_when_resumed(graph):
    boat = graph.start('boat', '-p', 'time_scale:=10.0', '-p', 'paused:=true')
    boat.wait_for_log(r'paused: the boat will hold where it is, and no boat time will pass, '
                      r'until paused is false')
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    graph.start('planner')
    boat.wait_for_log(r'sailing a new path of \d+ poses; paused: it holds where it is until '
                      r'paused is false')
    poses, progress = [], []
    graph.node.create_subscription(PoseStamped, '/boat/pose', poses.append, 100)
    graph.node.create_subscription(Float32, '/coverage/progress',
                                   lambda message: progress.append(message.data), 100)
    # Paused before its path came, it holds at the path's start.
    assert graph.spin_until(lambda: len(poses) >= 5 and len(progress) >= 5, 30)
    assert set(progress) == {progress[0]}
    start = poses[0].pose.position
    assert all((pose.pose.position.x, pose.pose.position.y) == (start.x, start.y)
               for pose in poses)

    def ros2(*arguments):
        # As a user pauses it: with the ros2 command, from another process.
        return subprocess.run([ROS2, 'param', *arguments], capture_output=True, text=True,
                              timeout=60, env=graph.environment)

    assert ros2('set', '/boat', 'paused', 'false').returncode == 0
    boat.wait_for_log(re.escape(f'resumed: sailing on from ({start.x:.1f}, {start.y:.1f}) '
                                'after 0.0 s of boat time'))
    assert graph.spin_until(lambda: progress and progress[-1] > 0.1, 60), boat.log()[-2000:]
    result = ros2('set', '/boat', 'paused', 'true')
    assert (result.returncode, result.stdout) == (0, 'Set parameter successful\n'), result
    x, y, boat_s = (float(value) for value in boat.wait_for_log(
        r'paused: holding \(([0-9.]+), ([0-9.]+)\) after ([0-9.]+) s of boat time'))
    # What was on its way before the pause arrives first.
    graph.spin_until(lambda: False, 0.5)
    del poses[:], progress[:]
    graph.spin_until(lambda: False, 3.0)
    # Still publishing, and not moving: every pose heard in 3 s is where it holds.
    assert len(poses) >= 10 and len(set(progress)) == 1
    assert all(abs(pose.pose.position.x - x) < 0.051 and abs(pose.pose.position.y - y) < 0.051
               for pose in poses)
    assert ros2('get', '/boat', 'paused').stdout == 'Boolean value is: True\n'
    refused = ros2('set', '/boat', 'paused', 'maybe')
    assert refused.returncode == 1 and refused.stderr == (
        "Setting parameter failed: Wrong parameter type, expected 'Type.BOOL' got "
        "'Type.STRING'\n"), refused
    assert ros2('set', '/boat', 'paused', 'false').returncode == 0
    boat.wait_for_log(re.escape(f'resumed: sailing on from ({x:.1f}, {y:.1f}) after '
                                f'{boat_s:.1f} s of boat time'))
    done = boat.wait_for_log(r'path done: .*', timeout=120)
    assert 'coverage 100.0%' in done, done
    # The pause took no boat time: the default (kinematic) boat sails the path in the time
    # the core takes without one, step for step.
    sailed_s, wall_s = (float(value) for value in re.search(
        r'in ([0-9.]+) s of boat time.* \(([0-9.]+) s wall clock\)', done).groups())
    lake_map = load_map(PAPER_LAKE_YAML)
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, lambda grid_map: None)
    assert f'{sailed_s:.1f}' == f'{steer(plan.route, lake_map, plan.sailed).time_s:.1f}', done
    assert wall_s > sailed_s / 10.0 + 3.0
    record_reliability('boat: paused at start, and paused and resumed with ros2 param set', 1,
                       'said so, held its pose and counts, sailed on from there; a bad value '
                       'refused')


def test_the_default_kinematic_boat_sails_its_path_exactly_half_the_hull_from_land(graph):
    # The default boat has no margin: its path runs exactly half the hull from land, where
    # pursuit cuts inside its corners.  The boat sails the path itself there, and turns on
    # the spot to it where no step keeps clear, and says how often.
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    boat = graph.start('boat', '-p', 'time_scale:=25.0')
    poses = []
    odometry = graph.node.create_subscription(Odometry, '/boat/odom', poses.append, 100)
    # The sail takes a few seconds: the planner starts once this subscription has matched.
    assert graph.spin_until(lambda: odometry.get_publisher_count() > 0, 60)
    graph.start('planner', '-p', 'path_mode:=sailed')
    # Spun while the boat sails, so that its odometry is heard.
    assert graph.spin_until(lambda: 'path done: ' in boat.log(), 120), boat.log()[-2000:]
    done = re.search(r'path done: .*', boat.log()).group(0)
    assert 'coverage 100.0%' in done and 'stopped' not in done, done
    assert re.search(r'turned on the spot [1-9]\d* times off the pivots of its paths', done), done
    # The sailed path keeps half the hull from land along every leg.
    assert 'comes nearer the land of /map' not in boat.log()
    lake_map = load_map(PAPER_LAKE_YAML)
    # Its steps do not follow the node's wall-clock ticks: it sails as the core does in one go.
    plan = plan_and_sail(lake_map, None, DEFAULT_PLANNER, lambda grid_map: None)
    core = steer(plan.route, lake_map, plan.sailed)
    assert (f'repetition rate {core.repetition_rate:.1%}, ' in done
            and f' in {core.time_s:.1f} s of boat time, ' in done
            and f'turned on the spot {core.recovery_turns} times ' in done), (done, core)
    land = LandClearance(lake_map.water, lake_map.resolution)
    points = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in poses])
    assert len(points) > 20
    # Each pose heard keeps half the hull from land (not the chords between them: not every
    # pose is heard).
    assert land.point_distances(points).min() >= 0.5 - 1e-9


def test_the_default_boat_given_a_cell_route_says_where_it_comes_nearer_land_than_its_hull(
        graph):
    # The seed paper's cell route keeps the clearance at cell centres only: its diagonals pass
    # land corners, where the kinematic boat would turn off the path or stop.
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    # Paused, it does not stop short and get a rest: the path heard is the one it warned of.
    boat = graph.start('boat', '-p', 'paused:=true')
    graph.start('planner', '-p', 'path_mode:=waypoints')
    warned = boat.wait_for_log(r'\[WARN\].*this path comes nearer the land of /map than half '
                               r'the hull .*', timeout=120)
    path = path_to_poses(graph.receive(Path, '/coverage_path', LATCHED_QOS))
    lake_map = load_map(PAPER_LAKE_YAML)
    near = legs_nearer_land(path, lake_map, LandClearance(lake_map.water, 1.0), 0.5)
    assert len(near) > 0
    assert warned.endswith(
        f'(0.5 m) on {len(near)} of its {len(path) - 1} legs, the first from '
        f'({path[near[0], 0]:.1f}, {path[near[0], 1]:.1f}) m: the boat will turn off the path '
        'there, or stop. A cell route (path_mode waypoints or cells) keeps the clearance at '
        "cell centres only: plan with path_mode sailed and this boat's hull_width_m, or sail "
        'it with steer false'), warned
    assert boat.alive() and boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


def test_the_kinematic_boat_sails_a_lake_in_a_current_off_land_and_reports_its_error(graph):
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    graph.start('planner', '-p', 'tool_width_m:=6.0', '-p', 'hull_width_m:=4.0',
                '-p', 'safety_margin_m:=2.0', '-p', 'turn_radius_m:=6.0',
                '-p', 'path_mode:=sailed', '-p', 'current_mps:=0.3')
    boat = graph.start('boat', '-p', 'steer:=true', '-p', 'hull_width_m:=4.0',
                       '-p', 'turn_radius_m:=6.0', '-p', 'current_y_mps:=0.3',
                       '-p', 'time_scale:=5000.0')
    poses = []
    subscription = graph.node.create_subscription(
        Odometry, '/boat/odom', lambda message: poses.append(message), 10)
    errors = [graph.receive(Float32, '/boat/cross_track_error', 10, timeout=120).data]
    done = boat.wait_for_log(r'path done: .*', timeout=240)
    graph.spin_until(lambda: len(poses) >= 20, 30)
    graph.node.destroy_subscription(subscription)
    assert 'stopped' not in done
    found = re.search(r'cross-track error max ([0-9.]+) m, RMS ([0-9.]+) m', done)
    assert found, done
    maximum, rms = (float(value) for value in found.groups())
    assert 0.0 < rms <= maximum and abs(errors[0]) <= maximum + 1e-6
    # Turns planned for the current hold the path within half the tool width (issue 11) in a
    # current across the lanes (which run along x).
    assert maximum <= 3.0
    assert poses[0].child_frame_id == 'base_link' and poses[0].header.frame_id == 'map'
    # Every pose the boat reported keeps its hull (2 m either side) off land.
    lake_map = load_map(DEMO_LAKE_YAML)
    land = LandClearance(lake_map.water, lake_map.resolution)
    points = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in poses])
    assert min(land.distances(point[None, :])[0] for point in points) >= 2.0
    # A path planned for the current is one the boat holds; one planned for still water is
    # not, and the boat says so with both radii: 6 m against 6 x (1 + 0.3 / 1.5)^2 m.
    assert 'turns as tight as' not in boat.log()
    assert graph.set_parameters('planner', [Parameter('current_mps', value=0.0)])[0].successful
    still_water = sail_route(plan_coverage(lake_map, boat=BoatGeometry(6.0, 4.0, 2.0)),
                             lake_map, BoatModel(turn_radius_m=6.0))
    assert 6.0 - 1e-9 <= still_water.tightest_radius_m < 8.64
    boat.wait_for_log(re.escape(
        '[WARN]') + '.*' + re.escape(
        f'this path turns as tight as {still_water.tightest_radius_m:.2f} m, and this boat '
        'holds turns of 8.64 m or wider (turn_radius_m 6 m in a current of 0.3 m/s)'),
        timeout=120)
    record_reliability('boat: kinematic, in a 0.3 m/s current', 1,
                       'sails the lake off land, reports its cross-track error; warns of a path '
                       'planned without the current')


def test_a_kinematic_boat_that_stops_short_is_given_the_rest_from_where_it_stopped(graph):
    # In a 1.41 m/s current the default boat holds no turn of its still-water path: it stops
    # where its next step would bring its hull too near land.  Until the boat said where, on
    # /boat/stopped, it waited there for good, 1.6 s of boat time into the paper lake.
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'steer:=true', '-p', 'time_scale:=10.0',
                       '-p', 'current_x_mps:=-1.0', '-p', 'current_y_mps:=-1.0')
    stops = []
    graph.node.create_subscription(PoseStamped, '/boat/stopped', stops.append, 10)
    first = boat.wait_for_log(r'path done: .*stopped: .*', timeout=120)
    planner.wait_for_log(r"the boat stopped at \([0-9.]+, [0-9.]+\) m, short of its path's "
                         'end: planning the rest from there', timeout=60)
    planner.wait_for_log(r'replanned the rest \(what is left\) from cell', timeout=60)
    boat.wait_for_log(r'sailing a new path of \d+ poses, joined by a straight leg', count=1,
                      timeout=60)
    # The rest takes it further than the first stop did.
    later = boat.wait_for_log(r'path done: .*', count=2, timeout=120)
    coverage = [float(re.search(r'coverage ([0-9.]+)%', line).group(1)) for line in (first,
                                                                                     later)]
    assert coverage[1] > coverage[0], (first, later)
    # Each stop is said on /boat/stopped, where the planner hears it (to the 0.1 m it logs).
    assert graph.spin_until(lambda: stops, 10), boat.log()[-2000:]
    said = [(float(x), float(y)) for x, y in re.findall(
        r"the boat stopped at \(([0-9.]+), ([0-9.]+)\) m, short of its path's end",
        planner.log())]
    assert stops[0].header.frame_id == 'map' and any(
        math.dist(xy, (stops[0].pose.position.x, stops[0].pose.position.y)) <= 0.05 + 1e-9
        for xy in said), (stops[0].pose.position, said)
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0
        assert 'Traceback' not in process.log()


def test_a_kinematic_boat_that_cannot_pivot_says_where_the_path_made_it_turn_on_the_spot(graph):
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    planner = graph.start('planner', '-p', 'tool_width_m:=6.0', '-p', 'hull_width_m:=4.0',
                          '-p', 'safety_margin_m:=2.0', '-p', 'turn_radius_m:=6.0',
                          '-p', 'path_mode:=sailed', '-p', 'can_pivot:=false')
    boat = graph.start('boat', '-p', 'steer:=true', '-p', 'hull_width_m:=4.0',
                       '-p', 'turn_radius_m:=6.0', '-p', 'can_pivot:=false',
                       '-p', 'time_scale:=5000.0')
    count, x, y = planner.wait_for_log(
        r'the sailed path pivots at (\d+) corners where no curve fits.*the first at '
        r'\(([-\d.]+), ([-\d.]+)\) m', timeout=120)
    done = boat.wait_for_log(r'path done: .*', timeout=240)
    assert 'stopped' not in done
    # The boat turned on the spot at every one of the planner's pivots, and warned at each,
    # the first where the planner said.
    assert int(count) > 0
    assert f'turned on the spot at {count} pivots of its paths' in done
    warnings = re.findall(r'\[WARN\].*turned on the spot at \(([-\d.]+), ([-\d.]+)\), a pivot',
                          boat.log())
    assert len(warnings) == int(count) and warnings[0] == (x, y)
    record_reliability('boat: kinematic, cannot pivot', 1,
                       "turns on the spot at the path's pivots where no curve fits, and warns "
                       'at each')


def publish_map(graph, lake_map, frame_id='map'):
    publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    publisher.publish(lake_map_to_occupancy_grid(lake_map, frame_id,
                                                 graph.node.get_clock().now().to_msg()))
    return publisher


def bad_grids(paper_lake):
    def grid(lake_map=paper_lake):
        return lake_map_to_occupancy_grid(lake_map, 'map', Time())

    short = grid()
    short.data = short.data[:-1]
    empty = grid()
    empty.info.width = 0
    empty.data = []
    land = grid(LakeMap(np.full((3, 3), 100, dtype=np.int8), 1.0))
    out_of_range = grid()
    out_of_range.data[5] = -50
    nan_resolution = grid()
    nan_resolution.info.resolution = math.nan
    zero_height = grid()
    zero_height.info.height = 0
    zero_height.data = []
    zero_resolution = grid()
    zero_resolution.info.resolution = 0.0
    return grid(), [
        (zero_height, r'map has zero size \(8 x 0 cells\)'),
        (zero_resolution, r'resolution must be a positive number, got 0\.0'),
        (short, r'map data has 39 values, but width \* height is 8 \* 5 = 40'),
        (empty, r'map has zero size \(0 x 5 cells\)'),
        (land, r'the map has no water cells'),
        (out_of_range, r'values outside -1\.\.100'),
        (nan_resolution, r'resolution must be a positive number'),
    ]


def test_planner_survives_bad_maps_and_starts_keeping_the_last_path(graph, paper_lake):
    planner = graph.start('planner', '-p', 'planner:=zigzag')
    publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    good, bad = bad_grids(paper_lake)
    publisher.publish(good)
    planner.wait_for_log(r'planned zigzag')
    first = path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS))

    for count, (grid, reason) in enumerate(bad, start=1):
        publisher.publish(grid)
        planner.wait_for_log(r'\[ERROR\].*ignored map: .*' + reason if 'water' not in reason
                             else r'\[ERROR\].*cannot plan: ' + reason)
        assert planner.alive()
        record_reliability('planner: map with bad data length, zero width or height, no '
                           'water, values outside -1..100, NaN or zero resolution', 1,
                           'one error line, last good path kept')
    publisher.publish(good)
    planner.wait_for_log(r'planned zigzag', count=2)

    for start, reason in [((3.5, 4.5), r'is not water'), ((20.0, 1.0), r'is outside the map')]:
        results = graph.set_parameters('planner', [
            Parameter('start_x', Parameter.Type.DOUBLE, start[0]),
            Parameter('start_y', Parameter.Type.DOUBLE, start[1])])
        assert all(result.successful for result in results)
        planner.wait_for_log(r'\[ERROR\].*cannot plan: start \(' + f'{start[0]:.2f}' + '.*'
                             + reason)
        record_reliability('planner: start on land, outside the map or cut off', 1,
                           'one error line, last good path kept')
    results = graph.set_parameters('planner', [Parameter('planner', Parameter.Type.STRING,
                                                         'nonsense')])
    assert not results[0].successful and 'unknown planner' in results[0].reason
    results = graph.set_parameters('planner', [Parameter('connectivity',
                                                         Parameter.Type.INTEGER, 6)])
    assert not results[0].successful
    assert planner.alive()
    latest = path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS))
    assert np.array_equal(latest, first)
    assert planner.stop() == 0
    assert 'Traceback' not in planner.log()


def test_planner_rejects_a_start_cut_off_from_the_water(graph):
    lake_map = LakeMap(np.array([[0, 100, 0, 0]], dtype=np.int8), 1.0)
    planner = graph.start('planner', '-p', 'start_x:=0.5', '-p', 'start_y:=0.5')
    publish_map(graph, lake_map)
    planner.wait_for_log(r'\[ERROR\].*cut off from the water')
    assert planner.alive()
    record_reliability('planner: start on land, outside the map or cut off', 1,
                       'one error line, last good path kept')


def test_initial_pose_sets_the_start_and_replans(graph, paper_lake):
    planner = graph.start('planner')
    publish_map(graph, paper_lake)
    planner.wait_for_log(rf'planned {DEFAULT_PLANNER} .* from cell \(0, 4\)')
    pose = PoseWithCovarianceStamped()
    pose.header.frame_id = 'map'
    pose.pose.pose.position.x, pose.pose.pose.position.y = 7.3, 0.6
    publisher = graph.node.create_publisher(PoseWithCovarianceStamped, '/initialpose', 10)
    graph.spin_until(lambda: publisher.get_subscription_count() > 0, 20)
    publisher.publish(pose)
    planner.wait_for_log(rf'planned {DEFAULT_PLANNER} .* from cell \(7, 0\)')
    path = graph.receive(Path, '/coverage_path', LATCHED_QOS,
                         lambda m: abs(m.poses[0].pose.position.x - 7.5) < 1e-9)
    assert path.poses[0].pose.position.y == 0.5


def test_map_server_reloads_and_rejects_bad_files(graph, tmp_path):
    map_server = graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    first = graph.receive(OccupancyGrid, '/map', LATCHED_QOS)
    assert (first.info.width, first.info.height) == (8, 5)
    assert set(first.data) == {0, 100}
    results = graph.set_parameters('map_server', [Parameter(
        'yaml_filename', Parameter.Type.STRING, str(tmp_path / 'missing.yaml'))])
    assert not results[0].successful
    assert 'missing.yaml: map file does not exist' in results[0].reason
    map_server.wait_for_log(r'\[ERROR\].*rejected parameter change \(yaml_filename\): .*'
                            r'missing\.yaml: map file does not exist')
    record_reliability('map_server: bad yaml_filename set at run time', 1,
                       'change rejected with the reason, old map served')
    results = graph.set_parameters('map_server', [Parameter(
        'yaml_filename', Parameter.Type.STRING, str(DEMO_LAKE_YAML))])
    assert results[0].successful
    second = graph.receive(OccupancyGrid, '/map', LATCHED_QOS, lambda m: m.info.width == 320)
    assert second.info.height == 220 and second.info.resolution == 2.0
    assert map_server.stop(signal.SIGTERM) == 0


def test_map_server_with_a_bad_file_exits_with_one_error(graph, tmp_path):
    (tmp_path / 'bad.yaml').write_text('image: [oops')
    map_server = graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "bad.yaml"}')
    assert map_server.process.wait(60) != 0
    errors = [line for line in map_server.log().splitlines() if '[ERROR]' in line]
    assert len(errors) == 1 and 'bad.yaml: malformed YAML' in errors[0]
    assert 'Traceback' not in map_server.log()
    record_reliability('map_server: bad map file at start-up', 1, 'one error line, exit 1')


def test_boat_ignores_bad_paths_and_keeps_sailing(graph, paper_lake):
    boat = graph.start('boat', '-p', 'speed_mps:=0.5')
    publish_map(graph, paper_lake)
    publisher = graph.node.create_publisher(Path, '/coverage_path', LATCHED_QOS)
    route = plan_coverage(paper_lake, 'zigzag_turn')
    stamp = graph.node.get_clock().now().to_msg()
    publisher.publish(route_to_path(route.cells, paper_lake, 'map', stamp))
    boat.wait_for_log(r'sailing a new path of 40 poses')
    empty = Path()
    empty.header.frame_id = 'map'
    publisher.publish(empty)
    boat.wait_for_log(r'\[ERROR\].*ignored path: the path has no poses')
    elsewhere = route_to_path(route.cells, paper_lake, 'odom', stamp)
    publisher.publish(elsewhere)
    boat.wait_for_log(r"\[ERROR\].*ignored path in frame 'odom'")
    assert boat.alive()
    record_reliability('boat: empty path, path in another frame', 2,
                       'refused with the reason, current path kept')
    progress = graph.receive(Float32, '/coverage/progress', 10, lambda m: m.data > 0.05)
    assert progress.data <= 1.0


def test_the_planner_sails_lanes_at_the_angle_asked_and_keeps_off_land(graph):
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    planner = graph.start('planner', '-p', 'tool_width_m:=4.0', '-p', 'hull_width_m:=2.0',
                          '-p', 'lane_angle_deg:=30.0', '-p', 'path_mode:=sailed')
    planner.wait_for_log(r'lane angle 30 deg \(as set in lane_angle_deg\)', timeout=120)
    grid = graph.receive(OccupancyGrid, '/coverage_grid', LATCHED_QOS)
    yaw = 2.0 * math.atan2(grid.info.origin.orientation.z, grid.info.origin.orientation.w)
    assert yaw == pytest.approx(math.radians(30.0))
    path = path_to_points(graph.receive(Path, '/coverage_path', LATCHED_QOS))
    lake_map = load_map(DEMO_LAKE_YAML)
    land = LandClearance(lake_map.water, lake_map.resolution)
    assert land.distances(path).min() >= 1.0 - 1e-6
    assert not graph.set_parameters('planner', [Parameter('lane_angle_deg',
                                                          value=math.inf)])[0].successful


def test_a_kinematic_boat_asked_to_sail_faster_than_it_steps_keeps_publishing_and_says_so(graph):
    # A step of the kinematic boat takes a fraction of a millisecond: at 100000 boat seconds
    # per second each tick once asked more steps than the last, and the boat went silent (one
    # pose in 46 s, deaf to a pause) until its path was done.
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    graph.start('planner')
    boat = graph.start('boat', '-p', 'steer:=true', '-p', 'time_scale:=100000.0')
    rate = float(boat.wait_for_log(
        re.escape('[WARN]') + r'.*time_scale 100000 is faster than this machine steps the '
        r'kinematic boat: it sails about ([\d,]+) boat seconds per wall-clock second '
        r'\(stepping 80% of each tick\), so its clock runs slower than asked',
        timeout=120).replace(',', ''))
    assert 0.0 < rate < 100000.0
    heard = []
    graph.node.create_subscription(PoseStamped, '/boat/pose',
                                   lambda message: heard.append(time.monotonic()), 100)
    # Not longer: at about 3,300 boat seconds a second it sails the demo lake's 51,261 s in
    # some 16 s, and the pause below must come before the end (it came 5 s after the warning,
    # at 63 % of the path, on an idle machine with 5 s here).
    graph.spin_until(lambda: False, 3.0)
    gaps = np.diff(heard)
    # It publishes at its rate_hz of 10, give or take a busy machine.
    assert len(heard) >= 10 and gaps.max() < 2.0, gaps
    # And it answers: a pause takes hold at once.
    assert graph.set_parameters('boat', [Parameter('paused', value=True)],
                                timeout=10.0)[0].successful
    boat.wait_for_log(r'paused: holding \(', timeout=5.0)
    assert 'path done' not in boat.log()
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


def stamp_s(stamp):
    return stamp.sec + stamp.nanosec * 1e-9


def test_a_boat_that_publishes_the_clock_stamps_its_run_with_boat_time(graph, tmp_path):
    # At 50 times real time its stamps were the wall clock's: its odometry moved 52 m per second
    # of stamp on the demo lake (1.04 m/s with the clock; a script over this harness).
    from lake_coverage.recording import read_bag
    from rclpy.qos import qos_profile_sensor_data
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    graph.start('planner')
    started = time.time()
    boat = graph.start('boat', '-p', 'publish_clock:=true', '-p', 'time_scale:=50.0',
                       '-p', f'record_path:={tmp_path / "run"}')
    clocks, odometry = [], []
    # As rclpy's own clock subscription: best effort.
    graph.node.create_subscription(Clock, '/clock', clocks.append, qos_profile_sensor_data)
    graph.node.create_subscription(Odometry, '/boat/odom', odometry.append, 100)
    boat.wait_for_log(r'sailing a new path', timeout=120)
    assert graph.spin_until(lambda: len(odometry) >= 40, 60)
    stamps = np.array([stamp_s(message.header.stamp) for message in odometry])
    points = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in odometry])
    sailed_m = np.hypot(*np.diff(points, axis=0).T).sum()
    assert np.all(np.diff(stamps) >= 0)
    # Boat time: the track over its stamps is at most the cruise speed, 1.5 m/s, and the boat
    # time ran about 50 times the wall clock's (from the boat's start, not the epoch).
    assert 0.5 < sailed_m / (stamps[-1] - stamps[0]) <= 1.5 * 1.001, (sailed_m, stamps)
    assert started - 60 < stamps[0] and stamps[-1] - stamps[0] > 10 * (len(stamps) - 1) * 0.1
    ticks = [stamp_s(message.clock) for message in clocks]
    assert ticks == sorted(ticks) and ticks[-1] >= stamps[-1] - 1e-9
    # Paused, boat time stops.
    assert graph.set_parameters('boat', [Parameter('paused', value=True)])[0].successful
    boat.wait_for_log(r'paused: holding')
    graph.spin_until(lambda: False, 0.5)
    held = len(clocks)
    graph.spin_until(lambda: False, 1.0)
    assert len(clocks) > held + 3
    assert {stamp_s(message.clock) for message in clocks[held:]} == {stamp_s(clocks[-1].clock)}
    assert boat.stop(signal.SIGINT) == 0
    # Its recording is in boat time too: each message at its stamp, and the clock with them.
    recorded = list(read_bag(tmp_path / 'run'))
    odometry = [(deserialize_message(data, Odometry), time_ns)
                for topic, _, data, time_ns in recorded if topic == '/boat/odom']
    assert len(odometry) >= 40
    for message, time_ns in odometry:
        stamp = message.header.stamp
        assert time_ns == stamp.sec * 10 ** 9 + stamp.nanosec
    assert sum(topic == '/clock' for topic, *_ in recorded) >= len(odometry)


def test_a_boat_under_sim_time_sails_on_the_clock_it_follows(graph):
    # Before, it stepped on the wall clock under any clock: at 10 times real time its track
    # moved 0.15 m per second of its stamps.
    from rosgraph_msgs.msg import Clock
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    graph.start('planner')
    boat = graph.start('boat', '-p', 'use_sim_time:=true')
    # A simulator's clock at 10 times real time: 0.5 s every 0.05 s of wall clock, from 1000 s.
    clock_publisher = graph.node.create_publisher(Clock, '/clock', 10)
    clock = {'ns': 1000 * 10 ** 9, 'running': True}

    def publish_clock():
        if clock['running']:
            clock['ns'] += 5 * 10 ** 8
        clock_publisher.publish(Clock(clock=Time(sec=clock['ns'] // 10 ** 9,
                                                 nanosec=clock['ns'] % 10 ** 9)))

    graph.node.create_timer(0.05, publish_clock)
    odometry = []
    graph.node.create_subscription(Odometry, '/boat/odom', odometry.append, 100)
    assert graph.spin_until(lambda: 'sailing a new path' in boat.log(), 120), boat.log()
    assert 'use_sim_time: the boat sails on /clock time' in boat.log()
    assert graph.spin_until(lambda: len(odometry) >= 40, 60)
    stamps = np.array([stamp_s(message.header.stamp) for message in odometry])
    points = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in odometry])
    sailed_m = np.hypot(*np.diff(points, axis=0).T).sum()
    # Stamped with the clock it follows, and sailing at most the cruise speed over it.
    assert 1000.0 <= stamps[0] and np.all(np.diff(stamps) >= 0)
    assert 0.5 < sailed_m / (stamps[-1] - stamps[0]) <= 1.5 * 1.001, (sailed_m, stamps)
    # The clock stands still for 1.5 s of wall clock, and goes on: the boat sails on from
    # where it was, at most the cruise speed over the stamps and one step of the kinematic
    # boat (a tenth of the 2 m tool: time short of a step waits for the next tick).  The wall
    # clock's 1.5 s would put it 2.25 m on in one tick of 0.5 s.
    clock['running'] = False
    graph.spin_until(lambda: False, 1.5)
    clock['running'] = True
    resumed = len(odometry)
    assert graph.spin_until(lambda: len(odometry) >= resumed + 5, 30)
    for before, after in zip(odometry[resumed - 1:], odometry[resumed:]):
        step_m = math.hypot(after.pose.pose.position.x - before.pose.pose.position.x,
                            after.pose.pose.position.y - before.pose.pose.position.y)
        assert step_m <= 1.5 * (stamp_s(after.header.stamp)
                                - stamp_s(before.header.stamp)) + 0.2 + 1e-9
    assert boat.stop(signal.SIGINT) == 0


def test_a_boat_under_sim_time_refuses_a_time_scale_of_its_own(graph):
    boat = graph.start('boat', '-p', 'use_sim_time:=true', '-p', 'time_scale:=5.0')
    assert boat.process.wait(60) == 1
    assert 'time_scale 5 under use_sim_time: the boat sails on /clock time' in boat.log()


def test_a_boat_that_publishes_the_clock_refuses_to_follow_one(graph):
    boat = graph.start('boat', '-p', 'publish_clock:=true', '-p', 'use_sim_time:=true')
    assert boat.process.wait(60) == 1
    assert 'publish_clock: the boat is the clock; start it without use_sim_time' in boat.log()

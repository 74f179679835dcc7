"""Obstacles the map does not show, on real nodes: the boat senses, the planner replans."""

import math
import re
import signal
import time

from builtin_interfaces.msg import Time
from conftest import PAPER_LAKE_YAML, REPOSITORY
from geometry_msgs.msg import PoseStamped
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.geometry import cell_centres, points_to_cells
from lake_coverage.maps import LakeMap, load_map, save_map
from lake_coverage.messages import (
    lake_map_to_occupancy_grid, occupancy_grid_to_lake_map, pose_stamped, route_to_path,
    visit_count_grid)
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.nodes.planner import COUNTS_WAIT_S
from lake_coverage.obstacles import add_obstacles
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import default_start, reachable_from
from lake_coverage.replanning import remainder_for_observation
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import LandClearance
from lake_coverage.synthetic import generate_lake
from nav_msgs.msg import GridCells, OccupancyGrid, Odometry, Path
import numpy as np
import pytest
from rclpy.parameter import Parameter
import yaml

DEMO_LAKE_YAML = REPOSITORY / 'config' / 'maps' / 'demo_lake.yaml'


# The kinematic boat too: it counted the rocks the map shows as water as water left unswept,
# and ended its sails at 98.1 % or 98.2 % of the reachable water.  It counts a cell when its
# tool sweeps over the cell's centre, and can leave a cell in a shore's corner, by a hair.
@pytest.mark.parametrize('steer', [False, True])
def test_the_boat_finds_obstacles_the_planner_replans_and_the_truth_is_covered(graph, tmp_path,
                                                                               steer):
    lake = generate_lake(60, 44, 5)
    save_map(lake, tmp_path / 'lake.yaml')
    start = default_start(lake.water)
    truth, obstacles = add_obstacles(lake, 8, 3.0, 4, start)
    save_map(truth, tmp_path / 'truth.yaml')
    truth = load_map(tmp_path / 'truth.yaml')
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'time_scale:=60.0', '-p', 'rate_hz:=50.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}',
                       '-p', f'steer:={str(steer).lower()}')
    poses = []
    graph.node.create_subscription(PoseStamped, '/boat/pose', poses.append, 100)
    done_at = r'path done: coverage (?:100\.0|99\.[5-9])%(?!.*stopped)' if steer else \
        r'path done: coverage 100\.0%'
    assert graph.spin_until(lambda: re.search(done_at, boat.log()), 240), \
        boat.log()[-3000:] + planner.log()[-3000:]
    assert 'replanned the rest (land on the route: ' in planner.log()
    assert 'the path runs into land' not in boat.log() or 'stopped at' in boat.log()
    # The default planner's grid is the default boat's: progress counts what it can reach.
    # (An info line may say it counted them till the map server's reference, '{}', came.)
    assert not re.search(r'\[WARN\].*progress counts the cells of the real lake whose '
                         'centre', boat.log())
    # A rest planned from where the boat was may start behind it at 60 times real time: the
    # boat is put there, says so each time, and its summary counts what it did not sail.
    jumps = re.findall(r'put the boat on the first pose of the new path, ([0-9.]+) m',
                       boat.log())
    # The line waited for: a kinematic boat's first can be of a stop, before any jump.
    done = re.search(done_at + '.*', boat.log()).group()
    total = re.search(r'put on the first pose of ([0-9]+) new paths?, ([0-9.]+) m in all', done)
    assert (total is not None) == bool(jumps), done
    if jumps:
        # Each jump is logged to 0.01 m, the total to 0.1 m.
        assert int(total.group(1)) == len(jumps), done
        assert float(total.group(2)) == pytest.approx(sum(map(float, jumps)),
                                                      abs=0.05 + 0.005 * len(jumps)), done
    # Every pose heard is on the truth's water, and so is every cell visited.
    assert len(poses) > 100
    xy = np.array([[p.pose.position.x, p.pose.position.y] for p in poses])
    cells = np.floor(xy / truth.resolution).astype(int)
    on_land = ~truth.water[cells[:, 1], cells[:, 0]]
    assert not on_land.any(), (xy[on_land], boat.log()[-3000:], planner.log()[-3000:])
    counts = occupancy_grid_to_lake_map(graph.receive(
        OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS)).occupancy
    visited = counts > 0
    assert not (visited & ~truth.water).any()
    missed = reachable_from(truth.water, start) & ~visited
    if steer:
        # At most a few cells, each beside the truth's land, and those of the stretches the
        # boat said it left out: at 60 times real time a rest planned from where the boat
        # was can start where no clear way reaches, and the boat joins it further along
        # (``SteeringBoat.start_path``).  Its 1 m tool sweeps a cell a metre, and one more.
        left_out = re.findall(r'([0-9.]+) m along it(?: \(|: )no clear way reaches its first '
                              'pose', boat.log())
        allowed = 3 + sum(math.ceil(float(metres)) + 1 for metres in left_out)
        beside_land = ~np.pad(truth.water, 1)
        beside_land = np.lib.stride_tricks.sliding_window_view(beside_land, (3, 3)).any(
            axis=(2, 3))
        assert missed.sum() <= allowed and not (missed & ~beside_land).any(), (
            np.argwhere(missed), left_out, boat.log()[-3000:])
    else:
        assert not missed.any(), (np.argwhere(missed), boat.log()[-3000:])
    observed = occupancy_grid_to_lake_map(graph.receive(
        OccupancyGrid, '/coverage/observed_map', LATCHED_QOS)).occupancy
    found = (observed == 100) & lake.water
    assert found.sum() >= 1 and not (found & truth.water).any()
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0
        assert 'Traceback' not in process.log()


def lake_and_truth(tmp_path, count=8):
    """Write a small lake and its truth with ``count`` obstacles; return (lake, truth, start)."""
    lake = generate_lake(60, 44, 5)
    save_map(lake, tmp_path / 'lake.yaml')
    start = default_start(lake.water)
    truth, _ = add_obstacles(lake, count, 3.0, 4, start)
    save_map(truth, tmp_path / 'truth.yaml')
    return lake, load_map(tmp_path / 'truth.yaml'), start


def test_a_boat_not_told_the_planners_margin_says_what_its_progress_counts(graph, tmp_path):
    lake_and_truth(tmp_path)
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    graph.start('planner', '-p', 'safety_margin_m:=1.0')
    boat = graph.start('boat', '-p', 'time_scale:=60.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    boat.wait_for_log(r'\[WARN\].*progress counts the cells of the real lake whose centre is '
                      r'water, some of which the planner cannot reach: the coverage grid is '
                      r'not the one a hull of 1 m and a safety margin of 0 m make of /map; give '
                      r"the boat the planner's hull_width_m and safety_margin_m", timeout=120)
    # Once per grid.  A grid heard before the map server's reference ('{}' here) is said first
    # in an info line, as counted until the reference comes; the warning follows it.
    assert len(re.findall(r'\[WARN\].*progress counts the cells of the real lake',
                          boat.log())) == 1, boat.log()


def test_a_kinematic_boat_stopped_with_no_planner_says_once_that_no_path_came(graph, tmp_path):
    lake_and_truth(tmp_path)
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'steer:=true', '-p', 'time_scale:=60.0',
                       '-p', 'rate_hz:=50.0', '-p', 'blocked_timeout_s:=1.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    boat.wait_for_log(r'sailing a new path', timeout=120)
    planner.stop(signal.SIGKILL)
    boat.wait_for_log(r'path done: .*; stopped: the next step would bring its hull within',
                      timeout=120)
    said = r'no new path it could take came within blocked_timeout_s; still stopped at \('
    boat.wait_for_log(said, timeout=30)
    # Once: it waits on, saying where it is on /boat/stopped every 2 s, but not in the log.
    time.sleep(3.0)
    assert len(re.findall(said, boat.log())) == 1, boat.log()[-3000:]
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


def test_a_planner_killed_while_the_boat_waits_is_waited_for_and_resumes_from_the_boat(
        graph, tmp_path):
    lake, truth, start = lake_and_truth(tmp_path)
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner')
    # The sliding boat, which stops half a cell before the truth's land; the kinematic boat
    # stopped with no planner is the test above.
    boat = graph.start('boat', '-p', 'steer:=false', '-p', 'time_scale:=60.0',
                       '-p', 'rate_hz:=50.0', '-p', 'blocked_timeout_s:=1.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    boat.wait_for_log(r'sailing a new path', timeout=120)
    planner.stop(signal.SIGKILL)
    boat.wait_for_log(r'the path runs into land the map does not show', timeout=120)
    boat.wait_for_log(r'no new path came within blocked_timeout_s; still stopped', timeout=30)
    assert 'path done' not in boat.log()
    # Stopped, the boat senses nothing new, yet says what it saw again: the latched
    # observation, then at least one more within 5 s (every ASK_AGAIN_WHILE_BLOCKED_S).
    observations = []
    graph.node.create_subscription(OccupancyGrid, '/coverage/observed_map', observations.append,
                                   LATCHED_QOS)
    graph.spin_until(lambda: len(observations) >= 2, 5.0)
    assert len(observations) >= 2, boat.log()[-2000:]
    sailed_before = len(boat.log())
    restarted = graph.start('planner')

    def resumed():
        # A planner that finds the boat before its first path plans what is left at once.  One
        # that does not (discovery took over BOAT_DISCOVERY_WAIT_S once, on a busy machine)
        # sends the route the boat sails already, which it sails on, and replans the rest when
        # the boat's latched observation comes: the same continuation, one message later.
        log = restarted.log()
        return 'the boat has sailed and sensed already: planning what is left' in log or (
            'planning from the start' in log and 'replanned the rest' in log)

    # What the boat counted on and sent decides whether the planner resumes from it.
    assert graph.spin_until(resumed, 120), \
        f'{restarted.log()}\nboat output:\n{boat.log()[-6000:]}'
    assert graph.spin_until(lambda: 'path done: coverage 100.0%' in boat.log(), 240), \
        boat.log()[-3000:] + restarted.log()[-3000:]
    assert 'visit counts start afresh' not in boat.log()
    # Never sent back: the first path after the restart is the boat's own, or starts where it
    # stopped.  (Later rests may start behind a boat that sails on at 60 times real time.)
    restart = boat.log()[sailed_before:]
    first = re.search(r'(got the path being sailed again|sailing a new path).*\n(.*)', restart)
    assert first and 'put the boat on the first pose' not in first.group(2), restart[:3000]
    for process in (boat, restarted):
        assert process.stop(signal.SIGINT) == 0
        assert 'Traceback' not in process.log()


def test_a_boat_that_has_not_sailed_says_so_at_once_and_the_planner_does_not_wait(graph):
    # A planner's first path waits for a running boat's latched counts; a boat that has not
    # sailed sends zeros on each new grid, so a planner started beside it waits for nothing.
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    boat = graph.start('boat')
    lake = load_map(PAPER_LAKE_YAML)
    counts = occupancy_grid_to_lake_map(graph.receive(
        OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS)).occupancy
    assert np.array_equal(counts, np.where(lake.water, 0, -1)), boat.log()
    planner = graph.start('planner')
    # Logged after the first path, so after the wait for the boat's counts.
    planner.wait_for_log(r'sailed path: estimated time', timeout=120)
    assert 'but none came in' not in planner.log()
    boat.wait_for_log(r'sailing a new path', timeout=60)
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0
        assert 'Traceback' not in process.log()


def test_a_truth_on_another_grid_is_named_and_the_boat_senses_the_map_itself(graph, tmp_path):
    lake_and_truth(tmp_path)
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    boat = graph.start('boat', '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    error = boat.wait_for_log(r'ERROR.*ignored truth_map_yaml.*', timeout=60)
    assert 'the truth map is 60 x 44 cells, the map 8 x 5: they must be the same grid; ' \
        'sensing /map itself' in error
    assert boat.alive()
    assert boat.stop(signal.SIGINT) == 0


def test_a_sensor_range_too_long_for_the_map_is_logged_and_cut_to_the_longest(graph):
    # 1e9 m on the demo lake's 2 m cells once took the boat's sensor gigabytes to make.
    graph.start('map_server', '-p', f'yaml_filename:={REPOSITORY / "config/maps/demo_lake.yaml"}')
    boat = graph.start('boat', '-p', 'sensor_range_m:=1e9')
    error = boat.wait_for_log(r'ERROR.*sensor_range_m: .*', timeout=120)
    assert 'sensor range 1e+09 m reaches 388 cells of 2 m (the diagonal of the map): ' in error
    assert error.endswith('; sensing within 233.5 m on this /map')
    assert boat.alive()
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


def test_a_blind_sensor_and_a_missing_truth_are_one_error_and_exit_1(graph, tmp_path):
    blind = graph.start('boat', '-p', 'sensor_range_m:=0.0')
    missing = graph.start('boat', '-p', f'truth_map_yaml:={tmp_path / "none.yaml"}')
    for process, message in ((blind, 'sensor_range_m must be a positive number of metres'),
                             (missing, 'cannot read truth_map_yaml: ')):
        assert process.process.wait(30) == 1
        assert message in process.log() and 'Traceback' not in process.log()


def test_a_truth_with_land_on_the_start_is_one_clear_refusal_and_no_move(graph, tmp_path):
    lake, _, start = lake_and_truth(tmp_path, count=0)
    truth = load_map(tmp_path / 'truth.yaml')
    truth.occupancy[start[1], start[0]] = 100
    save_map(truth, tmp_path / 'start_on_land.yaml')
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', f'truth_map_yaml:={tmp_path / "start_on_land.yaml"}')
    boat.wait_for_log(r'ignored path: its first pose is on land the map does not show; '
                      r'keeping the current path', timeout=120)
    assert 'sailing a new path' not in boat.log()
    assert boat.alive() and planner.alive()
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


@pytest.mark.parametrize('steer', [False, True])
def test_a_path_that_comes_before_the_map_waits_for_the_truth_and_is_refused(graph, tmp_path,
                                                                             steer):
    # Discovery may bring /coverage_grid and /coverage_path before /map; the truth is sensed
    # beside /map, so the path waits for it and its start on the truth's land is refused.  The
    # sliding boat counts on the grid at once and holds the path; the kinematic boat, which
    # keeps its hull off /map's land, waits for /map before it counts.
    lake, _, start = lake_and_truth(tmp_path, count=0)
    truth = load_map(tmp_path / 'truth.yaml')
    truth.occupancy[start[1], start[0]] = 100
    save_map(truth, tmp_path / 'start_on_land.yaml')
    boat = graph.start('boat', '-p', f'truth_map_yaml:={tmp_path / "start_on_land.yaml"}',
                       '-p', f'steer:={str(steer).lower()}')
    stamp = graph.node.get_clock().now().to_msg()
    grid = graph.node.create_publisher(OccupancyGrid, '/coverage_grid', LATCHED_QOS)
    grid.publish(lake_map_to_occupancy_grid(lake, 'map', stamp))
    boat.wait_for_log(r'got /coverage_grid before /map; waiting for /map to steer' if steer
                      else r'counting visits on /coverage_grid', timeout=60)
    path = graph.node.create_publisher(Path, '/coverage_path', LATCHED_QOS)
    path.publish(route_to_path(plan_coverage(lake, start=start).cells, lake, 'map', stamp,
                               'waypoints'))
    boat.wait_for_log(r'got a path before the map; it will start when /map arrives' if steer
                      else r'got a path before /map; it starts when /map arrives', timeout=60)
    lake_map = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    lake_map.publish(lake_map_to_occupancy_grid(lake, 'map', stamp))
    boat.wait_for_log(r'ignored path: its first pose is on land the map does not show',
                      timeout=60)
    assert 'sailing a new path' not in boat.log()
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


def test_obstacles_that_seal_the_boat_in_are_reported_and_the_rest_is_covered(graph, tmp_path):
    # Two basins joined by a corridor two cells wide; in the real lake a boom closes it.
    occupancy = np.full((16, 44), 100, dtype=np.int8)
    occupancy[1:15, 1:22] = 0
    occupancy[7:9, 22:26] = 0
    occupancy[1:15, 26:43] = 0
    lake = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    save_map(lake, tmp_path / 'lake.yaml')
    truth = LakeMap(occupancy.copy(), 1.0, (0.0, 0.0, 0.0))
    truth.occupancy[7:9, 24] = 100
    save_map(truth, tmp_path / 'truth.yaml')
    start = default_start(lake.water)
    reachable = reachable_from(truth.water, start)
    sealed = lake.water & truth.water & ~reachable
    assert start[0] < 22 and sealed.sum() == 14 * 17 + 2
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner', '-p', 'lane_angle_deg:=0.0')
    boat = graph.start('boat', '-p', 'time_scale:=60.0', '-p', 'rate_hz:=50.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    assert graph.spin_until(lambda: 'path done: coverage 100.0%' in boat.log(), 240), \
        boat.log()[-3000:] + planner.log()[-3000:]
    replans = re.findall(r'replanned the rest \(.*unreachable water (\d+) cells, ([\d.]+) m2',
                         planner.log())
    assert replans and replans[-1] == (str(sealed.sum()), f'{sealed.sum():.1f}')
    unreachable = graph.receive(GridCells, '/coverage/unreachable_water', LATCHED_QOS,
                                lambda message: len(message.cells) > 0)
    cells = np.floor([[p.x, p.y] for p in unreachable.cells]).astype(int)
    assert {tuple(c) for c in cells.tolist()} == \
        {(x, y) for y, x in np.argwhere(sealed).tolist()}
    counts = occupancy_grid_to_lake_map(graph.receive(
        OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS)).occupancy
    visited = counts > 0
    assert np.array_equal(visited, reachable), boat.log()[-3000:]
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0
        assert 'Traceback' not in process.log()


def planner_of(graph, lake, tmp_path, path_mode, timeout):
    """Start map_server on ``lake`` and a planner with lanes along x; return it and its paths."""
    save_map(lake, tmp_path / 'lake.yaml')
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner', '-p', 'lane_angle_deg:=0.0', '-p',
                          f'path_mode:={path_mode}')
    paths = []
    graph.node.create_subscription(Path, '/coverage_path', paths.append, LATCHED_QOS)
    assert graph.spin_until(lambda: paths, timeout), planner.log()[-3000:]
    return planner, paths


def report_as_the_boat(graph, lake, counts, boat_xy):
    """Publish the visit counts (latched) and the pose (a few times) a boat would; the stamp."""
    stamp = graph.node.get_clock().now().to_msg()
    graph.node.create_publisher(OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS).publish(
        visit_count_grid(counts, lake, 'map', stamp))
    pose_publisher = graph.node.create_publisher(PoseStamped, '/boat/pose', 10)
    for _ in range(10):  # the pose is not latched: say it a few times
        pose_publisher.publish(pose_stamped(*boat_xy, 0.0, 'map', stamp))
        graph.spin_until(lambda: False, 0.1)
    return stamp


def path_cells(path):
    """Return the map cells (x, y) of a cells-mode path's poses, int [n, 2]."""
    return np.floor([[p.pose.position.x, p.pose.position.y] for p in path.poses]).astype(int)


def observation_publisher(graph, lake):
    """Return say(occupancy, stamp), which publishes an observation of ``lake`` as a boat."""
    publisher = graph.node.create_publisher(OccupancyGrid, '/coverage/observed_map',
                                            LATCHED_QOS)

    def say(occupancy, stamp):
        publisher.publish(lake_map_to_occupancy_grid(
            LakeMap(occupancy, lake.resolution, lake.origin), 'map', stamp))
    return say


def test_a_stop_is_answered_once_where_it_was_and_never_when_a_path_came_after_it(
        graph, tmp_path):
    # The test node is a kinematic boat that says where it stopped short of its path's end.
    lake = generate_lake(60, 44, 5)
    planner, paths = planner_of(graph, lake, tmp_path, 'sailed', 120)
    places = [(paths[0].poses[index].pose.position.x, paths[0].poses[index].pose.position.y)
              for index in (5, 30, 60)]
    stopped = graph.node.create_publisher(PoseStamped, '/boat/stopped', 10)
    assert graph.spin_until(lambda: stopped.get_subscription_count() > 0, 30)

    def stop_at(xy, stamp=None):
        stopped.publish(pose_stamped(*xy, 0.0, 'map',
                                     stamp or graph.node.get_clock().now().to_msg()))

    def answered():
        return [tuple(map(float, xy)) for xy in re.findall(
            r"the boat stopped at \(([0-9.]+), ([0-9.]+)\) m, short of its path's end: "
            'planning the rest from there', planner.log())]

    # A stop said before the newest path was published: that path reaches the boat after it.
    stop_at(places[0], Time(sec=1))
    stop_at(places[1])
    planner.wait_for_log(r'replanned the rest \(what is left\) from cell', timeout=60)
    # The same place again: the same rest would stop the boat there again.  Topics keep
    # their order, so once the next place is answered the repeat was heard and left.
    stop_at(places[1])
    stop_at(places[2])
    planner.wait_for_log(r'replanned the rest \(what is left\) from cell', count=2, timeout=60)
    assert answered() == [tuple(round(v, 1) for v in xy) for xy in places[1:]], planner.log()
    assert planner.stop(signal.SIGINT) == 0 and 'Traceback' not in planner.log()


def test_a_planner_on_the_wall_clock_beside_a_boats_clock_answers_every_stop_and_says_why(
        graph, tmp_path):
    # A boat with publish_clock stamps in boat time: after a pause it lags the wall clock, and
    # its stops looked older than the newest path, so none was answered.
    from rosgraph_msgs.msg import Clock
    clock = graph.node.create_publisher(Clock, '/clock', 10)
    lake = generate_lake(60, 44, 5)
    planner, paths = planner_of(graph, lake, tmp_path, 'sailed', 120)
    # It does not follow that clock: it has no use_sim_time.
    assert clock.get_subscription_count() == 0
    here = (paths[0].poses[30].pose.position.x, paths[0].poses[30].pose.position.y)
    stopped = graph.node.create_publisher(PoseStamped, '/boat/stopped', 10)
    assert graph.spin_until(lambda: stopped.get_subscription_count() > 0, 30)
    stopped.publish(pose_stamped(*here, 0.0, 'map', Time(sec=1)))
    planner.wait_for_log(r'\[WARN\].*a node publishes /clock \(a boat with publish_clock\), but '
                         'this planner runs on the wall clock: it cannot tell a stop said '
                         'before its newest path from one after, and answers every stop; start '
                         'it with use_sim_time:=true')
    planner.wait_for_log(r'replanned the rest \(what is left\) from cell', timeout=60)
    assert planner.stop(signal.SIGINT) == 0 and 'Traceback' not in planner.log()


def test_an_observation_that_arrives_while_a_plan_runs_is_merged_before_it_is_published(
        graph, tmp_path):
    # A lake large enough that a plan of it takes seconds; the test node is the boat.
    lake = generate_lake(500, 500, 11)
    planner, paths = planner_of(graph, lake, tmp_path, 'cells', 180)
    route = path_cells(paths[0])
    # The boat has swept the first 500 cells of the route; 50 cells ahead lies a moored boat.
    counts = np.zeros(lake.occupancy.shape, dtype=np.int64)
    counts[route[:500, 1], route[:500, 0]] = 1
    boat_cell = route[499]
    observed = np.full(lake.occupancy.shape, -1, dtype=np.int8)
    obstacle = route[550:553]
    observed[obstacle[:, 1], obstacle[:, 0]] = 100
    stamp = report_as_the_boat(graph, lake, counts, (boat_cell[0] + 0.5, boat_cell[1] + 0.5))
    say = observation_publisher(graph, lake)
    # A new parameter makes the planner plan the whole map again; the boat reports the
    # obstacle while that plan runs.
    graph.set_parameters('planner', [Parameter('speed_mps', value=1.6)])
    planner.wait_for_log(r'planning cell_boustrophedon on a 500 x 500 map', count=2, timeout=60)
    say(observed, stamp)
    before = len(paths)
    planner.wait_for_log(r'replanned the rest \(.*', timeout=180)
    assert graph.spin_until(lambda: len(paths) > before, 30)
    planner.wait_for_log(r'planned cell_boustrophedon .*', count=2, timeout=60)
    # The whole map's new route was never published: the first path after the observation
    # is the rest, from the boat and round the obstacle, and it covers all that is unswept.
    assert 'the boat has sailed and sensed already: planning what is left' in planner.log()
    rest = path_cells(paths[before])
    assert tuple(rest[0]) == tuple(boat_cell)
    blocked = {tuple(c) for c in obstacle.tolist()}
    assert not blocked & {tuple(c) for c in rest.tolist()}
    water = lake.water.copy()
    water[obstacle[:, 1], obstacle[:, 0]] = False
    unswept = reachable_from(water, tuple(boat_cell)) & (counts == 0)
    swept = np.zeros_like(unswept)
    swept[rest[:, 1], rest[:, 0]] = True
    assert not (unswept & ~swept).any()
    assert planner.alive() and 'Traceback' not in planner.log()
    assert planner.stop(signal.SIGINT) == 0


def check_the_rest_from_the_boat_round_the_land(graph, planner, paths, route):
    """Check that the rest starts on route cell 4, the boat's, and leaves out cell 20, land."""
    assert graph.spin_until(lambda: len(paths) > 1, 30)
    rest = path_cells(paths[-1])
    assert tuple(rest[0]) == tuple(route[4])
    assert (route[20] != rest).any(axis=1).all()
    assert planner.alive() and 'Traceback' not in planner.log()
    assert planner.stop(signal.SIGINT) == 0


def test_an_observation_heard_before_the_boats_pose_and_counts_is_replanned_when_they_come(
        graph, tmp_path):
    # Topics are not ordered across each other: a boat's first observation of a path can
    # reach the planner before its first pose, and the pose before its visit counts (our boat
    # publishes its pose first in each tick).  The test node is that boat: it reports land on
    # the route ahead, then its pose, then its visit counts.
    lake = generate_lake(40, 30, 7)
    planner, paths = planner_of(graph, lake, tmp_path, 'cells', 60)
    route = path_cells(paths[0])
    observed = np.full(lake.occupancy.shape, -1, dtype=np.int8)
    observed[route[20, 1], route[20, 0]] = 100
    observation_publisher(graph, lake)(observed, graph.node.get_clock().now().to_msg())
    # Without a pose there is nothing to replan from: the planner waits for one.
    graph.spin_until(lambda: False, 2.0)
    assert 'replanned the rest' not in planner.log() and len(paths) == 1
    counts_publisher = graph.node.create_publisher(
        OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS)
    assert graph.spin_until(lambda: counts_publisher.get_subscription_count() > 0, 10)
    stamp = graph.node.get_clock().now().to_msg()
    pose_publisher = graph.node.create_publisher(PoseStamped, '/boat/pose', 10)
    for _ in range(20):  # the pose is not latched: say it a few times
        pose_publisher.publish(pose_stamped(*(route[4] + 0.5), 0.0, 'map', stamp))
        graph.spin_until(lambda: False, 0.1)
    # A boat that publishes visit counts has swept some of the lake: without its counts the
    # rest would sweep it all again, so the planner waits for them too.
    assert 'replanned the rest' not in planner.log() and len(paths) == 1
    counts = np.zeros(lake.occupancy.shape, dtype=np.int64)
    counts[route[:5, 1], route[:5, 0]] = 1
    counts_publisher.publish(visit_count_grid(counts, lake, 'map', stamp))
    planner.wait_for_log(r'replanned the rest \(land on the route: ', timeout=60)
    check_the_rest_from_the_boat_round_the_land(graph, planner, paths, route)


def test_an_observation_from_a_boat_that_never_sends_its_counts_is_replanned_without_them(
        graph, tmp_path):
    # The test node is a boat that publishes visit counts but sends none.  The planner waits
    # COUNTS_WAIT_S after its pose for them, then replans the rest from the pose, and says so.
    lake = generate_lake(40, 30, 7)
    planner, paths = planner_of(graph, lake, tmp_path, 'cells', 60)
    route = path_cells(paths[0])
    counts_publisher = graph.node.create_publisher(
        OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS)
    assert graph.spin_until(lambda: counts_publisher.get_subscription_count() > 0, 10)
    observed = np.full(lake.occupancy.shape, -1, dtype=np.int8)
    observed[route[20, 1], route[20, 0]] = 100
    stamp = graph.node.get_clock().now().to_msg()
    observation_publisher(graph, lake)(observed, stamp)
    pose_publisher = graph.node.create_publisher(PoseStamped, '/boat/pose', 10)
    began = time.monotonic()
    while 'replanned the rest' not in planner.log() and time.monotonic() - began < 60:
        pose_publisher.publish(pose_stamped(*(route[4] + 0.5), 0.0, 'map', stamp))
        graph.spin_until(lambda: False, 0.2)
    # The wait began with the first pose the planner heard, after ``began``.
    assert time.monotonic() - began >= COUNTS_WAIT_S
    assert ("no /coverage/visit_counts came in 5 s after the boat's pose, though a node "
            'publishes them: replanning the rest') in planner.log()
    planner.wait_for_log(r'replanned the rest \(land on the route\) from cell ', timeout=30)
    check_the_rest_from_the_boat_round_the_land(graph, planner, paths, route)


def test_the_same_observation_again_is_not_replanned_again(graph, tmp_path):
    # A boat stopped before land says what it saw again every few seconds.  Here it reports
    # itself walled in, which no rest can start from: the error is said once, not at each
    # saying, and a different observation is answered again.
    lake = generate_lake(40, 30, 7)
    planner, paths = planner_of(graph, lake, tmp_path, 'cells', 60)
    route = path_cells(paths[0])
    counts = np.zeros(lake.occupancy.shape, dtype=np.int64)
    counts[route[:5, 1], route[:5, 0]] = 1
    stamp = report_as_the_boat(graph, lake, counts, tuple(route[4] + 0.5))
    ys, xs = np.indices(lake.occupancy.shape)
    observed = np.where(np.hypot(xs - route[4, 0], ys - route[4, 1]) <= 4, 100, -1) \
        .astype(np.int8)
    say = observation_publisher(graph, lake)
    say(observed, stamp)
    planner.wait_for_log(r'cannot replan the rest: ', timeout=60)
    for _ in range(3):
        say(observed, stamp)
        graph.spin_until(lambda: False, 1.0)
    assert planner.log().count('cannot replan the rest: ') == 1, planner.log()[-2000:]
    far = route[np.argmax(np.hypot(*(route - route[4]).T))]
    observed[far[1], far[0]] = 100
    say(observed, stamp)
    planner.wait_for_log(r'cannot replan the rest: ', count=2, timeout=60)
    assert len(paths) == 1
    assert planner.alive() and 'Traceback' not in planner.log()
    assert planner.stop(signal.SIGINT) == 0


def test_land_seen_beside_the_route_but_near_the_sailed_path_ahead_gets_the_rest_replanned(
        graph, tmp_path):
    # The test node is the boat: it has swept the route's first cells, and reports land on one
    # of them beside the path ahead, nearer it than the clearance.  No cell left to sweep is
    # lost to that land; the sailed path's curve passes it.
    lake = generate_lake(40, 30, 7)
    planner, paths = planner_of(graph, lake, tmp_path, 'sailed', 60)
    points = np.array([[p.pose.position.x, p.pose.position.y] for p in paths[0].poses])
    # The planner's route, planned here the same way: its cells are not published.
    plan = plan_and_sail(lake, 0.0, 'cell_boustrophedon', lambda grid_map: None)
    assert np.allclose(plan.sailed.poses[:, :2], points)
    cells = plan.route.cells
    swept = len(cells) // 2
    counts = np.zeros(lake.occupancy.shape, dtype=np.int64)
    counts[cells[:swept, 1], cells[:swept, 0]] = 1
    boat_xy = tuple(cell_centres(cells[swept - 1:swept], lake)[0])
    observed = np.full(lake.occupancy.shape, -1, dtype=np.int8)
    found = None
    for x, y in cells[:swept - 2].tolist():
        observed[y, x] = 100
        if remainder_for_observation(
                lake, observed, 0.0, 0, None, cells, counts, boat_xy, 'cell_boustrophedon', 8,
                path_points=points).reason.startswith('land near the path'):
            found = (x, y)
            break
        observed[y, x] = -1
    assert found is not None  # the lake was chosen for such a cell
    stamp = report_as_the_boat(graph, lake, counts, boat_xy)
    observation_publisher(graph, lake)(observed, stamp)
    planner.wait_for_log(r'replanned the rest \(land near the path: ', timeout=60)
    assert graph.spin_until(lambda: len(paths) > 1, 30)
    # The rest keeps the clearance from the land as now known, along its whole path.
    rest = np.array([[p.pose.position.x, p.pose.position.y] for p in paths[-1].poses])
    known = lake.water.copy()
    known[found[1], found[0]] = False
    assert LandClearance(known, lake.resolution).clear(rest, 0.5)
    assert not LandClearance(known, lake.resolution).clear(points, 0.5)
    assert planner.alive() and 'Traceback' not in planner.log()
    assert planner.stop(signal.SIGINT) == 0


def test_the_kinematic_boat_keeps_its_hull_off_the_truths_land_and_finishes(graph, tmp_path):
    # The demo lake with moored boats and buoys its map does not show, sailed by the steered
    # boat of the kinematic node test (tool 6 m, hull 4 m, margin 2 m, radius 6 m), with the
    # shore pass.
    lake = load_map(DEMO_LAKE_YAML)
    route = plan_coverage(lake, boat=BoatGeometry(6.0, 4.0, 2.0))
    start, = points_to_cells(cell_centres([route.start], route.grid.lake_map), lake)
    truth, _ = add_obstacles(lake, 12, 10.0, 3, tuple(start))
    save_map(truth, tmp_path / 'truth.yaml')
    truth = load_map(tmp_path / 'truth.yaml')
    # The boat is given once, to both nodes, as config/params.yaml gives it: under /**.
    (tmp_path / 'boat.yaml').write_text(yaml.safe_dump({'/**': {'ros__parameters': {
        'hull_width_m': 4.0, 'safety_margin_m': 2.0, 'turn_radius_m': 6.0}}}))
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    planner = graph.start('planner', '--params-file', str(tmp_path / 'boat.yaml'),
                          '-p', 'tool_width_m:=6.0', '-p', 'lane_angle_deg:=0.0',
                          '-p', 'path_mode:=sailed', '-p', 'shore_pass:=true')
    boat = graph.start('boat', '--params-file', str(tmp_path / 'boat.yaml'),
                       '-p', 'steer:=true', '-p', 'time_scale:=1000.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    poses = []
    graph.node.create_subscription(Odometry, '/boat/odom', poses.append, 100)
    # It stops before what its sensor finds too late, the planner sails the rest round it,
    # and the boat's last path ends without a stop.
    assert graph.spin_until(lambda: re.search(
        r'path done: (?!.*stopped).*wall clock\)$', boat.log(), re.MULTILINE), 240), \
        boat.log()[-3000:] + planner.log()[-3000:]
    done = re.findall(r'path done: .*', boat.log())
    assert 'replanned the rest (land on the route: ' in planner.log()
    # Each rest says how many shores it sails right round: those the boat has not met yet.
    assert re.search(r'the rest sails right round \d+ shores \(shore_pass\): those the boat '
                     'has not met yet', planner.log()), planner.log()[-3000:]
    # The first path ends in a stop short of land: a step that would bring the hull too near,
    # or, where the guard against land keeps the boat from making way, a stall.  Which comes
    # first follows the wall clock's ticks (the node's boat is not deterministic).
    assert len(done) >= 2 and re.search(
        r'stopped: (the next step would bring its hull within 2 m of land|it made good less '
        r'than [\d.]+ tool widths along the path in [\d.]+ s: the guard against land held it '
        r'back)', done[0]), done[0]
    # The rests start at a cell near the boat: it sails there by a straight leg, as it says.
    assert re.search(r'sailing a new path of \d+ poses, joined by a straight leg of [\d.]+ m '
                     'from where the boat is', boat.log()), boat.log()[-3000:]
    # Of the real lake's cells the planner can reach: the boat is given the planner's hull and
    # margin (100.0 % of 3,126 cells in two runs).  Without the margin it counted the cells the
    # clearance of what it found closes too: 99.0 % and 99.1 % of 3,187, and the test asked
    # for 95 %.
    coverage = float(re.search(r'coverage ([\d.]+)%', done[-1]).group(1))
    assert coverage >= 99.0, done[-1]
    # (An info line may say it counted them till the map server's reference, '{}', came.)
    assert not re.search(r'\[WARN\].*progress counts the cells of the real lake whose '
                         'centre', boat.log())
    # Every pose heard keeps the hull, 2 m either side, off the truth's land (the boat stops
    # at 2 m exactly, to rounding).
    land = LandClearance(truth.water, truth.resolution)
    points = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for m in poses])
    assert len(points) > 100
    distances = land.point_distances(points)
    assert distances.min() >= 2.0 - 1e-9, (points[distances < 2.0][:5], done)
    assert 'Traceback' not in boat.log() + planner.log()
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0

"""Obstacles the map does not show, on real nodes: the boat senses, the planner replans."""

import signal

from conftest import PAPER_LAKE_YAML
from geometry_msgs.msg import PoseStamped
from lake_coverage.maps import load_map, save_map
from lake_coverage.messages import occupancy_grid_to_lake_map
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.obstacles import add_obstacles
from lake_coverage.preparation import default_start, reachable_from
from lake_coverage.synthetic import generate_lake
from nav_msgs.msg import OccupancyGrid
import numpy as np


def test_the_boat_finds_obstacles_the_planner_replans_and_the_truth_is_covered(graph, tmp_path):
    lake = generate_lake(60, 44, 5)
    save_map(lake, tmp_path / 'lake.yaml')
    start = default_start(lake.water)
    truth, obstacles = add_obstacles(lake, 8, 3.0, 4, start)
    save_map(truth, tmp_path / 'truth.yaml')
    truth = load_map(tmp_path / 'truth.yaml')
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'time_scale:=60.0', '-p', 'rate_hz:=50.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    poses = []
    graph.node.create_subscription(PoseStamped, '/boat/pose', poses.append, 100)
    assert graph.spin_until(lambda: 'path done: coverage 100.0%' in boat.log(), 240), \
        boat.log()[-3000:] + planner.log()[-3000:]
    assert 'replanned the rest (land on the route)' in planner.log()
    assert 'the path runs into land' not in boat.log() or 'stopped at' in boat.log()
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


def test_a_planner_killed_while_the_boat_waits_is_waited_for_and_resumes_from_the_boat(
        graph, tmp_path):
    lake, truth, start = lake_and_truth(tmp_path)
    graph.start('map_server', '-p', f'yaml_filename:={tmp_path / "lake.yaml"}')
    planner = graph.start('planner')
    boat = graph.start('boat', '-p', 'time_scale:=60.0', '-p', 'rate_hz:=50.0',
                       '-p', 'blocked_timeout_s:=1.0',
                       '-p', f'truth_map_yaml:={tmp_path / "truth.yaml"}')
    boat.wait_for_log(r'sailing a new path', timeout=120)
    planner.stop(signal.SIGKILL)
    boat.wait_for_log(r'the path runs into land the map does not show', timeout=120)
    boat.wait_for_log(r'no new path came within blocked_timeout_s; still stopped', timeout=30)
    assert 'path done' not in boat.log()
    restarted = graph.start('planner')
    restarted.wait_for_log(r'the boat has sailed and sensed already: planning what is left',
                           timeout=120)
    assert graph.spin_until(lambda: 'path done: coverage 100.0%' in boat.log(), 240), \
        boat.log()[-3000:] + restarted.log()[-3000:]
    assert 'visit counts start afresh' not in boat.log()
    for process in (boat, restarted):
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

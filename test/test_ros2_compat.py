"""The ``ros2`` stand-in of tools/ros2_compat against real node processes."""

import os
import select
import signal
import subprocess
import time

from conftest import PAPER_LAKE_YAML, REPOSITORY
from lake_coverage.messages import route_to_path
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.planning import plan_coverage
from nav_msgs.msg import OccupancyGrid, Path
import pytest
from ros_harness import NodeProcess, ROS2
import yaml

pytestmark = pytest.mark.ros
PARAMS_YAML = REPOSITORY / 'config' / 'params.yaml'


def ros2(graph, *arguments, timeout=60, environment=None):
    return subprocess.run([ROS2, *arguments], capture_output=True, text=True, timeout=timeout,
                          env=environment or graph.environment)


def test_run_passes_arguments_and_returns_the_exit_code(graph):
    result = ros2(graph, 'run', 'lake_coverage', 'lake-coverage', 'plan', 'no/map.yaml')
    assert result.returncode == 2
    assert result.stderr.strip() == ('lake-coverage: error: no/map.yaml: map file does not '
                                     'exist')


def test_run_names_what_it_cannot_find(graph):
    result = ros2(graph, 'run', 'no_such_package', 'x')
    assert result.returncode == 1 and "Package 'no_such_package' not found" in result.stderr
    result = ros2(graph, 'run', 'lake_coverage', 'no_such_executable')
    assert result.returncode == 1 and 'No executable found' in result.stderr


def test_run_sets_ament_prefix_path_when_unset(graph):
    environment = {k: v for k, v in graph.environment.items() if k != 'AMENT_PREFIX_PATH'}
    map_server = NodeProcess([ROS2, 'run', 'lake_coverage', 'map_server'], environment)
    try:
        map_server.wait_for_log(r'serving \S*share/lake_coverage/config/maps/demo_lake\.yaml')
    finally:
        assert map_server.stop(signal.SIGINT) == 0


def test_echo_adapts_to_a_latched_publisher_and_prints_yaml(graph):
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    graph.receive(OccupancyGrid, '/map', LATCHED_QOS)
    result = ros2(graph, 'topic', 'echo', '/map', '--once')
    assert result.returncode == 0, result.stderr
    assert result.stdout.endswith('---\n')
    document = yaml.safe_load(result.stdout.split('---\n')[0])
    assert document['header']['frame_id'] == 'map'
    assert (document['info']['width'], document['info']['height']) == (8, 5)
    assert len(document['data']) == 40 and set(document['data']) == {0, 100}
    truncated = ros2(graph, 'topic', 'echo', '/map', '--once', '--truncate-length', '4')
    assert yaml.safe_load(truncated.stdout.split('---\n')[0])['data'][4:] == ['...']


def test_echo_coverage_path_once(graph, paper_lake):
    publisher = graph.node.create_publisher(Path, '/coverage_path', LATCHED_QOS)
    route = plan_coverage(paper_lake, 'zigzag_turn')
    publisher.publish(route_to_path(route.cells, paper_lake, 'map',
                                    graph.node.get_clock().now().to_msg()))
    result = ros2(graph, 'topic', 'echo', '/coverage_path', '--once')
    document = yaml.safe_load(result.stdout.split('---\n')[0])
    assert len(document['poses']) == 40
    assert document['poses'][0]['pose']['position'] == {'x': 0.5, 'y': 4.5, 'z': 0.0}


def test_lists_and_hz(graph, paper_lake):
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}')
    graph.start('planner')
    boat = graph.start('boat', '-p', 'rate_hz:=10.0', '-p', 'speed_mps:=0.2')
    boat.wait_for_log(r'sailing a new path')
    # The two lists each listen for 3 s, and hz for its rates: run the three side by side.
    commands = (('node', 'list'), ('topic', 'list', '-t'), ('topic', 'hz', '/boat/pose'))
    node_list, topic_list, hz = (
        subprocess.Popen([ROS2, *arguments], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=graph.environment)
        for arguments in commands)
    listed, errors = node_list.communicate(timeout=60)
    assert node_list.returncode == 0, errors
    nodes = listed.splitlines()
    assert {'/map_server', '/planner', '/boat'} <= set(nodes)
    assert not any(name.startswith('/_') for name in nodes)
    topics = topic_list.communicate(timeout=60)[0].splitlines()
    assert '/coverage_path [nav_msgs/msg/Path]' in topics
    assert '/map [nav_msgs/msg/OccupancyGrid]' in topics
    # Each report covers every message since the first, as ros2topic's does. On a busy
    # machine the boat's first message can come late, and the timer's missed ticks at once
    # after it: in a suite run one 0.32 s stall read 12.0 Hz over 20 messages and 11.3 Hz over
    # 30. Judge the reports over at least 40 messages, where such a stall moves the rate by
    # under 10 %.
    reports = []
    lines = []
    deadline = time.monotonic() + 60
    while len([report for report in reports if report[1] >= 40]) < 2:
        ready, _, _ = select.select([hz.stdout], [], [], max(0.0, deadline - time.monotonic()))
        assert ready, f'ros2 topic hz printed no rate over 40 messages within 60 s: {lines}'
        lines.append(hz.stdout.readline())
        if lines[-1].startswith('average rate'):
            reports.append([float(lines[-1].split()[-1]), 0])
        elif 'window:' in lines[-1]:
            reports[-1][1] = int(lines[-1].split()[-1])
    hz.send_signal(signal.SIGINT)
    assert hz.wait(30) == 0
    rates = [rate for rate, window in reports if window >= 40]
    assert all(8.0 < rate < 12.0 for rate in rates), reports
    assert os.path.basename(ROS2) == 'ros2'


def test_echo_names_an_unknown_message_type(graph):
    result = ros2(graph, 'topic', 'echo', '/anything', 'no_such_msgs/msg/Nothing', '--once')
    assert result.returncode == 1
    assert result.stderr.strip() == "The message type 'no_such_msgs/msg/Nothing' is invalid"


def test_param_dump_load_and_describe_as_ros2cli_does(graph, tmp_path):
    # Once the node is up, as the listing test below waits: in a fresh-clone run the dump got
    # no answer in the 5 s it waits, asked of a map_server still starting on a busy machine.
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}').wait_for_log(
        'serving ')
    dumped = ros2(graph, 'param', 'dump', '/map_server')
    assert dumped.returncode == 0, dumped.stderr
    document = yaml.safe_load(dumped.stdout)
    assert dumped.stdout.startswith('/map_server:\n  ros__parameters:\n')
    values = document['/map_server']['ros__parameters']
    assert {name: values[name] for name in ('frame_id', 'max_map_cells', 'topic_name',
                                            'yaml_filename')} == {
        'frame_id': 'map', 'max_map_cells': 25_000_000, 'topic_name': 'map',
        'yaml_filename': str(PAPER_LAKE_YAML)}
    # The dump loads back: a changed frame takes; the read-only topic is refused, by name.
    values['frame_id'] = 'lake'
    edited = tmp_path / 'map_server.yaml'
    edited.write_text(yaml.safe_dump(document))
    loaded = ros2(graph, 'param', 'load', '/map_server', str(edited))
    assert loaded.returncode == 1
    assert 'Set parameter frame_id successful\n' in loaded.stdout
    assert 'Set parameter topic_name failed: Trying to set a read-only parameter: ' \
        'topic_name.\n' in loaded.stderr
    assert graph.get_parameters('map_server', ['frame_id']) == ['lake']
    # The package's own file names nodes without the slash, as --params-file reads them.
    packaged = ros2(graph, 'param', 'load', 'map_server', str(PARAMS_YAML))
    assert 'Set parameter frame_id successful\n' in packaged.stdout, packaged.stderr
    assert graph.get_parameters('map_server', ['frame_id']) == ['map']
    described = ros2(graph, 'param', 'describe', '/map_server', 'max_map_cells', 'nothing')
    assert (described.returncode, described.stderr) == (1, 'Parameter not declared: nothing\n')
    assert described.stdout == (
        'Parameter name: max_map_cells\n'
        '  Type: integer\n'
        '  Description: largest map image accepted (width * height), checked before decoding\n'
        '  Constraints:\n'
        '    Min value: 1\n'
        '    Max value: 1099511627776\n'
        '    Step: 1\n')
    # A parameter the file gives no value is not deleted: refused, and nothing else is set.
    (tmp_path / 'empty.yaml').write_text('/map_server:\n  ros__parameters:\n    frame_id:\n')
    refused = ros2(graph, 'param', 'load', '/map_server', str(tmp_path / 'empty.yaml'))
    assert (refused.returncode, refused.stdout, refused.stderr) == (
        1, '', 'Set parameter frame_id failed: the file gives it no value\n')
    assert graph.get_parameters('map_server', ['frame_id']) == ['map']


def test_a_parameter_file_gives_its_sections_values_or_says_in_one_line_what_is_wrong(
        tmp_path):
    # Read as --params-file reads it: the wildcard first (when asked), then the node's own
    # section with or without the slash; nested names joined with dots.
    from ros2_compat.cli import _parameter_file_values
    good = tmp_path / 'good.yaml'
    good.write_text(yaml.safe_dump({
        '/**': {'ros__parameters': {'use_sim_time': True, 'rate_hz': 5.0}},
        'boat': {'ros__parameters': {'rate_hz': 20.0, 'qos': {'depth': 3}}},
        '/planner': {'ros__parameters': {'planner': 'zigzag'}}}))
    # (safe_dump writes keys sorted: the wildcard's rate_hz first, which the node's replaces.)
    assert _parameter_file_values(good, '/boat', True) == [
        ('rate_hz', 20.0), ('use_sim_time', True), ('qos.depth', 3)]
    assert _parameter_file_values(good, '/boat', False) == [('qos.depth', 3), ('rate_hz', 20.0)]
    for text, error in (
            (None, 'cannot read {}: No such file or directory'),
            ('x: [', '{} is not YAML: line 1, column 5: expected the node content, but found '
             "'<stream end>'"),
            ('- 1\n', '{} is not a parameter file: it holds no mapping of node names'),
            ('/planner:\n  ros__parameters:\n    planner: zigzag\n',
             '{} has no parameters for /boat, only for: /planner'),
            ('/boat:\n  rate_hz: 2.0\n',
             '{}: /boat has no ros__parameters mapping, as ros2 param dump writes one')):
        path = tmp_path / 'file.yaml'
        path.unlink(missing_ok=True)
        if text is not None:
            path.write_text(text)
        with pytest.raises(ValueError) as raised:
            _parameter_file_values(path, '/boat', False)
        assert str(raised.value) == error.format(path)


def test_param_load_says_what_is_wrong_with_the_file_before_ros_starts(
        tmp_path, monkeypatch, capsys):
    # In this process, with rclpy unable to start: the file's error is all that is said.
    import rclpy
    from ros2_compat.cli import main

    def no_ros(*arguments, **keywords):
        raise AssertionError('rclpy.init called before the parameter file was read')
    monkeypatch.setattr(rclpy, 'init', no_ros)
    # main sets AMENT_PREFIX_PATH when it is unset; undone after the test.
    monkeypatch.setenv('AMENT_PREFIX_PATH', os.environ.get('AMENT_PREFIX_PATH', ''))
    missing = tmp_path / 'missing.yaml'
    assert main(['param', 'load', '/boat', str(missing)]) == 1
    assert capsys.readouterr() == ('', f'cannot read {missing}: No such file or directory\n')


def test_param_lists_gets_and_sets_and_says_what_went_wrong(graph):
    # Once the node is up: a fresh-clone run found no node in the 10 s the listing waits at
    # most, started beside a map_server still starting on a busy machine.
    graph.start('map_server', '-p', f'yaml_filename:={PAPER_LAKE_YAML}').wait_for_log(
        'serving ')
    # With no node named, every node's under its name, as ros2cli lists them. It listens for
    # the graph for 3 s or more: beside the other commands.
    every = subprocess.Popen([ROS2, 'param', 'list'], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=graph.environment)
    listed = ros2(graph, 'param', 'list', '/map_server')
    assert listed.returncode == 0, listed.stderr
    assert {'  yaml_filename', '  topic_name', '  frame_id'} <= set(listed.stdout.splitlines())
    assert ros2(graph, 'param', 'get', '/map_server', 'topic_name').stdout == \
        'String value is: map\n'
    # The node's own check refuses a file that is not there, with its reason.
    refused = ros2(graph, 'param', 'set', '/map_server', 'yaml_filename', '/no/such.yaml')
    assert refused.returncode == 1
    assert refused.stderr == 'Setting parameter failed: /no/such.yaml: map file does not exist\n'
    missing = ros2(graph, 'param', 'get', '/map_server', 'no_such_parameter')
    assert (missing.returncode, missing.stderr) == (1, 'Parameter not set.\n')
    nobody = ros2(graph, 'param', 'get', '/no_such_node', 'x', timeout=60)
    assert (nobody.returncode, nobody.stderr) == (1, 'Node not found\n')
    every_out, every_err = every.communicate(timeout=60)
    assert every.returncode == 0, every_err
    assert every_out.startswith('/map_server:\n') and every_out.count(':\n') == 1 and \
        listed.stdout in every_out

"""
The foxglove node as Foxglove sees it: Foxglove's own client (@foxglove/ws-protocol) under Node.

The client subscribes to every channel the node advertises and prints what it receives; the
messages' CDR is decoded here with rclpy and compared with what the test published.
"""

import base64
import json
import os
import re
import shutil
import signal
import subprocess
import time

from conftest import PAPER_LAKE_YAML, REPOSITORY
from lake_coverage.maps import load_map
from lake_coverage.messages import lake_map_to_occupancy_grid, poses_to_path
from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.recording import message_definition
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float32

CLIENT = REPOSITORY / 'test' / 'foxglove_client'
NODE = shutil.which('node')


def start_view(graph, *parameters):
    """Start the foxglove node on a free port; return (process, url)."""
    view = graph.start('foxglove', '-p', 'port:=0', *parameters)
    url = view.wait_for_log(r'serving Foxglove on (ws://127\.0\.0\.1:\d+)', timeout=60)
    return view, url


def start_client(url, seconds, vanish_after=None, parameter_requests=None):
    assert NODE is not None and (CLIENT / 'node_modules' / '@foxglove' / 'ws-protocol').is_dir(), \
        'the Foxglove client needs Node.js and its packages: run make test (npm ci in ' \
        'test/foxglove_client)'
    arguments = [NODE, str(CLIENT / 'client.js'), url, str(seconds)]
    if vanish_after is not None:
        arguments.append(str(vanish_after))
    environment = dict(os.environ)
    if parameter_requests is not None:
        environment['FOXGLOVE_PARAMETER_REQUESTS'] = json.dumps(parameter_requests)
    return subprocess.Popen(arguments, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=environment)


def events(client, timeout=60):
    """Wait for a client to end; return what it printed, one JSON object per line."""
    out, err = client.communicate(timeout=timeout)
    assert client.returncode == 0, err
    return [json.loads(line) for line in out.splitlines()]


def received(client_events, topic, kind):
    """Return the messages of one topic a client received, decoded with rclpy, in order."""
    return [deserialize_message(base64.b64decode(e['data']), kind)
            for e in client_events if e['event'] == 'message' and e['topic'] == topic]


def publish_while(graph, client, publisher, values):
    """Publish Float32 ``values`` one per 50 ms spin while ``client`` runs; return those sent."""
    sent = []
    for value in values:
        if client.poll() is not None:
            break
        publisher.publish(Float32(data=value))
        sent.append(value)
        graph.executor.spin_once(timeout_sec=0.05)
    return sent


def test_foxglove_client_sees_the_channels_and_decodes_what_was_published(graph):
    lake_map = load_map(PAPER_LAKE_YAML)
    map_message = lake_map_to_occupancy_grid(lake_map, 'map', graph.node.get_clock().now()
                                             .to_msg())
    path_message = poses_to_path(np.array([[0.5, 0.5, 0.0], [3.5, 0.5, 1.5]]), 'map',
                                 map_message.header.stamp)
    graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS).publish(map_message)
    graph.node.create_publisher(Path, '/coverage_path', LATCHED_QOS).publish(path_message)
    progress = graph.node.create_publisher(Float32, '/coverage/progress', 10)
    view, url = start_view(graph)
    for topic in ('/map', '/coverage_path', '/coverage/progress'):
        view.wait_for_log(rf'serving {re.escape(topic)} \(', timeout=30)

    first = start_client(url, 5)
    sent = publish_while(graph, first, progress, [i / 100 for i in range(30)])
    # A second client joins while the first is subscribed: both are served.
    second = start_client(url, 2.5)
    sent += publish_while(graph, second, progress, [0.3 + i / 100 for i in range(70)])
    first_events, second_events = events(first), events(second)

    info = next(e['info'] for e in first_events if e['event'] == 'serverInfo')
    assert info['name'] == 'lake_coverage'
    assert next(e['subprotocol'] for e in first_events if e['event'] == 'open') == \
        'foxglove.sdk.v1'
    channels = {e['channel']['topic']: e['channel'] for e in first_events
                if e['event'] == 'advertise'}
    for topic, type_name in (('/map', 'nav_msgs/msg/OccupancyGrid'),
                             ('/coverage_path', 'nav_msgs/msg/Path'),
                             ('/coverage/progress', 'std_msgs/msg/Float32')):
        channel = channels[topic]
        assert (channel['schemaName'], channel['schemaEncoding'], channel['encoding']) == \
            (type_name, 'ros2msg', 'cdr')
        assert channel['schema'] == message_definition(type_name)

    for client_events in (first_events, second_events):
        # The latched map and path, once each: the second client's join sent the first none.
        maps = received(client_events, '/map', OccupancyGrid)
        assert len(maps) == 1
        assert (maps[0].info.width, maps[0].info.height, maps[0].header.frame_id) == \
            (lake_map.width, lake_map.height, 'map')
        assert np.array_equal(np.frombuffer(maps[0].data, np.int8),
                              lake_map.occupancy.ravel().astype(np.int8))
        paths = received(client_events, '/coverage_path', Path)
        assert len(paths) == 1
        assert [(p.pose.position.x, p.pose.position.y) for p in paths[0].poses] == \
            [(0.5, 0.5), (3.5, 0.5)]
    values = [m.data for m in received(first_events, '/coverage/progress', Float32)]
    later = [m.data for m in received(second_events, '/coverage/progress', Float32)]
    assert len(values) >= 20 and len(later) >= 10
    sent32 = [float(np.float32(v)) for v in sent]
    # Each client got the progress in the order sent, without a gap, from when it subscribed.
    for got in (values, later):
        start = sent32.index(got[0])
        assert got == sent32[start:start + len(got)]
    assert later[0] > values[0]
    assert view.alive()
    assert view.stop(signal.SIGINT) == 0
    assert 'Traceback' not in view.log()


def test_a_client_that_vanishes_mid_stream_leaves_the_view_serving(graph):
    progress = graph.node.create_publisher(Float32, '/coverage/progress', 10)
    graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS).publish(
        lake_map_to_occupancy_grid(load_map(PAPER_LAKE_YAML), 'map',
                                   graph.node.get_clock().now().to_msg()))
    view, url = start_view(graph)
    view.wait_for_log(r'serving /coverage/progress \(', timeout=30)
    view.wait_for_log(r'serving /map \(', timeout=30)
    vanishing = start_client(url, 30, vanish_after=5)
    publish_while(graph, vanishing, progress, [i / 1000 for i in range(400)])
    vanished = events(vanishing)
    # It left after its fifth message, mid-stream, without closing the connection.
    assert sum(e['event'] == 'message' for e in vanished) == 5
    assert not any(e['event'] == 'close' for e in vanished)
    later = start_client(url, 1.5)
    publish_while(graph, later, progress, [0.5 + i / 1000 for i in range(100)])
    later_events = events(later)
    assert len(received(later_events, '/map', OccupancyGrid)) == 1
    assert len(received(later_events, '/coverage/progress', Float32)) >= 5
    assert view.alive()
    assert view.stop(signal.SIGINT) == 0
    assert 'Traceback' not in view.log()


def test_foxglove_reads_and_sets_the_nodes_parameters_and_pauses_the_boat(graph):
    boat = graph.start('boat')
    view, url = start_view(graph)
    view.wait_for_log(r"forwarding /boat's parameters, as /boat\.NAME in Foxglove", timeout=30)
    client = start_client(url, 60, parameter_requests=[
        {'get': ['/boat.paused', '/boat.time_scale']},
        # A whole number for a float parameter, as Foxglove's panel sends 2.0.
        {'set': [{'name': '/boat.paused', 'value': True},
                 {'name': '/boat.time_scale', 'value': 2}]},
        {'set': [{'name': '/boat.rate_hz', 'value': 0.1}]},
        {'set': [{'name': '/nobody.speed_mps', 'value': 1.0}]},
        {'get': []}])
    answers = [e for e in events(client) if e['event'] == 'parameterValues']
    replies = {int(e['id']): {p['name']: p['value'] for p in e['parameters']} for e in answers}
    # Floats say so: a whole one reads as an integer on the wire.
    assert [p.get('type') for p in answers[0]['parameters']] == [None, 'float64']
    assert replies[0] == {'/boat.paused': False, '/boat.time_scale': 1.0}
    assert replies[1] == {'/boat.paused': True, '/boat.time_scale': 2.0}
    # Out of the boat's range: refused, and the value it keeps comes back.
    assert replies[2] == {'/boat.rate_hz': 10.0}
    assert replies[3] == {}
    everything = replies[4]
    assert (everything['/boat.paused'], everything['/boat.time_scale'],
            everything['/boat.rate_hz']) == (True, 2.0, 10.0)
    assert everything['/foxglove.port'] == 0 and '/boat.speed_mps' in everything
    boat.wait_for_log(r'paused: the boat will hold where it is, and no boat time will pass')
    log = view.log()
    assert 'Foxglove set /boat.paused to True' in log
    assert 'Foxglove set /boat.time_scale to 2.0' in log
    assert re.search(r'WARN.*/boat refused Foxglove setting rate_hz to 0\.1: .*rate_hz', log), log
    assert re.search(r"WARN.*Foxglove asked to set '/nobody\.speed_mps': no node '/nobody'",
                     log), log
    assert view.stop(signal.SIGINT) == 0
    assert 'Traceback' not in view.log()


def test_a_port_in_use_is_one_clear_error_and_exit_1(graph):
    first, url = start_view(graph)
    port = url.rsplit(':', 1)[1]
    second = graph.start('foxglove', '-p', f'port:={port}')
    assert second.process.wait(30) == 1
    log = second.log()
    errors = [line for line in log.splitlines() if 'ERROR' in line]
    assert len(errors) == 1, log
    assert f'cannot serve Foxglove on 127.0.0.1:{port}: the port is in use' in errors[0]
    assert 'Traceback' not in log
    assert first.alive()


def test_a_bad_topic_pattern_is_one_clear_error_and_exit_1(graph):
    view = graph.start('foxglove', '-p', 'port:=0', '-p', 'topics:=["/map", "(unclosed"]')
    assert view.process.wait(30) == 1
    assert "topics: bad regular expression '(unclosed'" in view.log()
    assert 'Traceback' not in view.log()


def test_under_sim_time_foxglove_plays_the_live_data_on_the_boats_clock(graph):
    # A boat with publish_clock at 100 times real time; the node with use_sim_time, as
    # foxglove_bridge with it: the time capability, the time of /clock, messages logged at it.
    boat = graph.start('boat', '-p', 'publish_clock:=true', '-p', 'time_scale:=100.0')
    view, url = start_view(graph, '-p', 'use_sim_time:=true', '-p', 'topics:=["/clock"]')
    view.wait_for_log(r'serving /clock \(rosgraph_msgs/msg/Clock\)', timeout=30)
    seen = events(start_client(url, 3))
    wall_ns = time.time_ns()
    info, = [event['info'] for event in seen if event['event'] == 'serverInfo']
    assert 'time' in info['capabilities'], info
    times = [int(event['timestamp']) for event in seen if event['event'] == 'time']
    assert len(times) >= 10 and times == sorted(times)
    # Boat time runs 100 times the wall clock's: the client heard at most 3 s of it.
    assert (times[-1] - times[0]) * 1e-9 > 20 * (len(times) - 1) / 10.0
    from rosgraph_msgs.msg import Clock
    clocks = [(received_message, int(event['timestamp'])) for received_message, event in zip(
        received(seen, '/clock', Clock),
        [event for event in seen if event['event'] == 'message' and event['topic'] == '/clock'])]
    assert len(clocks) >= 10
    # Each message is logged at the node's time, that of the clock it has heard: within 1 s
    # of wall clock (100 s of boat time) of the message's own.  A loaded machine holds the
    # node's clock behind the messages it forwards by a few ticks (0.3 s once, in a fresh
    # clone's suite); a tick, the bound until then, was too tight.  Boat time is far ahead of
    # the wall clock by now, so a node logging at the wall clock would still fail.
    lag_ns = 100 * 1.0 * 10 ** 9
    stamps_ns = [message.clock.sec * 10 ** 9 + message.clock.nanosec for message, _ in clocks]
    assert max(stamps_ns) - wall_ns > 2 * lag_ns
    for stamp_ns, (_, logged_ns) in zip(stamps_ns, clocks):
        assert abs(logged_ns - stamp_ns) <= lag_ns
    for process in (view, boat):
        assert process.stop(signal.SIGINT) == 0

"""The boat's recording on real node processes: what it refuses, and failures it outlives."""

import re
import signal

from lake_coverage.nodes.common import LATCHED_QOS
from lake_coverage.recording import read_bag, RecordingError
from nav_msgs.msg import OccupancyGrid
import pytest
from ros_harness import NodeProcess, ROS2
from std_msgs.msg import Float32
from test_nodes import DEMO_LAKE_YAML

# The sliding boat: these tests are of the recording, and it sails the demo lake in a second,
# where the kinematic boat steps for half a minute of a loaded machine's time or more.
FAST_BOAT = ('-p', 'steer:=false', '-p', 'time_scale:=20000.0', '-p', 'speed_mps:=5.0')


def test_a_record_path_that_exists_is_refused_and_left_as_it_was(graph, tmp_path):
    bag = tmp_path / 'run'
    bag.mkdir()
    (bag / 'metadata.yaml').write_text('mine')
    boat = graph.start('boat', '-p', f'record_path:={bag}')
    assert boat.process.wait(30) == 1
    errors = [line for line in boat.log().splitlines() if 'ERROR' in line]
    assert len(errors) == 1 and f'recording directory {bag} already exists' in errors[0]
    assert 'Traceback' not in boat.log()
    assert [p.name for p in bag.iterdir()] == ['metadata.yaml']
    assert (bag / 'metadata.yaml').read_text() == 'mine'


def test_an_unwritable_record_path_is_reported_once_and_the_boat_sails_on(graph, tmp_path):
    (tmp_path / 'a_file').write_text('')
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    graph.start('planner')
    boat = graph.start('boat', *FAST_BOAT, '-p', f'record_path:={tmp_path}/a_file/run')
    boat.wait_for_log(r'path done: coverage 100\.0%', timeout=180)
    stopped = re.findall(r'recording stopped: .*', boat.log())
    assert len(stopped) == 1 and f'cannot create {tmp_path}/a_file/run' in stopped[0]
    assert graph.receive(Float32, '/coverage/progress', 10, lambda m: m.data == 1.0).data == 1.0
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()


def test_a_disk_that_fills_mid_run_stops_the_recording_not_the_boat(graph, tmp_path):
    # ulimit -f makes writes past 400 KiB fail (EFBIG), as a full disk fails them (ENOSPC).
    # The log goes elsewhere: ROS_LOG_DIR and this process's output file are limited too.
    graph.start('map_server', '-p', f'yaml_filename:={DEMO_LAKE_YAML}')
    graph.start('planner')
    bag = tmp_path / 'run'
    environment = dict(graph.environment, ROS_LOG_DIR=str(tmp_path / 'ros_log'))
    boat = NodeProcess(['bash', '-c', 'ulimit -f 400 && exec "$0" "$@"', ROS2, 'run',
                        'lake_coverage', 'boat', '--ros-args', *FAST_BOAT, '-p',
                        f'record_path:={bag}'], environment)
    graph.processes.append(boat)
    boat.wait_for_log(r'path done: coverage 100\.0%', timeout=180)
    stopped = re.findall(r'recording stopped: .*', boat.log())
    assert len(stopped) == 1, boat.log()
    assert f'to {bag}' in stopped[0] and 'File too large' in stopped[0]
    # The boat's other data is whole: its latched visit counts cover the lake.
    counts = graph.receive(OccupancyGrid, '/coverage/visit_counts', LATCHED_QOS)
    assert min(counts.data) == -1 and 0 not in set(counts.data)
    assert boat.stop(signal.SIGINT) == 0
    assert 'Traceback' not in boat.log()
    # The recording stays as the failure left it, unfinished (no metadata.yaml), and says so.
    assert [p.name for p in bag.iterdir()] == ['run.mcap']
    with pytest.raises(RecordingError, match='has no metadata.yaml: .* did not finish'):
        list(read_bag(bag))

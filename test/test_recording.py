"""Recordings as rosbag2 directories, read back by readers that are not the writer's code."""

import math
from pathlib import Path
import signal
import subprocess
import sys
import textwrap

from conftest import PAPER_LAKE_YAML
from lake_coverage.boat_model import BoatModel
from lake_coverage.maps import load_map
from lake_coverage.messages import path_to_poses
from lake_coverage.recording import BagRecorder, message_definition, read_bag, RecordingError
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.simulation import BoatSimulation
from lake_coverage.steering import steer, SteeringBoat
from mcap_ros2.reader import read_ros2_messages
import numpy as np
from PIL import Image
import pytest
from rclpy.serialization import serialize_message
from std_msgs.msg import Float32, String
import yaml

COMMAND = Path(sys.executable).parent / 'lake-coverage'


def mcap_messages(directory):
    """Every message of a rosbag2 MCAP directory, decoded by mcap-ros2-support."""
    files = sorted(Path(directory).glob('*.mcap'))
    assert len(files) == 1, files
    return list(read_ros2_messages(str(files[0])))


def test_a_recording_is_a_rosbag2_directory_that_mcap_reads_back(tmp_path):
    failures = []
    recorder = BagRecorder(tmp_path / 'run', failures.append)
    for index in range(5):
        recorder.write('/coverage/progress', 'std_msgs/msg/Float32',
                       serialize_message(Float32(data=index / 4)), 1_000_000_000 + index)
    recorder.write('/map_geo_reference', 'std_msgs/msg/String',
                   serialize_message(String(data='{}')), 1_000_000_010, latched=True)
    recorder.close()
    recorder.close()
    assert failures == []
    assert recorder.counts == {'/coverage/progress': 5, '/map_geo_reference': 1}

    decoded = [(m.channel.topic, m.schema.name, m.log_time_ns, m.ros_msg.data)
               for m in mcap_messages(tmp_path / 'run')]
    assert decoded == [('/coverage/progress', 'std_msgs/msg/Float32', 1_000_000_000 + i, i / 4)
                       for i in range(5)] + \
        [('/map_geo_reference', 'std_msgs/msg/String', 1_000_000_010, '{}')]

    info = yaml.safe_load((tmp_path / 'run' / 'metadata.yaml').read_text())
    info = info['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == 'mcap'
    assert info['message_count'] == 6
    topics = {t['topic_metadata']['name']: t for t in info['topics_with_message_count']}
    assert topics['/coverage/progress']['message_count'] == 5
    qos = {name: topic['topic_metadata']['offered_qos_profiles'][0]['durability']
           for name, topic in topics.items()}
    assert qos == {'/coverage/progress': 'volatile', '/map_geo_reference': 'transient_local'}
    assert [topic for topic, *_ in read_bag(tmp_path / 'run')] == \
        ['/coverage/progress'] * 5 + ['/map_geo_reference']


@pytest.mark.parametrize('existing', ['empty directory', 'directory with a file', 'file'])
def test_a_recording_never_overwrites_what_exists(tmp_path, existing):
    target = tmp_path / 'run'
    if existing == 'file':
        target.write_text('mine')
    else:
        target.mkdir()
        if existing == 'directory with a file':
            (target / 'metadata.yaml').write_text('mine')
    with pytest.raises(RecordingError, match='run already exists; a recording never overwrites'):
        BagRecorder(target)
    if existing == 'file':
        assert target.read_text() == 'mine'
    else:
        assert [p.name for p in target.iterdir()] == \
            (['metadata.yaml'] if existing == 'directory with a file' else [])


def test_an_unwritable_path_is_reported_once_and_nothing_raises(tmp_path):
    (tmp_path / 'a_file').write_text('')
    failures = []
    recorder = BagRecorder(tmp_path / 'a_file' / 'run', failures.append)
    for _ in range(3):
        assert not recorder.write('/coverage/progress', 'std_msgs/msg/Float32',
                                  serialize_message(Float32(data=1.0)), 1)
    recorder.close()
    assert len(failures) == 1
    assert failures[0].startswith(f'recording stopped: cannot create {tmp_path}/a_file/run')
    assert recorder.counts == {}


def test_a_full_disk_is_reported_once_and_the_writer_carries_on(tmp_path):
    # A file size limit makes writes fail with EFBIG, as a full disk fails them with ENOSPC;
    # CPython ignores SIGXFSZ, so the write call reports the error instead of killing us.
    script = textwrap.dedent(f"""
        import resource
        from lake_coverage.recording import BagRecorder
        resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))
        failures = []
        recorder = BagRecorder({str(tmp_path / 'run')!r}, failures.append)
        written = sum(recorder.write('/blob', 'std_msgs/msg/String',
                                     b'\\x00\\x01\\x00\\x00' + (4000).to_bytes(4, 'little')
                                     + b'x' * 3999 + b'\\x00', index)
                      for index in range(2000))
        recorder.close()
        print(len(failures), written, recorder.counts.get('/blob', 0))
        print(failures[0] if failures else '')
        print('still running')
    """)
    result = subprocess.run([sys.executable, '-c', script], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 0, result.stderr
    counts, reason, alive = result.stdout.splitlines()
    reported, written, counted = map(int, counts.split())
    assert reported == 1
    assert 0 < written == counted < 2000
    assert 'File too large' in reason and '/blob' in reason
    assert alive == 'still running'


def test_a_topic_of_an_unknown_type_is_reported_once_and_others_recorded(tmp_path):
    failures = []
    recorder = BagRecorder(tmp_path / 'run', failures.append)
    for _ in range(3):
        recorder.write('/custom', 'my_msgs/msg/Thing', b'', 1)
    recorder.write('/coverage/progress', 'std_msgs/msg/Float32',
                   serialize_message(Float32(data=0.5)), 2)
    recorder.close()
    assert failures == ['not recording /custom: no definition of my_msgs/msg/Thing']
    assert [m.channel.topic for m in mcap_messages(tmp_path / 'run')] == ['/coverage/progress']


def test_message_definitions_are_the_ros2msg_text_foxglove_and_mcap_read():
    definition = message_definition('nav_msgs/msg/Path')
    assert definition.splitlines()[:2] == ['std_msgs/Header header',
                                           'geometry_msgs/PoseStamped[] poses']
    assert '\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w' in \
        definition
    assert message_definition('my_msgs/msg/Thing') is None


def test_read_bag_names_what_is_not_a_recording(tmp_path):
    with pytest.raises(RecordingError, match='is not a directory'):
        list(read_bag(tmp_path / 'missing'))
    (tmp_path / 'unfinished').mkdir()
    with pytest.raises(RecordingError, match='has no metadata.yaml'):
        list(read_bag(tmp_path / 'unfinished'))


def test_plan_bag_records_the_run_and_replay_redraws_it(tmp_path):
    bag, png = tmp_path / 'run', tmp_path / 'replayed.png'
    result = subprocess.run([str(COMMAND), 'plan', str(PAPER_LAKE_YAML), '--planner', 'zigzag',
                             '--bag', str(bag)], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    messages = mcap_messages(bag)
    topics = [m.channel.topic for m in messages]
    # It says which boat it recorded: not the one the nodes sail by default.
    assert (f'recorded {len(messages)} messages on 7 topics to {bag}: the sliding boat along '
            'the path (--steer records the kinematic boat, as the boat node sails by '
            'default)\n') in result.stdout
    assert {topic: topics.count(topic) for topic in ('/map', '/coverage_grid',
                                                     '/coverage_path')} == \
        {'/map': 1, '/coverage_grid': 1, '/coverage_path': 1}
    assert topics.count('/boat/pose') == topics.count('/coverage/progress') > 10

    # The path is the sailed one, as the planner publishes it by default, with its headings.
    lake_map = load_map(PAPER_LAKE_YAML)
    plan = plan_and_sail(lake_map, None, 'zigzag', lambda grid_map: None)
    path, = [m.ros_msg for m in messages if m.channel.topic == '/coverage_path']
    assert np.allclose(path_to_poses(path), plan.sailed.poses)
    # The last visit counts are those of a boat that sails the published path to its end.
    boat = BoatSimulation(plan.route.grid.lake_map)
    boat.start_path(plan.sailed.poses[:, :2])
    boat.advance(float('inf'), 1.0)
    last_counts = [m.ros_msg for m in messages if m.channel.topic == '/coverage/visit_counts'][-1]
    counts = np.array(last_counts.data, dtype=np.int64).reshape(lake_map.height, lake_map.width)
    assert np.array_equal(counts, np.where(lake_map.water, boat.visit_counts, -1))
    progress = [m.ros_msg.data for m in messages if m.channel.topic == '/coverage/progress']
    assert progress[-1] == 1.0 and progress == sorted(progress)

    replay = subprocess.run([str(COMMAND), 'replay', str(bag), '--png', str(png)],
                            capture_output=True, text=True, timeout=120)
    assert replay.returncode == 0, replay.stderr
    assert f'/boat/pose                       {topics.count("/boat/pose"):>7} messages' in \
        replay.stdout
    assert f'coverage 100.0%, repetition {boat.repetition_rate():.1%}' in replay.stdout
    assert Image.open(png).size[0] > 300

    again = subprocess.run([str(COMMAND), 'plan', str(PAPER_LAKE_YAML), '--bag', str(bag)],
                           capture_output=True, text=True, timeout=120)
    assert again.returncode == 2
    assert 'already exists; a recording never overwrites' in again.stderr
    assert topics == [m.channel.topic for m in mcap_messages(bag)]


def test_plan_steer_bag_records_the_kinematic_boat_whose_figures_it_prints(tmp_path):
    bag = tmp_path / 'steered'
    result = subprocess.run([str(COMMAND), 'plan', str(PAPER_LAKE_YAML), '--steer', '--current',
                             '0.2', '0', '--bag', str(bag)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    messages = mcap_messages(bag)
    by_topic = {}
    for message in messages:
        by_topic.setdefault(message.channel.topic, []).append(message)
    assert f'recorded {len(messages)} messages on 9 topics to {bag}' in result.stdout

    # The run recorded is the one steered in-process with the same plan, and printed.
    lake_map = load_map(PAPER_LAKE_YAML)
    model = BoatModel(current_mps=0.2)
    plan = plan_and_sail(lake_map, None, 'cell_boustrophedon', lambda grid_map: None,
                         model=model)
    path, = [m.ros_msg for m in by_topic['/coverage_path']]
    assert np.allclose(path_to_poses(path), plan.sailed.poses)
    report = steer(plan.route, lake_map, plan.sailed, (0.2, 0.0))
    assert report.finished and report.coverage == 1.0
    assert f'steered time       {report.time_s:,.1f} s' in result.stdout
    assert f'max {report.max_cross_track_m:.3f} m, RMS {report.rms_cross_track_m:.3f} m' in \
        result.stdout
    grid = plan.route.grid.lake_map
    counts = np.array(by_topic['/coverage/visit_counts'][-1].ros_msg.data,
                      dtype=np.int64).reshape(grid.height, grid.width)
    boat = SteeringBoat(grid, lake_map, plan.sailed.model, 1.0, 1.0, (0.2, 0.0))
    boat.start_path(plan.sailed.poses)
    assert boat.advance(math.inf) and boat.time_s == report.time_s
    assert np.array_equal(counts, np.where(grid.water, boat.visit_counts, -1))
    assert by_topic['/coverage/progress'][-1].ros_msg.data == 1.0
    assert by_topic['/coverage/repetition_rate'][-1].ros_msg.data == \
        pytest.approx(report.repetition_rate, abs=1e-6)

    # One sample a second of boat time, stamped with it: pose, odometry and cross-track error
    # together, from the first pose to where the boat ended, at rest.
    samples = [by_topic[topic] for topic in ('/boat/pose', '/boat/odom',
                                             '/boat/cross_track_error', '/coverage/progress')]
    assert len({len(sample) for sample in samples}) == 1
    assert len(samples[0]) == math.ceil(report.time_s) + 1
    stamps = np.array([m.log_time_ns for m in samples[0]])
    assert all(np.array_equal(stamps, [m.log_time_ns for m in sample]) for sample in samples)
    assert (stamps[-1] - stamps[0]) / 1e9 == pytest.approx(report.time_s, abs=1e-6)
    first, last = samples[1][0].ros_msg, samples[1][-1].ros_msg
    assert (first.pose.pose.position.x, first.pose.pose.position.y) == \
        pytest.approx(tuple(plan.sailed.poses[0, :2]))
    assert (last.pose.pose.position.x, last.pose.pose.position.y) == pytest.approx(boat.pose()[:2])
    assert (last.twist.twist.linear.x, last.twist.twist.angular.z) == (0.0, 0.0)
    speeds = [math.hypot(m.ros_msg.twist.twist.linear.x, m.ros_msg.twist.twist.linear.y)
              for m in samples[1]]
    # Over the ground: at most cruise speed through the water plus the current.
    assert 0.0 < max(speeds) <= 1.5 + 0.2 + 1e-9
    errors = [abs(m.ros_msg.data) for m in samples[2]]
    assert max(errors) <= report.max_cross_track_m + 1e-6


def test_replay_of_what_is_not_a_recording_is_one_line_and_exit_2(tmp_path):
    (tmp_path / 'empty').mkdir()
    result = subprocess.run([str(COMMAND), 'replay', str(tmp_path / 'empty'), '--png',
                             str(tmp_path / 'out.png')], capture_output=True, text=True,
                            timeout=120)
    assert result.returncode == 2
    assert result.stderr == f'lake-coverage: error: {tmp_path}/empty has no metadata.yaml: ' \
        'not a rosbag2 recording, or one that did not finish\n'
    assert not (tmp_path / 'out.png').exists()


def test_a_signal_inside_a_deferred_section_takes_effect_after_it():
    from lake_coverage.nodes import common
    steps = []
    with pytest.raises(KeyboardInterrupt):
        with common.interrupts_deferred():
            with common.interrupts_deferred():
                common._interrupt(signal.SIGINT, None)
                steps.append('inner write finished')
            steps.append('outer write finished')
    assert steps == ['inner write finished', 'outer write finished']
    # Outside a deferred section a signal stops the node at once.
    with pytest.raises(KeyboardInterrupt):
        common._interrupt(signal.SIGINT, None)


def test_a_signal_while_a_node_publishes_a_recorded_message_comes_after_its_record(tmp_path):
    # Ctrl-C between the publish and the write once left the demo's boat a /boat/pose it had
    # published and not recorded (342/343 in its log).
    from lake_coverage.nodes import common
    from lake_coverage.nodes.recording import NodeRecording, RecordedPublisher

    class Publisher:
        topic_name = '/coverage/progress'

        def publish(self, message):
            common._interrupt(signal.SIGINT, None)  # the signal, as the message goes out

    # The recording without its node: its clock and what it was offered.
    recording = NodeRecording.__new__(NodeRecording)
    recording.now_ns, recording.offered = (lambda: 1_000_000_000), {}
    recording.recorder = BagRecorder(tmp_path / 'bag', on_failure=pytest.fail)
    with pytest.raises(KeyboardInterrupt):
        RecordedPublisher(Publisher(), recording, False).publish(Float32(data=0.5))
    recording.recorder.close()
    assert recording.offered == recording.recorder.counts == {'/coverage/progress': 1}
    (topic, _, message), = [(m.channel.topic, m.log_time, m.ros_msg) for m in
                            read_ros2_messages(str(tmp_path / 'bag' / 'bag.mcap'))]
    assert (topic, message.data) == ('/coverage/progress', 0.5)

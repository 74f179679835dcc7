"""The packaged parameter file and RViz config name every parameter and topic there is."""

import json
import random

from conftest import REPOSITORY
import pytest
import yaml

pytestmark = pytest.mark.ros

CONFIG = REPOSITORY / 'config'


def declared_parameters(node_class, *parameters):
    import rclpy
    arguments = ['--ros-args'] + [item for p in parameters for item in ('-p', p)]
    rclpy.init(args=arguments, domain_id=random.SystemRandom().randint(101, 160))
    try:
        node = node_class()
        names = set(node._parameters) - {'use_sim_time', 'start_type_description_service'}
        node.destroy_node()
        return names
    finally:
        rclpy.try_shutdown()


def test_params_file_holds_every_parameter_of_every_node():
    from lake_coverage.nodes.boat import Boat
    from lake_coverage.nodes.foxglove import FoxgloveView
    from lake_coverage.nodes.map_server import MapServer
    from lake_coverage.nodes.planner import Planner
    document = yaml.safe_load((CONFIG / 'params.yaml').read_text())
    assert set(document) == {'map_server', 'planner', 'boat', 'foxglove'}
    # The live view serves on any free port here: 8765 may be taken by a demo.
    for node_class, parameters in ((MapServer, ()), (Planner, ()), (Boat, ()),
                                   (FoxgloveView, ('port:=0',))):
        listed = set(document[node_class.NODE_NAME]['ros__parameters'])
        assert listed == declared_parameters(node_class, *parameters), node_class.NODE_NAME


def test_rviz_config_shows_map_path_visit_counts_and_boat():
    document = yaml.safe_load((CONFIG / 'lake_coverage.rviz').read_text())
    topics = {display['Topic']['Value'] for display in
              document['Visualization Manager']['Displays']}
    assert {'/map', '/coverage_path', '/coverage_grid', '/coverage/visit_counts',
            '/boat/pose'} <= topics


def test_foxglove_layout_is_what_the_sdk_writes_and_shows_the_nodes_topics():
    import sys
    sys.path.insert(0, str(REPOSITORY / 'tools'))
    import foxglove_layout
    assert (CONFIG / 'lake_coverage.foxglove.json').read_text() == foxglove_layout.layout_json()
    document = json.loads((CONFIG / 'lake_coverage.foxglove.json').read_text())
    scene, plots = document['content']['items']
    assert scene['content']['panelType'] == 'ThreeDee'
    assert scene['content']['config']['followTf'] == 'map'
    assert set(scene['content']['config']['topics']) == {
        '/map', '/coverage_grid', '/coverage/observed_map', '/coverage/visit_counts',
        '/coverage_path', '/boat/pose', '/boat/odom'}
    paths = {series['value'] for panel in plots['content']['items']
             for series in panel['content']['config']['paths']}
    assert paths == {'/coverage/progress.data', '/coverage/repetition_rate.data',
                     '/boat/cross_track_error.data'}
    # Each topic is one the nodes publish, with the type its panel draws.
    published = published_topics()
    for topic in scene['content']['config']['topics']:
        assert topic in published, topic
    for path in paths:
        assert published[path.removesuffix('.data')] == 'std_msgs/msg/Float32', path


def published_topics():
    """Every topic the package's nodes publish, with its type: from the nodes themselves."""
    import rclpy
    from lake_coverage.messages import message_type_name
    from lake_coverage.nodes.boat import Boat
    from lake_coverage.nodes.map_server import MapServer
    from lake_coverage.nodes.planner import Planner
    rclpy.init(args=['--ros-args', '-p', 'steer:=true'],
               domain_id=random.SystemRandom().randint(101, 160))
    try:
        topics = {}
        for node_class in (MapServer, Planner, Boat):
            node = node_class()
            for publisher in node.publishers:
                topics[publisher.topic_name] = publisher.msg_type
            node.destroy_node()
        return {topic: message_type_name(kind) for topic, kind in topics.items()}
    finally:
        rclpy.try_shutdown()

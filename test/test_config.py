"""The packaged parameter file and RViz config name every parameter and topic there is."""

import json
import math
import random

from conftest import REPOSITORY
import pytest
import yaml

pytestmark = pytest.mark.ros

CONFIG = REPOSITORY / 'config'


def declared_parameters(node_class, *parameters):
    """Return the parameters ``node_class`` declares, each with the default it declares."""
    import rclpy
    from rclpy.node import Node
    defaults = {}
    declare = Node.declare_parameter

    def recording_declare(node, name, value=None, *rest, **options):
        defaults[name] = value
        return declare(node, name, value, *rest, **options)

    arguments = ['--ros-args'] + [item for p in parameters for item in ('-p', p)]
    rclpy.init(args=arguments, domain_id=random.SystemRandom().randint(101, 160))
    try:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(Node, 'declare_parameter', recording_declare)
            node = node_class()
        node.destroy_node()
        # rclpy's own, declared by every node.
        return {name: value for name, value in defaults.items()
                if name not in {'use_sim_time', 'start_type_description_service'}}
    finally:
        rclpy.try_shutdown()


def same_value(listed, declared):
    """Tell whether a value of the file is a node's own (.nan is .nan, a list a sequence)."""
    if isinstance(listed, float) and math.isnan(listed):
        return isinstance(declared, float) and math.isnan(declared)
    if isinstance(listed, list):
        return list(declared) == listed
    return type(listed) is type(declared) and listed == declared


def test_params_file_holds_every_parameter_of_every_node_with_its_default_and_the_boat_once():
    from lake_coverage.nodes.boat import Boat
    from lake_coverage.nodes.foxglove import FoxgloveView
    from lake_coverage.nodes.map_server import default_map_path, MapServer
    from lake_coverage.nodes.planner import Planner
    document = yaml.safe_load((CONFIG / 'params.yaml').read_text())
    assert set(document) == {'/**', 'map_server', 'planner', 'boat', 'foxglove'}
    # The boat the planner plans for and the boat node sails, given once for both.
    shared = document['/**']['ros__parameters']
    assert set(shared) == {'hull_width_m', 'safety_margin_m', 'speed_mps', 'turn_radius_m',
                           'yaw_rate_dps', 'can_pivot'}
    # The live view serves on any free port here: 8765 may be taken by a demo.
    for node_class, parameters in ((MapServer, ()), (Planner, ()), (Boat, ()),
                                   (FoxgloveView, ('port:=0',))):
        own = document[node_class.NODE_NAME]['ros__parameters']
        declared = declared_parameters(node_class, *parameters)
        assert not set(own) & set(shared), node_class.NODE_NAME
        reads = set(shared) & set(declared)
        assert reads == (set(shared) if node_class in (Planner, Boat) else set()), \
            node_class.NODE_NAME
        listed = {**{name: shared[name] for name in reads}, **own}
        assert set(listed) == set(declared), node_class.NODE_NAME
        given = {parameter.split(':=')[0] for parameter in parameters}
        for name, value in listed.items():
            if (node_class, name, value) == (MapServer, 'yaml_filename', ''):
                # The file's "" is the packaged demo lake, the path the node declares.
                assert declared[name] == default_map_path()
            elif name not in given:
                assert same_value(value, declared[name]), (node_class.NODE_NAME, name, value,
                                                           declared[name])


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

"""The packaged parameter file and RViz config name every parameter and topic there is."""

import random

from conftest import REPOSITORY
import pytest
import yaml

pytestmark = pytest.mark.ros

CONFIG = REPOSITORY / 'config'


def declared_parameters(node_class):
    import rclpy
    rclpy.init(domain_id=random.SystemRandom().randint(101, 160))
    try:
        node = node_class()
        names = set(node._parameters) - {'use_sim_time', 'start_type_description_service'}
        node.destroy_node()
        return names
    finally:
        rclpy.try_shutdown()


def test_params_file_holds_every_parameter_of_every_node():
    from lake_coverage.nodes.boat import Boat
    from lake_coverage.nodes.map_server import MapServer
    from lake_coverage.nodes.planner import Planner
    document = yaml.safe_load((CONFIG / 'params.yaml').read_text())
    assert set(document) == {'map_server', 'planner', 'boat'}
    for node_class in (MapServer, Planner, Boat):
        listed = set(document[node_class.NODE_NAME]['ros__parameters'])
        assert listed == declared_parameters(node_class), node_class.NODE_NAME


def test_rviz_config_shows_map_path_visit_counts_and_boat():
    document = yaml.safe_load((CONFIG / 'lake_coverage.rviz').read_text())
    topics = {display['Topic']['Value'] for display in
              document['Visualization Manager']['Displays']}
    assert {'/map', '/coverage_path', '/coverage_grid', '/coverage/visit_counts',
            '/boat/pose'} <= topics

"""The nodes on a real lake placed on the Earth: datum, GeoJSON route and GPS fixes on ROS."""

import json
import signal

from conftest import PAPER_LAKE_YAML, REPOSITORY
from lake_coverage.geo import geo_message, load_geo_reference, parse_geo_message
from lake_coverage.maps import load_map
from lake_coverage.messages import lake_map_to_occupancy_grid, path_to_points
from lake_coverage.missions import distinct_points
from lake_coverage.nodes.common import LATCHED_QOS
from nav_msgs.msg import OccupancyGrid, Path
import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import NavSatFix
import shapely
from std_msgs.msg import String
from test_cli import run
from test_geo_cli import SHIPPED_SHORELINE

pytestmark = pytest.mark.ros

LAKE_YAML = REPOSITORY / 'config' / 'maps' / 'labrador_lake.yaml'
# Half the hull plus the margin: what the path keeps from the shore.
CLEARANCE_M = 15.0


def test_a_geo_map_gives_the_datum_a_geojson_route_and_gps_fixes(graph):
    graph.start('map_server', '-p', f'yaml_filename:={LAKE_YAML}')
    planner = graph.start('planner', '-p', 'tool_width_m:=30.0', '-p', 'hull_width_m:=20.0',
                          '-p', 'safety_margin_m:=5.0', '-p', 'path_mode:=sailed')
    graph.start('boat', '-p', 'time_scale:=2000.0')
    geo = parse_geo_message(graph.receive(String, '/map_geo_reference', LATCHED_QOS).data)
    assert geo.reference.crs == 'EPSG:32620'
    assert geo.matches(load_map(LAKE_YAML)) and geo.shoreline is not None
    planner.wait_for_log(r'published /datum .* the surveyed shoreline', timeout=120)
    # Once, with the shoreline, whichever of the map and its reference the planner heard first.
    planner.wait_for_log(r'planned cell_boustrophedon')
    assert planner.log().count('planned cell_boustrophedon') == 1, planner.log()
    datum = graph.receive(NavSatFix, '/datum', LATCHED_QOS)
    assert (datum.latitude, datum.longitude) == pytest.approx(geo.reference.datum, abs=1e-9)
    assert datum.header.frame_id == 'map'
    path = graph.receive(Path, '/coverage_path', LATCHED_QOS)
    document = json.loads(graph.receive(String, '/coverage_path_geo', LATCHED_QOS).data)
    line = document['features'][0]
    assert line['geometry']['type'] == 'LineString'
    assert line['properties']['crs'] == 'EPSG:32620'
    points = geo.reference.from_lonlat(np.array(line['geometry']['coordinates']))
    # The GeoJSON is the published path, to within a centimetre.
    np.testing.assert_allclose(points, distinct_points(path_to_points(path)), atol=0.01)
    water = shapely.transform(geo.shoreline, geo.reference.from_lonlat)
    route = shapely.LineString(points)
    assert shapely.covered_by(route, water)
    assert shapely.distance(route, water.boundary) >= CLEARANCE_M - 1e-6
    fix = graph.receive(NavSatFix, '/boat/fix', 10, timeout=60)
    (x, y), = geo.reference.from_lonlat([[fix.longitude, fix.latitude]])
    assert shapely.contains_xy(water, x, y)
    assert fix.status.status == fix.status.STATUS_FIX


@pytest.fixture(scope='module')
def coarse_lake(tmp_path_factory):
    """Return the YAML of the shipped lake imported at 25 m: planned and sailed in seconds."""
    lake_yaml = tmp_path_factory.mktemp('coarse') / 'lake.yaml'
    assert run('import', SHIPPED_SHORELINE, '--resolution', 25, '-o', lake_yaml).returncode == 0
    return lake_yaml


#: The boat for the coarse lake, as the nodes' ROS arguments.
COARSE_BOAT = ('-p', 'hull_width_m:=30.0', '-p', 'safety_margin_m:=10.0')


def test_a_bad_geo_reference_is_logged_and_the_last_path_kept(graph, coarse_lake):
    graph.start('map_server', '-p', f'yaml_filename:={coarse_lake}')
    planner = graph.start('planner', '-p', 'tool_width_m:=50.0', *COARSE_BOAT)
    planner.wait_for_log(r'published /datum', timeout=120)
    publisher = graph.node.create_publisher(String, '/map_geo_reference', LATCHED_QOS)
    publisher.publish(String(data='{"format": "lake_coverage geo reference 1", "crs": 5}'))
    planner.wait_for_log(r'ignored /map_geo_reference: geo reference message: ', timeout=30)
    assert planner.alive()
    assert graph.receive(String, '/coverage_path_geo', LATCHED_QOS).data.startswith('{"type"')
    # A map without a reference: the latched datum and route say so, not the last lake's.
    results = graph.set_parameters('map_server', [Parameter('yaml_filename', value=str(
        REPOSITORY / 'config' / 'maps' / 'demo_lake.yaml'))])
    assert results[0].successful
    planner.wait_for_log(r'no geographic reference: /datum is NO_FIX', timeout=120)
    assert graph.receive(String, '/coverage_path_geo', LATCHED_QOS,
                         condition=lambda message: message.data == '{}').data == '{}'
    datum = graph.receive(NavSatFix, '/datum', LATCHED_QOS)
    assert datum.status.status == datum.status.STATUS_NO_FIX


def test_a_map_heard_before_its_reference_waits_for_it_and_is_planned_once(graph, coarse_lake):
    # Topics are not ordered across each other: map_server sends the reference first, but the
    # planner may hear the map first.  Planned at once, that path would not keep clear of the
    # surveyed shoreline, and a boat would set off on it.
    lake_map = load_map(coarse_lake)
    geo_publisher = graph.node.create_publisher(String, '/map_geo_reference', LATCHED_QOS)
    map_publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    planner = graph.start('planner', '-p', 'tool_width_m:=50.0', *COARSE_BOAT)
    assert graph.spin_until(lambda: map_publisher.get_subscription_count() > 0
                            and geo_publisher.get_subscription_count() > 0, 30)
    map_publisher.publish(lake_map_to_occupancy_grid(lake_map, 'map',
                                                     graph.node.get_clock().now().to_msg()))
    planner.wait_for_log(r'got /map before its /map_geo_reference: waiting up to 2 s for it, '
                         'to plan with its shoreline')
    geo_publisher.publish(String(data=geo_message(load_geo_reference(coarse_lake), lake_map)))
    planner.wait_for_log(r'published /datum .* the surveyed shoreline', timeout=120)
    planner.wait_for_log(r'planned cell_boustrophedon')
    assert planner.log().count('planned cell_boustrophedon') == 1, planner.log()
    assert '[WARN]' not in planner.log()
    assert planner.stop(signal.SIGINT) == 0


def test_a_map_whose_reference_does_not_come_is_planned_without_it_and_says_so(
        graph, coarse_lake):
    lake_map = load_map(coarse_lake)
    geo_publisher = graph.node.create_publisher(String, '/map_geo_reference', LATCHED_QOS)
    map_publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    # Under sim time with no /clock yet, too: the wait is on the steady clock.
    planner = graph.start('planner', '-p', 'tool_width_m:=50.0', *COARSE_BOAT,
                          '-p', 'use_sim_time:=true')
    assert graph.spin_until(lambda: map_publisher.get_subscription_count() > 0
                            and geo_publisher.get_subscription_count() > 0, 30)
    map_publisher.publish(lake_map_to_occupancy_grid(lake_map, 'map',
                                                     graph.node.get_clock().now().to_msg()))
    planner.wait_for_log(r'\[WARN\].*no /map_geo_reference came within 2 s of /map, though a '
                         r'node publishes that topic: planning without it \(one that comes '
                         r'later is planned with\)')
    planner.wait_for_log(r'planned cell_boustrophedon', timeout=120)
    # It comes after all: the map is planned again, with the shoreline.
    geo_publisher.publish(String(data=geo_message(load_geo_reference(coarse_lake), lake_map)))
    planner.wait_for_log(r'published /datum .* the surveyed shoreline', timeout=120)
    # The planner logs the datum before the plan's figures: wait for the second plan's.
    planner.wait_for_log(r'planned cell_boustrophedon', count=2)
    assert planner.log().count('planned cell_boustrophedon') == 2, planner.log()
    assert planner.stop(signal.SIGINT) == 0


def test_a_map_with_no_node_sending_a_reference_is_planned_at_once(graph):
    # As from Nav2's map_server, which has no /map_geo_reference.
    map_publisher = graph.node.create_publisher(OccupancyGrid, '/map', LATCHED_QOS)
    planner = graph.start('planner')
    map_publisher.publish(lake_map_to_occupancy_grid(load_map(PAPER_LAKE_YAML), 'map',
                                                     graph.node.get_clock().now().to_msg()))
    planner.wait_for_log(r'planned cell_boustrophedon', timeout=120)
    assert 'waiting up to' not in planner.log() and '[WARN]' not in planner.log()
    assert planner.stop(signal.SIGINT) == 0


def test_a_boat_given_the_planners_grid_before_the_reference_counts_its_cells_once_it_comes(
        graph, coarse_lake):
    # The boat senses the lake (the map itself as the truth) and counts progress on the cells
    # the planner can reach: the planner lays its grid with the surveyed shoreline, which this
    # boat hears on a topic of its own, after the grid.  It warned at once that the grid was
    # another boat's.
    lake_yaml = coarse_lake
    lake_map = load_map(lake_yaml)
    message = String(data=geo_message(load_geo_reference(lake_yaml), lake_map))
    boat_geo = graph.node.create_publisher(String, '/boat_geo_reference', LATCHED_QOS)
    boat = graph.start('boat', *COARSE_BOAT, '-p', 'time_scale:=5000.0',
                       '-p', f'truth_map_yaml:={lake_yaml}',
                       '-r', 'map_geo_reference:=/boat_geo_reference')
    # The boat knows a node publishes its reference before the grid comes: it waits for it.
    # (Not knowing, it warns at once, and again when the reference comes if still wrong.)
    assert graph.spin_until(lambda: boat_geo.get_subscription_count() > 0, 30)
    graph.start('map_server', '-p', f'yaml_filename:={lake_yaml}')
    planner = graph.start('planner', '-p', 'tool_width_m:=50.0', *COARSE_BOAT)
    planner.wait_for_log(r'published /datum .* the surveyed shoreline', timeout=120)
    planner.wait_for_log(r'planned cell_boustrophedon')
    boat.wait_for_log(r'progress counts the cells of the real lake whose centre is water until '
                      r"/map_geo_reference comes: the coverage grid is not this boat's without it",
                      timeout=60)
    boat_geo.publish(message)
    boat.wait_for_log(r'progress counts the cells of the real lake the planner can reach, now '
                      'that /map_geo_reference has come')
    assert '[WARN]' not in boat.log()
    for process in (boat, planner):
        assert process.stop(signal.SIGINT) == 0

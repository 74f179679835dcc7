"""The nodes on a real lake placed on the Earth: datum, GeoJSON route and GPS fixes on ROS."""

import json

from conftest import REPOSITORY
from lake_coverage.geo import parse_geo_message
from lake_coverage.maps import load_map
from lake_coverage.messages import path_to_points
from lake_coverage.missions import distinct_points
from lake_coverage.nodes.common import LATCHED_QOS
from nav_msgs.msg import Path
import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import NavSatFix
import shapely
from std_msgs.msg import String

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


def test_a_bad_geo_reference_is_logged_and_the_last_path_kept(graph):
    graph.start('map_server', '-p', f'yaml_filename:={LAKE_YAML}')
    planner = graph.start('planner', '-p', 'tool_width_m:=40.0', '-p', 'hull_width_m:=20.0')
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

"""
``lake-coverage import`` and ``plan --export`` as a user runs them, read back by other tools.

Every export is read with the ecosystem's reader, not with our writer's code: pymavlink's
mission loader for ``.waypoints``, gpxpy for ``.gpx``, GDAL (pyogrio) for ``.geojson``, and the
QGroundControl plan's documented fields for ``.plan``.
"""

import json
from pathlib import Path
import re

from conftest import example_count, record_reliability, REPOSITORY
import gpxpy
from hypothesis import given, settings, strategies as st
from lake_coverage import geo, missions
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.geometry import map_to_grid
from lake_coverage.maps import load_map
from lake_coverage.planning import plan_coverage
from lake_coverage.sailing import sail_route
import numpy as np
from pymavlink import mavutil, mavwp
import pyogrio
import pytest
import shapely
from test_cli import run
from test_geo import lonlat_square, write_geojson

SHIPPED_SHORELINE = REPOSITORY / 'config' / 'lakes' / 'labrador_lake.geojson'
RESOLUTION_M = 25.0
FORMATS = ('geojson', 'gpx', 'waypoints', 'plan', 'png')


@pytest.fixture(scope='module')
def exported(tmp_path_factory):
    """Import the shipped lake at 25 m, plan it for a 50 m boat and export every format."""
    folder = tmp_path_factory.mktemp('geo')
    imported = run('import', SHIPPED_SHORELINE, '--resolution', RESOLUTION_M,
                   '-o', folder / 'lake.yaml')
    assert imported.returncode == 0, imported.stderr
    exports = [arg for name in FORMATS for arg in ('--export', folder / f'route.{name}')]
    planned = run('plan', folder / 'lake.yaml', '--tool-width', 50, '--hull-width', 20,
                  '--safety-margin', 5, '--json', folder / 'route.json', *exports)
    assert planned.returncode == 0, planned.stderr
    return folder, imported.stdout, planned.stdout


def test_import_prints_the_area_islands_and_cells(exported):
    _folder, printed, _ = exported
    assert 'projected to     EPSG:32620' in printed
    assert 'islands          2;' in printed
    assert 'bodies of water  1' in printed
    line = next(line for line in printed.splitlines() if line.startswith('water area'))
    assert 'km2 geodesic (WGS 84)' in line
    error = float(line.rsplit('(', 1)[1].rstrip('%)'))
    assert abs(error) < 1.0


def test_the_imported_map_is_a_nav2_map_and_keeps_its_reference_apart(exported):
    folder, _, _ = exported
    document = json.loads(json.dumps(__import__('yaml').safe_load(
        (folder / 'lake.yaml').read_text())))
    # Only the keys Nav2's map_server reads; the geo reference is a file of its own.
    assert set(document) == {'image', 'mode', 'resolution', 'origin', 'negate',
                             'occupied_thresh', 'free_thresh'}
    assert document['image'] == 'lake.pgm' and document['origin'] == [0.0, 0.0, 0.0]
    reference = geo.load_geo_reference(folder / 'lake.yaml')
    assert reference.crs == 'EPSG:32620'
    assert load_map(folder / 'lake.yaml').shore is not None


def planned_points(folder):
    """Return the sailed path's points (map metres) without pivots' repeats, as planned."""
    from lake_coverage.missions import distinct_points
    document = json.loads((folder / 'route.json').read_text())
    return distinct_points(np.array(document['path']['points']))


def mission_of(folder):
    """Return (reference, shore polygon in map metres, clearance) of the exported plan."""
    reference = geo.load_geo_reference(folder / 'lake.yaml')
    water, _ = geo.load_shoreline(folder / 'lake.yaml', reference)
    clearance = json.loads((folder / 'route.json').read_text())['sailing']['clearance_m']
    return reference, water, clearance


def test_waypoints_load_in_pymavlink_inside_the_water_and_clear_of_the_shore(exported):
    folder, _, printed = exported
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(folder / 'route.waypoints'))
    items = [loader.wp(index) for index in range(count)]
    assert f'mission            {count} items' in printed
    assert items[0].seq == 0 and items[0].current == 1
    assert all(item.command == mavutil.mavlink.MAV_CMD_NAV_WAYPOINT for item in items)
    assert all(item.frame == mavutil.mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT
               for item in items[1:])
    assert {item.param2 for item in items[1:]} == {12.5}
    reference, water, clearance = mission_of(folder)
    lonlat = np.array([[item.y, item.x] for item in items])
    points = reference.from_lonlat(lonlat)
    # Checked with shapely in the projected CRS: every waypoint and every leg.
    assert shapely.contains_xy(water, points[:, 0], points[:, 1]).all()
    assert shapely.distance(shapely.points(points), water.boundary).min() >= clearance - 1e-6
    legs = shapely.LineString(points[1:])
    assert shapely.covered_by(legs, water)
    assert shapely.distance(legs, water.boundary) >= clearance - 1e-6
    # The home item is the start, and the legs follow the path within the deviation.
    path = planned_points(folder)
    np.testing.assert_allclose(points[0], path[0], atol=0.01)
    assert shapely.hausdorff_distance(legs, shapely.LineString(path)) <= 12.5 + 1e-6
    # An autopilot that turns 12.5 m (param 2) before each waypoint keeps the clearance too.
    starts, ends = missions.corner_cuts(points[1:], 12.5)
    cuts = shapely.linestrings(np.stack([starts, ends], axis=1))
    assert shapely.covered_by(cuts, water).all()
    assert shapely.distance(cuts, water.boundary).min() >= clearance - 1e-6
    corner = re.search(r'corner cuts +([\d.]+) m from land for an autopilot that turns 12.5 m '
                       r'before each waypoint', printed)
    assert corner and float(corner.group(1)) >= clearance - 1e-3 and 'warning' not in printed


def test_exported_coordinates_are_within_a_centimetre_of_the_planned_points(exported):
    folder, _, _ = exported
    reference, _, _ = mission_of(folder)
    path = planned_points(folder)
    with open(folder / 'route.gpx', encoding='utf-8') as gpx_file:
        gpx = gpxpy.parse(gpx_file)
    track = np.array([[point.longitude, point.latitude]
                      for point in gpx.tracks[0].segments[0].points])
    np.testing.assert_allclose(reference.from_lonlat(track), path, atol=0.01)
    _, _, geometries, _ = pyogrio.raw.read(folder / 'route.geojson')
    line = shapely.from_wkb(geometries[0])
    np.testing.assert_allclose(reference.from_lonlat(np.asarray(line.coords)), path, atol=0.01)
    start = shapely.from_wkb(geometries[1])
    np.testing.assert_allclose(reference.from_lonlat([[start.x, start.y]])[0], path[0],
                               atol=0.01)


def test_gpx_has_the_start_the_mission_route_and_the_track(exported):
    folder, _, _ = exported
    with open(folder / 'route.gpx', encoding='utf-8') as gpx_file:
        gpx = gpxpy.parse(gpx_file)
    assert gpx.version == '1.1' and gpx.creator == 'lake_coverage'
    assert [waypoint.name for waypoint in gpx.waypoints] == ['start']
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(folder / 'route.waypoints'))
    assert len(gpx.routes[0].points) == count - 1
    assert gpx.length_2d() > 0


def test_geojson_carries_the_plan_figures(exported):
    folder, _, _ = exported
    document = json.loads((folder / 'route.geojson').read_text())
    plan = json.loads((folder / 'route.json').read_text())
    properties = document['features'][0]['properties']
    assert properties['planner'] == plan['planner']
    assert properties['metrics'] == plan['metrics']
    assert properties['sailing']['estimated_time_s'] == plan['sailing']['estimated_time_s']
    assert properties['crs'] == 'EPSG:32620'
    assert properties['boat'] == {'tool_width_m': 50.0, 'hull_width_m': 20.0,
                                  'safety_margin_m': 5.0}
    assert properties['mission']['legs_in_water'] is True


def test_qgc_plan_has_the_documented_fields(exported):
    folder, _, _ = exported
    plan = json.loads((folder / 'route.plan').read_text())
    assert plan['fileType'] == 'Plan' and plan['version'] == 1
    assert set(plan) >= {'fileType', 'version', 'groundStation', 'mission', 'geoFence',
                         'rallyPoints'}
    mission = plan['mission']
    assert mission['version'] == 2
    assert mission['firmwareType'] == mavutil.mavlink.MAV_AUTOPILOT_ARDUPILOTMEGA
    assert mission['vehicleType'] == mavutil.mavlink.MAV_TYPE_SURFACE_BOAT
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(folder / 'route.waypoints'))
    assert len(mission['items']) == count - 1
    for number, item in enumerate(mission['items'], 1):
        assert item['type'] == 'SimpleItem' and item['doJumpId'] == number
        assert item['command'] == 16 and len(item['params']) == 7
        waypoint = loader.wp(number)
        assert abs(item['params'][4] - waypoint.x) < 1e-9
        assert abs(item['params'][5] - waypoint.y) < 1e-9
    home = loader.wp(0)
    assert mission['plannedHomePosition'][:2] == pytest.approx([home.x, home.y], abs=1e-9)


def test_a_mission_over_max_items_is_refused_and_nothing_written(exported, tmp_path):
    folder, _, _ = exported
    result = run('plan', folder / 'lake.yaml', '--tool-width', 50, '--hull-width', 20,
                 '--export', tmp_path / 'a.geojson', '--export', tmp_path / 'm.waypoints',
                 '--max-items', 10)
    assert result.returncode == 2
    assert 'more than --max-items 10' in result.stderr
    assert 'm.waypoints' in result.stderr
    assert list(tmp_path.iterdir()) == []
    record_reliability('plan --export: a mission over --max-items', 1,
                       'refused before writing, exit 2')


def test_export_needs_a_map_with_a_geo_reference(tmp_path):
    result = run('plan', REPOSITORY / 'config' / 'maps' / 'paper_lake.yaml', '--export',
                 tmp_path / 'r.gpx')
    assert result.returncode == 2
    assert 'has no geographic reference' in result.stderr
    assert 'Traceback' not in result.stderr
    result = run('plan', REPOSITORY / 'config' / 'maps' / 'paper_lake.yaml', '--export',
                 tmp_path / 'r.kmz')
    assert result.returncode == 2 and "unknown export format '.kmz'" in result.stderr
    lake = REPOSITORY / 'config' / 'maps' / 'labrador_lake.yaml'
    for option, value, message in (('--max-deviation', '-1', '--max-deviation must be'),
                                   ('--acceptance-radius', 'nan', '--acceptance-radius must be'),
                                   ('--max-items', '1', '--max-items must be at least 2')):
        result = run('plan', lake, '--export', tmp_path / 'r.gpx', option, value)
        assert result.returncode == 2 and message in result.stderr, result.stderr
        # Refused before planning: no route table was printed.
        assert 'coverage  ' not in result.stdout
    assert list(tmp_path.iterdir()) == []


def bad_inputs(folder):
    """Yield (name, shoreline file, extra arguments, what the message says)."""
    (folder / 'notes.geojson').write_text('this is not geometry\n')
    yield 'not geometry', folder / 'notes.geojson', [], 'not a geometry file GDAL reads'
    bowtie = shapely.Polygon([(10.0, 45.0), (10.01, 45.01), (10.01, 45.0), (10.0, 45.01)])
    yield ('self-intersecting', write_geojson(folder / 'bowtie.geojson', [bowtie]), [],
           'is not a valid polygon: Self-intersection')
    yield ('point', write_geojson(folder / 'point.geojson', [shapely.Point(10.0, 45.0)]), [],
           'is a Point; a shoreline or no-go zone must be a Polygon')
    line = shapely.LineString([(10.0, 45.0), (10.01, 45.01)])
    yield 'line', write_geojson(folder / 'line.geojson', [line]), [], 'is a LineString'
    metres = shapely.box(500_000, 5_000_000, 501_000, 5_001_000)
    yield ('not latitude and longitude', write_geojson(folder / 'metres.geojson', [metres]), [],
           'the coordinates are not latitude and longitude')
    yield ('unknown CRS', write_geojson(folder / 'lake.geojson', [lonlat_square(10, 45, 500)]),
           ['--source-crs', 'EPSG:999999'], "unknown CRS 'EPSG:999999'")
    meta, _, geometries, _ = pyogrio.raw.read(folder / 'lake.geojson')
    with pytest.warns(UserWarning, match="'crs' was not provided"):
        pyogrio.raw.write(folder / 'nocrs.shp', geometries, [], [], driver='ESRI Shapefile',
                          geometry_type='Polygon')
    yield 'missing CRS', folder / 'nocrs.shp', [], 'declares no CRS; give it with --source-crs'
    (folder / 'empty.geojson').write_text('')
    yield 'empty file', folder / 'empty.geojson', [], 'the file is empty'
    (folder / 'nofeatures.geojson').write_text('{"type": "FeatureCollection", "features": []}')
    yield 'no features', folder / 'nofeatures.geojson', [], 'holds no features'
    yield ('too big', folder / 'lake.geojson', ['--max-map-cells', '1000'],
           'more than --max-map-cells 1,000')
    yield ('bad resolution', folder / 'lake.geojson', ['--resolution', '-1'],
           '--resolution must be a positive number')
    # Its edges split every micrometre took all the memory there was (GEOS bad_alloc).
    yield ('micrometre cells', folder / 'lake.geojson', ['--resolution', '1e-6'],
           'at 1e-06 m the lake needs ')
    yield 'missing file', folder / 'nowhere.geojson', [], 'no such file'
    yield ('geographic --crs', folder / 'lake.geojson', ['--crs', 'EPSG:4326'],
           'is not a projected CRS in metres')


def test_bad_shorelines_end_in_one_clear_message_and_leave_no_files(tmp_path):
    inputs = tmp_path / 'in'
    inputs.mkdir()
    cases = list(bad_inputs(inputs))
    for name, path, extra, message in cases:
        out = tmp_path / f'out_{name.replace(" ", "_")}'
        out.mkdir()
        arguments = ['import', path, '--resolution', 5, '-o', out / 'lake.yaml', *extra]
        if '--resolution' in extra:
            arguments[2:4] = []
        result = run(*arguments)
        assert result.returncode == 2, (name, result.stdout, result.stderr)
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1, (name, result.stderr)
        assert message in lines[0], (name, lines[0])
        assert str(Path(path).name) in lines[0] or name in ('bad resolution', 'geographic --crs')
        assert list(out.iterdir()) == [], name
    record_reliability('import: bad shoreline files (14 kinds)', len(cases),
                       'one error line naming the file, exit 2, no file written')


def test_import_refuses_an_output_that_is_not_yaml_or_in_no_folder(tmp_path):
    lake = write_geojson(tmp_path / 'lake.geojson', [lonlat_square(10, 45, 500)])
    result = run('import', lake, '--resolution', 5, '-o', tmp_path / 'lake.pgm')
    assert result.returncode == 2 and 'must end in .yaml' in result.stderr
    result = run('import', lake, '--resolution', 5, '-o', tmp_path / 'no' / 'lake.yaml')
    assert result.returncode == 2 and 'does not exist' in result.stderr
    result = run('import', lake, '--resolution', 5, '-o', tmp_path / 'l.yaml',
                 '--no-go-where', 'kind')
    assert result.returncode == 2 and '--no-go-where must be KEY=VALUE' in result.stderr


def test_export_and_reimport_of_a_route_on_a_southern_lake(tmp_path):
    # A lake in the southern hemisphere, across the zone border at 72 W.
    lake = write_geojson(tmp_path / 'lake.geojson', [lonlat_square(-72.001, -41.0, 800, 150)])
    assert run('import', lake, '--resolution', 8, '-o', tmp_path / 'l.yaml').returncode == 0
    assert geo.load_geo_reference(tmp_path / 'l.yaml').crs == 'EPSG:32718'
    result = run('plan', tmp_path / 'l.yaml', '--json', tmp_path / 'route.json', '--export',
                 tmp_path / 'r.geojson')
    assert result.returncode == 0, result.stderr
    # Re-imported by GDAL and projected back: the route is the planned one.
    meta, _, geometries, _ = pyogrio.raw.read(tmp_path / 'r.geojson')
    assert meta['crs'] == 'EPSG:4326'
    reference = geo.load_geo_reference(tmp_path / 'l.yaml')
    line = np.asarray(shapely.from_wkb(geometries[0]).coords)
    np.testing.assert_allclose(reference.from_lonlat(line), planned_points(tmp_path), atol=0.01)


def test_the_picture_shows_the_route_in_longitude_and_latitude(exported):
    folder, _, printed = exported
    from PIL import Image
    with Image.open(folder / 'route.png') as picture:
        assert picture.format == 'PNG' and picture.size == (1080, 780)
        pixels = np.asarray(picture.convert('RGB')).reshape(-1, 3)
    # Water, land (the islands and round the lake) and the path are all drawn.
    colours = {tuple(colour) for colour in pixels[::7]}
    assert {(0xd7, 0xe8, 0xf7), (0x8a, 0x7f, 0x6a), (0xd0, 0x5a, 0x00)} <= colours
    assert 'exported           ' + str(folder / 'route.png') in printed


@settings(max_examples=example_count(40))
@given(lon=st.floats(-179.0, 179.0), lat=st.floats(-70.0, 70.0), side=st.floats(150.0, 600.0),
       island=st.floats(0.0, 0.3), tool=st.sampled_from([1.0, 2.0, 3.0]))
def test_random_routes_exported_and_reimported_come_back_to_their_points(
        tmp_path_factory, lon, lat, side, island, tool):
    folder = tmp_path_factory.mktemp('route')
    lake = lonlat_square(lon, lat, side, hole_m=island * side if island > 0.05 else 0.0)
    result = geo.import_shoreline(geo.read_shoreline(write_geojson(folder / 'l.geojson',
                                                                   [lake])), side / 40.0)
    geo.write_import(result, folder / 'l.yaml')
    lake_map = load_map(folder / 'l.yaml')
    resolution = lake_map.resolution
    route = plan_coverage(lake_map, boat=BoatGeometry(tool * resolution, resolution, 0.0))
    sailed = sail_route(route, lake_map, BoatModel())
    reference = geo.load_geo_reference(folder / 'l.yaml')
    mission = missions.build_mission(sailed, lake_map, reference)
    properties = missions.route_properties('l', route, sailed, BoatModel(), reference, mission)
    missions.write_texts(missions.export_texts(
        [folder / 'r.geojson', folder / 'r.waypoints'], mission, properties, 1.5))
    _, _, geometries, _ = pyogrio.raw.read(folder / 'r.geojson')
    line = np.asarray(shapely.from_wkb(geometries[0]).coords)
    np.testing.assert_allclose(reference.from_lonlat(line), mission.path_map, atol=0.01)
    loader = mavwp.MAVWPLoader()
    count = loader.load(str(folder / 'r.waypoints'))
    waypoints = reference.from_lonlat([[loader.wp(i).y, loader.wp(i).x] for i in range(1, count)])
    np.testing.assert_allclose(waypoints, mission.waypoints_map, atol=0.01)
    # The legs keep the clearance from the surveyed shore, and stay in the water.
    legs = shapely.LineString(waypoints) if len(waypoints) > 1 else shapely.Point(waypoints[0])
    assert shapely.covered_by(legs, lake_map.shore)
    assert shapely.distance(legs, lake_map.shore.boundary) >= sailed.clearance_m - 1e-6


def test_corner_cuts_run_from_the_radius_before_each_waypoint_to_the_radius_after():
    waypoints = [(0.0, 0.0), (10.0, 0.0), (10.0, 0.0), (10.0, 4.0), (0.0, 4.0)]
    starts, ends = missions.corner_cuts(waypoints, 3.0)
    # The repeated waypoint is one; the 4 m leg lets each of its corners take 2 m of it.
    np.testing.assert_allclose(starts, [[7.0, 0.0], [10.0, 2.0]])
    np.testing.assert_allclose(ends, [[10.0, 2.0], [7.0, 4.0]])
    for radius, points in ((0.0, waypoints), (3.0, waypoints[:2])):
        assert all(len(piece) == 0 for piece in missions.corner_cuts(points, radius))


def test_a_radius_that_cuts_corners_onto_land_is_warned_of_with_one_that_keeps_off(tmp_path):
    # The shipped lake in 25 m cells: the default boat keeps 12.5 m off land, and its
    # transits round the shore's corners turn at waypoints a wide radius cuts onto the land.
    assert run('import', SHIPPED_SHORELINE, '--resolution', RESOLUTION_M,
               '-o', tmp_path / 'l.yaml').returncode == 0
    planned = run('plan', tmp_path / 'l.yaml', '--export', tmp_path / 'r.waypoints',
                  '--acceptance-radius', 100)
    assert planned.returncode == 0, planned.stderr
    wide = planned.stdout
    corner = re.search(r'corner cuts +([\d.]+) m from land for an autopilot that turns 100 m '
                       r'before each waypoint', wide)
    assert corner and float(corner.group(1)) < 12.5, wide
    kept = re.search(r'warning +turning within the acceptance radius cuts corners closer to land '
                     r'than the clearance of 12.5 m; --acceptance-radius ([\d.]+) keeps it',
                     wide)
    assert kept and 0.0 < float(kept.group(1)) < 100.0, wide
    # The radius found keeps the clearance, and a millimetre more does not.
    lake_map = load_map(tmp_path / 'l.yaml')
    sailed = sail_route(plan_coverage(lake_map), lake_map, BoatModel())
    reference = geo.load_geo_reference(tmp_path / 'l.yaml')
    found = missions.build_mission(sailed, lake_map, reference, acceptance_radius_m=100.0)
    assert not found.corners_keep_clearance and 0.0 < found.keeping_radius_m < 100.0
    for radius, keeps in ((found.keeping_radius_m, True), (found.keeping_radius_m + 0.001, False)):
        mission = missions.build_mission(sailed, lake_map, reference, acceptance_radius_m=radius)
        assert mission.corners_keep_clearance == keeps
    # A radius of 1e307 m (1e310 mm overflows) is searched within the longest leg.
    widest = missions.build_mission(sailed, lake_map, reference, acceptance_radius_m=1e307)
    assert not widest.corners_keep_clearance and missions.build_mission(
        sailed, lake_map, reference,
        acceptance_radius_m=widest.keeping_radius_m).corners_keep_clearance
    # Measured apart, by shapely, against the surveyed shoreline: the cuts stay in the water.
    starts, ends = missions.corner_cuts(map_to_grid(found.waypoints_map, lake_map.origin),
                                        found.keeping_radius_m)
    cuts = shapely.linestrings(np.stack([starts, ends], axis=1))
    assert len(cuts) > 100
    assert shapely.covered_by(cuts, lake_map.shore).all()
    assert shapely.distance(cuts, lake_map.shore.boundary).min() >= 12.5 - 1e-6

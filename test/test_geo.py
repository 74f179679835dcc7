"""Shorelines in: reading, projecting and rasterising real lakes (lake_coverage.geo)."""

import json
from pathlib import Path

from conftest import example_count, record_reliability, REPOSITORY
from hypothesis import assume, given, settings, strategies as st
from lake_coverage import geo
from lake_coverage.maps import load_map
from lake_coverage.planning import plan_coverage
import numpy as np
import pyogrio
import pytest
import shapely

SHIPPED_SHORELINE = REPOSITORY / 'config' / 'lakes' / 'labrador_lake.geojson'
SHIPPED_MAP = REPOSITORY / 'config' / 'maps' / 'labrador_lake.yaml'


def write_geojson(path, geometries, crs=None, properties=None):
    """Write a FeatureCollection of shapely geometries (lon/lat unless ``crs`` says)."""
    document = {'type': 'FeatureCollection', 'features': [
        {'type': 'Feature', 'properties': (properties or [{}] * len(geometries))[index],
         'geometry': shapely.geometry.mapping(geometry)}
        for index, geometry in enumerate(geometries)]}
    if crs is not None:
        document['crs'] = {'type': 'name', 'properties': {'name': crs}}
    Path(path).write_text(json.dumps(document))
    return path


def lonlat_square(lon, lat, side_m, hole_m=0.0):
    """Return a square lake of about ``side_m`` metres at (lon, lat), with a square island."""
    dlat = side_m / 111_320.0
    dlon = dlat / np.cos(np.radians(lat))
    outer = [(lon - dlon / 2, lat - dlat / 2), (lon + dlon / 2, lat - dlat / 2),
             (lon + dlon / 2, lat + dlat / 2), (lon - dlon / 2, lat + dlat / 2)]
    holes = []
    if hole_m:
        hlat, hlon = dlat * hole_m / side_m / 2, dlon * hole_m / side_m / 2
        holes = [[(lon - hlon, lat - hlat), (lon - hlon, lat + hlat), (lon + hlon, lat + hlat),
                  (lon + hlon, lat - hlat)]]
    return shapely.Polygon(outer, holes)


# --- the rasterisation rule -------------------------------------------------------------------

def test_rasterise_counts_cells_whose_centre_is_inside():
    # A 4 x 3 m rectangle from (1, 1) on 1 m cells from (0, 0): centres 1.5..4.5 and 1.5..3.5.
    rectangle = shapely.box(1.0, 1.0, 5.0, 4.0)
    cells = geo.rasterise(rectangle, (0.0, 0.0), 1.0, 7, 6)
    expected = np.zeros((6, 7), dtype=bool)
    expected[1:4, 1:5] = True
    np.testing.assert_array_equal(cells, expected)


def test_rasterise_leaves_islands_out_and_keeps_water_round_them():
    lake = shapely.Polygon([(0, 0), (10, 0), (10, 10), (0, 10)],
                           [[(3, 3), (3, 7), (7, 7), (7, 3)]])
    cells = geo.rasterise(lake, (0.0, 0.0), 1.0, 10, 10)
    assert cells.sum() == 100 - 16
    assert not cells[3:7, 3:7].any()
    assert cells[:3].all() and cells[7:].all()


def test_rasterise_a_triangle_exactly():
    # Centres (x + 0.5, y + 0.5) with y < x: below the diagonal, not on it.
    triangle = shapely.Polygon([(0, 0), (8, 0), (8, 8)])
    cells = geo.rasterise(triangle, (0.0, 0.0), 1.0, 8, 8)
    rows, columns = np.indices((8, 8))
    np.testing.assert_array_equal(cells, rows < columns)


@st.composite
def polygons_with_holes(draw):
    """Random valid polygons with up to three holes, in a 0..50 box of float coordinates."""
    count = draw(st.integers(3, 12))
    angles = draw(st.lists(st.floats(0, 2 * np.pi, allow_nan=False), min_size=count,
                           max_size=count, unique=True))
    angles = np.sort(np.array(angles))
    radii = np.array(draw(st.lists(st.floats(8, 24), min_size=count, max_size=count)))
    centre = np.array([25.0, 25.0]) + draw(st.floats(-0.37, 0.37))
    outer = centre + np.column_stack([np.cos(angles), np.sin(angles)]) * radii[:, None]
    polygon = shapely.Polygon(outer)
    assume(polygon.is_valid and polygon.area > 20)
    holes = []
    for _ in range(draw(st.integers(0, 3))):
        x, y = draw(st.floats(5, 45)), draw(st.floats(5, 45))
        size = draw(st.floats(0.3, 6))
        hole = shapely.box(x, y, x + size, y + size * draw(st.floats(0.3, 2)))
        if polygon.contains(hole.buffer(0.01)) and not any(
                hole.buffer(0.01).intersects(other) for other in holes):
            holes.append(hole)
    return shapely.Polygon(polygon.exterior, [hole.exterior for hole in holes])


@settings(max_examples=example_count(150))
@given(polygon=polygons_with_holes(), resolution=st.sampled_from([0.5, 1.0, 1.7, 3.0]))
def test_rasterise_agrees_with_shapely_on_random_polygons_with_holes(polygon, resolution):
    origin = (-1.3, -0.9)
    width, height = int(55 / resolution), int(55 / resolution)
    cells = geo.rasterise(polygon, origin, resolution, width, height)
    rows, columns = np.indices((height, width))
    x = origin[0] + (columns + 0.5) * resolution
    y = origin[1] + (rows + 0.5) * resolution
    # A centre on the shoreline may count either way: leave those out of the comparison.
    on_shore = shapely.distance(shapely.points(x.ravel(), y.ravel()), polygon.boundary) < 1e-9
    inside = shapely.contains_xy(polygon, x.ravel(), y.ravel())
    np.testing.assert_array_equal(cells.ravel()[~on_shore], inside[~on_shore])
    record_reliability('import: random polygons with holes rasterised', 1,
                       'water cells exactly those whose centre is inside')


# --- CRS, UTM zones and the geo reference ----------------------------------------------------

@pytest.mark.parametrize('lon, lat, crs', [
    (15.0, 60.0, 'EPSG:32633'), (-61.5, 56.8, 'EPSG:32620'), (-70.6, -33.4, 'EPSG:32719'),
    (-180.0, 10.0, 'EPSG:32601'), (180.0, 10.0, 'EPSG:32660'), (0.0, 0.0, 'EPSG:32631'),
    (-0.001, -0.001, 'EPSG:32730')])
def test_utm_zone_of_a_point(lon, lat, crs):
    assert geo.utm_crs(lon, lat) == crs


def test_utm_zone_refuses_the_poles():
    with pytest.raises(geo.GeoInputError, match='outside the UTM zones'):
        geo.utm_crs(10.0, 85.0)


@settings(max_examples=example_count(60))
@given(lon=st.floats(-179.0, 179.0), lat=st.floats(-79.0, 83.0),
       dx=st.floats(-5000, 5000), dy=st.floats(-5000, 5000))
def test_map_metres_and_latitude_longitude_round_trip(lon, lat, dx, dy):
    crs = geo.utm_crs(lon, lat)
    reference = geo.GeoReference(crs, 500_000.0 + dx, 5_000_000.0 + dy)
    points = np.array([[0.0, 0.0], [123.456, 789.012], [2000.0, -150.5]])
    back = reference.from_lonlat(reference.to_lonlat(points))
    np.testing.assert_allclose(back, points, atol=1e-6)


def test_geo_reference_is_refused_when_malformed():
    with pytest.raises(geo.GeoInputError, match='not a geo reference'):
        geo.parse_geo_reference({'crs': 'EPSG:32620'}, 'x.geo.yaml')
    good = {'format': geo.GEO_FORMAT, 'crs': 'EPSG:32620', 'easting': 1.0, 'northing': 2.0}
    with pytest.raises(geo.GeoInputError, match='northing must be a finite number'):
        geo.parse_geo_reference(dict(good, northing='a'), 'x.geo.yaml')
    with pytest.raises(geo.GeoInputError, match='not a projected CRS in metres'):
        geo.parse_geo_reference(dict(good, crs='EPSG:4326'), 'x.geo.yaml')
    with pytest.raises(geo.GeoInputError, match='unknown CRS'):
        geo.parse_geo_reference(dict(good, crs='EPSG:999999'), 'x.geo.yaml')
    assert geo.parse_geo_reference(good, 'x.geo.yaml') == geo.GeoReference('EPSG:32620', 1, 2)


# --- importing lakes --------------------------------------------------------------------------

@pytest.fixture(scope='module')
def shipped_import():
    return geo.import_shoreline(geo.read_shoreline(SHIPPED_SHORELINE), 10.0)


def test_the_shipped_lake_keeps_its_area_islands_and_one_body_of_water(shipped_import):
    result = shipped_import
    assert result.geo_reference.crs == 'EPSG:32620'
    assert abs(result.area_error) < 0.01
    assert len(result.islands) == 2
    assert all(island.land_cells > 300 for island in result.islands)
    assert result.water_bodies == 1
    assert result.warnings == []
    # The geodesic area is the ellipsoid's, not the projection's: within UTM's scale error.
    projected = geo._reproject(result.water, 'EPSG:32620', 'EPSG:32620', 'x').area
    assert abs(result.geodesic_area_m2 / projected - 1) < 0.002


def test_the_shipped_map_is_what_import_writes(shipped_import, tmp_path):
    written = geo.write_import(shipped_import, tmp_path / 'lake.yaml')
    assert [path.name for path in written] == [
        'lake.yaml', 'lake.pgm', 'lake.geo.yaml', 'lake.shore.geojson']
    mine, shipped = load_map(tmp_path / 'lake.yaml'), load_map(SHIPPED_MAP)
    np.testing.assert_array_equal(mine.occupancy, shipped.occupancy)
    assert geo.load_geo_reference(tmp_path / 'lake.yaml') == geo.load_geo_reference(SHIPPED_MAP)
    assert shipped.shore is not None and shipped.shore.equals_exact(mine.shore, 1e-6)
    assert not list(tmp_path.glob('.*partial*'))


def test_a_map_with_its_shoreline_keeps_the_clearance_from_the_real_shore():
    lake_map = load_map(SHIPPED_MAP)
    route = plan_coverage(lake_map, 'cell_boustrophedon')
    from lake_coverage.boat_model import BoatModel
    from lake_coverage.sailing import sail_route
    sailed = sail_route(route, lake_map, BoatModel())
    path = shapely.LineString(sailed.poses[:, :2])
    # The clearance is half a cell (the default hull), measured here from the polygon itself.
    assert shapely.covered_by(path, lake_map.shore)
    assert shapely.distance(path, lake_map.shore.boundary) >= 5.0 - 1e-6
    assert sailed.too_close_m == 0.0


@pytest.mark.parametrize('driver, suffix', [
    ('ESRI Shapefile', '.shp'), ('GPKG', '.gpkg'), ('KML', '.kml'), ('GeoJSON', '.json')])
def test_every_format_gives_the_same_lake(tmp_path, driver, suffix, shipped_import):
    meta, _, geometries, _ = pyogrio.raw.read(SHIPPED_SHORELINE)
    path = tmp_path / f'lake{suffix}'
    pyogrio.raw.write(path, geometries, [], [], driver=driver, geometry_type='Polygon',
                      crs='EPSG:4326')
    result = geo.import_shoreline(geo.read_shoreline(path), 10.0)
    np.testing.assert_array_equal(result.lake_map.occupancy, shipped_import.lake_map.occupancy)


def test_a_projected_file_is_read_in_its_own_crs(tmp_path, shipped_import):
    meta, _, geometries, _ = pyogrio.raw.read(SHIPPED_SHORELINE)
    projected = geo._reproject(shapely.from_wkb(geometries[0]), 'EPSG:4326', 'EPSG:3857', 'x')
    path = write_geojson(tmp_path / 'mercator.geojson', [projected],
                         crs='urn:ogc:def:crs:EPSG::3857')
    result = geo.import_shoreline(geo.read_shoreline(path), 10.0)
    assert result.source_crs.endswith('3857')
    assert abs(result.area_error) < 0.01
    changed = (result.lake_map.occupancy != shipped_import.lake_map.occupancy).sum()
    assert changed < 0.001 * shipped_import.lake_map.water.sum()


def test_no_go_zones_from_a_file_and_from_a_property(tmp_path):
    lake = lonlat_square(10.0, 45.0, 1000.0)
    zone = lonlat_square(10.0, 45.0, 200.0)
    alone = geo.import_shoreline(geo.read_shoreline(write_geojson(tmp_path / 'a.geojson',
                                                                  [lake])), 10.0)
    zones = write_geojson(tmp_path / 'zones.geojson', [zone])
    by_file = geo.import_shoreline(geo.read_shoreline(tmp_path / 'a.geojson', [zones]), 10.0)
    mixed = write_geojson(tmp_path / 'b.geojson', [lake, zone],
                          properties=[{'kind': 'water'}, {'kind': 'marina'}])
    by_property = geo.import_shoreline(
        geo.read_shoreline(mixed, no_go_where=('kind', 'marina')), 10.0)
    water = alone.lake_map.water.sum()
    assert 9_900 <= water <= 10_100
    for result in (by_file, by_property):
        assert 9_900 - 410 <= result.lake_map.water.sum() <= 10_100 - 390
        assert abs(result.area_error) < 0.01
    np.testing.assert_array_equal(by_file.lake_map.occupancy, by_property.lake_map.occupancy)


def test_coarse_cells_warn_of_lost_islands_and_closed_channels(tmp_path):
    # Two 300 m basins joined by a 12 m channel, with a 15 m island in the first.
    west = shapely.box(0, 0, 300, 300)
    east = shapely.box(400, 0, 700, 300)
    channel = shapely.box(300, 144, 400, 156)
    lake = shapely.union_all([west, east, channel])
    lake = shapely.Polygon(lake.exterior, [shapely.box(140, 140, 155, 155).exterior])
    path = write_geojson(tmp_path / 'lake.geojson', [shapely.affinity.translate(
        lake, 500_000, 5_000_000)], crs='urn:ogc:def:crs:EPSG::32632')
    fine = geo.import_shoreline(geo.read_shoreline(path), 4.0)
    assert fine.warnings == [] and fine.water_bodies == 1
    coarse = geo.import_shoreline(geo.read_shoreline(path), 25.0)
    assert coarse.water_bodies == 2
    assert any('island of 225 m2' in warning and 'lost' in warning
               for warning in coarse.warnings)
    assert any('falls into 2 separate bodies' in warning for warning in coarse.warnings)


def test_a_lake_across_a_utm_zone_border(tmp_path):
    # Zones 20 and 21 meet at 60 W; the lake's centroid is in zone 21.
    lake = lonlat_square(-59.99, -33.0, 3000.0, hole_m=400.0)
    result = geo.import_shoreline(geo.read_shoreline(write_geojson(tmp_path / 'l.geojson',
                                                                   [lake])), 5.0)
    assert result.geo_reference.crs == 'EPSG:32721'
    assert abs(result.area_error) < 0.01
    assert len(result.islands) == 1
    chosen = geo.import_shoreline(geo.read_shoreline(tmp_path / 'l.geojson'), 5.0,
                                  crs='EPSG:32720')
    assert abs(chosen.area_error) < 0.01


@settings(max_examples=example_count(25))
@given(lon=st.floats(-179.0, 179.0), lat=st.floats(-75.0, 75.0),
       side=st.floats(300.0, 2000.0), hole=st.one_of(st.just(0.0), st.floats(0.05, 0.4)))
def test_random_lakes_keep_their_area_and_come_back_to_their_coordinates(
        tmp_path_factory, lon, lat, side, hole):
    folder = tmp_path_factory.mktemp('lake')
    lake = lonlat_square(lon, lat, side, hole_m=hole * side)
    shoreline = geo.read_shoreline(write_geojson(folder / 'l.geojson', [lake]))
    resolution = side / 100.0
    result = geo.import_shoreline(shoreline, resolution)
    assert abs(result.area_error) < 0.01 + 4.0 / 100.0 * (1 + hole)
    reference = result.geo_reference
    corners = np.asarray(lake.exterior.coords)
    back = reference.to_lonlat(reference.from_lonlat(corners))
    np.testing.assert_allclose(back, corners, atol=1e-9)
    # Every water cell's centre is in the lake as the file draws it, in latitude and longitude
    # (its edges straight in degrees), to within 1e-7 degrees (1 cm).
    rows, columns = np.nonzero(result.lake_map.water)
    centres = np.column_stack([columns + 0.5, rows + 0.5]) * resolution
    lonlat = reference.to_lonlat(centres)
    assert shapely.contains_xy(lake.buffer(1e-7), lonlat[:, 0], lonlat[:, 1]).all()


def test_a_failed_write_leaves_nothing_behind(shipped_import, tmp_path):
    # The geo reference's final name is taken by a folder.
    (tmp_path / 'lake.geo.yaml').mkdir()
    with pytest.raises(geo.GeoInputError, match='lake.geo.yaml: is a folder; nothing was written'):
        geo.write_import(shipped_import, tmp_path / 'lake.yaml')
    assert [path.name for path in tmp_path.iterdir()] == ['lake.geo.yaml']


def test_a_rename_that_fails_takes_back_the_files_it_made(tmp_path, monkeypatch):
    from lake_coverage import files
    real_replace = files.os.replace

    def replace_then_fail(source, target):
        if str(target).endswith('.shore.geojson'):
            raise OSError(28, 'No space left on device', str(target))
        real_replace(source, target)
    monkeypatch.setattr(files.os, 'replace', replace_then_fail)
    (tmp_path / 'lake.pgm').write_text("the user's own file")
    lake = geo.import_shoreline(geo.read_shoreline(SHIPPED_SHORELINE), 50.0)
    with pytest.raises(geo.GeoInputError, match='No space left on device'):
        geo.write_import(lake, tmp_path / 'lake.yaml')
    # What it wrote is gone, and the image it had replaced is back.
    assert [path.name for path in tmp_path.iterdir()] == ['lake.pgm']
    assert (tmp_path / 'lake.pgm').read_text() == "the user's own file"


def test_a_map_without_a_reference_has_the_empty_geo_message():
    assert geo.geo_message(None, load_map(SHIPPED_MAP)) == geo.NO_GEO_REFERENCE == '{}'
    assert geo.parse_geo_message('{}') is None and geo.parse_geo_message(' ') is None
    reference = geo.load_geo_reference(SHIPPED_MAP)
    message = geo.parse_geo_message(geo.geo_message(reference, load_map(SHIPPED_MAP)))
    assert message.reference == reference and message.matches(load_map(SHIPPED_MAP))

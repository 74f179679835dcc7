"""
Real lakes in: shorelines in latitude and longitude (or any CRS) -> a Nav2 map and its datum.

The stage before ``load_map``: ``read_shoreline`` reads the polygons of a GeoJSON, KML,
Shapefile or GeoPackage file (GDAL, through pyogrio); ``import_shoreline`` projects them to a
metric CRS (the UTM zone of the lake unless one is given) and rasterises them; ``write_import``
writes the Nav2 map (YAML + PGM) and, beside it, the geographic reference that takes map metres
back to latitude and longitude.

The rasterisation rule: a cell is water when its centre lies inside a water polygon (so not on
one of its islands) and inside no no-go zone.  A centre exactly on a shoreline may count either
way.  The map frame's origin (0, 0) is the lower-left corner of the grid, and the map frame's x
and y are the projected CRS's easting and northing less that corner's: no rotation, no scale.
"""

from dataclasses import dataclass, field
import functools
import json
import math
from pathlib import Path

from lake_coverage.arrays import ragged_ranges
from lake_coverage.errors import LakeCoverageError, MapLoadError
from lake_coverage.files import all_or_nothing, temporary_name
from lake_coverage.geometry import grid_to_map, map_to_grid
from lake_coverage.maps import FREE, LakeMap, OCCUPIED, save_map
import numpy as np
from scipy import ndimage
import shapely
from shapely.geometry import mapping, shape
import yaml

#: The file beside ``NAME.yaml`` that holds its geographic reference; Nav2 never opens it.
GEO_SUFFIX = '.geo.yaml'
#: The file beside it that keeps the surveyed shoreline (GeoJSON, WGS 84) the map was cut from.
SHORE_SUFFIX = '.shore.geojson'
GEO_FORMAT = 'lake_coverage geo reference 1'
#: The geo reference message of a map that has none.
NO_GEO_REFERENCE = '{}'
WGS84 = 'EPSG:4326'

_POLYGON_TYPES = ('Polygon', 'MultiPolygon')


class GeoInputError(LakeCoverageError):
    """A shoreline file, its CRS or its geometry cannot be imported."""


@dataclass(frozen=True)
class GeoReference:
    """
    Where a map's frame lies on the Earth.

    :ivar crs: the projected CRS of the map frame, as PROJ reads it ("EPSG:32620").
    :ivar easting: the CRS x of the map frame's origin, metres.
    :ivar northing: the CRS y of the map frame's origin, metres.
    """

    crs: str
    easting: float
    northing: float

    def _transformer(self, direction):
        return _transformer(self.crs, WGS84) if direction == 'to' \
            else _transformer(WGS84, self.crs)

    def to_lonlat(self, points):
        """Return (N, 2) longitudes and latitudes, degrees, of map-frame points (N, 2) in m."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        lon, lat = self._transformer('to').transform(points[:, 0] + self.easting,
                                                     points[:, 1] + self.northing)
        return np.column_stack([lon, lat])

    def from_lonlat(self, lonlat):
        """Return map-frame points (N, 2), metres, of longitudes and latitudes (N, 2)."""
        lonlat = np.asarray(lonlat, dtype=np.float64).reshape(-1, 2)
        x, y = self._transformer('from').transform(lonlat[:, 0], lonlat[:, 1])
        return np.column_stack([np.asarray(x) - self.easting, np.asarray(y) - self.northing])

    @property
    def datum(self):
        """Return (latitude, longitude) in degrees of the map frame's origin."""
        lon, lat = self.to_lonlat([[0.0, 0.0]])[0]
        return float(lat), float(lon)

    def as_dict(self):
        """Return the reference as the sidecar file and the ROS topic carry it."""
        latitude, longitude = self.datum
        return {'format': GEO_FORMAT, 'crs': self.crs, 'easting': self.easting,
                'northing': self.northing, 'latitude': latitude, 'longitude': longitude}


@functools.lru_cache(maxsize=16)
def _transformer(source, target):
    # Building a transformer costs milliseconds; a boat converts its pose many times a second.
    from pyproj import Transformer
    return Transformer.from_crs(source, target, always_xy=True)


def geo_reference_path(yaml_path):
    """Return the sidecar path of a map YAML: ``lake.yaml`` -> ``lake.geo.yaml``."""
    yaml_path = Path(yaml_path)
    return yaml_path.with_name(yaml_path.stem + GEO_SUFFIX)


def parse_geo_reference(document, where):
    """
    Return the GeoReference in a sidecar's mapping; ``where`` names it in errors.

    :raises GeoInputError: when a key is missing or the CRS is not one PROJ knows.
    """
    if not isinstance(document, dict) or document.get('format') != GEO_FORMAT:
        raise GeoInputError(f'{where}: not a geo reference (needs format: {GEO_FORMAT!r})')
    values = {}
    for key in ('easting', 'northing'):
        value = document.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise GeoInputError(f'{where}: {key} must be a finite number, got {value!r}')
        values[key] = float(value)
    crs = document.get('crs')
    _projected_crs(crs, f'{where}: crs')
    return GeoReference(str(crs), values['easting'], values['northing'])


def shore_path(yaml_path):
    """Return the shoreline path of a map YAML: ``lake.yaml`` -> ``lake.shore.geojson``."""
    yaml_path = Path(yaml_path)
    return yaml_path.with_name(yaml_path.stem + SHORE_SUFFIX)


def _shore_document(result):
    """Return the GeoJSON of the water and no-go polygons that ``import`` rasterised."""
    features = []
    for kind, geometry in (('water', result.water), ('no-go', result.no_go)):
        if geometry is not None and not geometry.is_empty:
            lonlat = _reproject(geometry, result.geo_reference.crs, WGS84, result.source)
            features.append({'type': 'Feature', 'properties': {'kind': kind},
                             'geometry': mapping(lonlat)})
    return {'type': 'FeatureCollection', 'features': features}


def load_shoreline(yaml_path, reference):
    """
    Return (water, no_go) of the map's surveyed shoreline in map-frame metres, or None.

    ``no_go`` is None when the import had no no-go zone.
    """
    path = shore_path(yaml_path)
    if not path.is_file():
        return None
    try:
        document = json.loads(path.read_text(encoding='utf-8'))
        shapes = {feature['properties']['kind']: shape(feature['geometry'])
                  for feature in document['features']}
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as error:
        raise GeoInputError(f'{path}: cannot read the shoreline ({error})') from None

    def to_map(geometry):
        return shapely.transform(geometry, lambda lonlat: reference.from_lonlat(lonlat))
    if 'water' not in shapes:
        raise GeoInputError(f'{path}: no water feature')
    no_go = shapes.get('no-go')
    return to_map(shapes['water']), None if no_go is None else to_map(no_go)


def shore_in_grid(water, no_go, origin):
    """Return the open water (``water`` less ``no_go``, map metres) in grid metres."""
    open_water = water if no_go is None else shapely.difference(water, no_go)
    return shapely.transform(open_water, lambda xy: map_to_grid(xy, origin))


def attach_shore(lake_map, yaml_path):
    """
    Return ``lake_map`` with the shoreline kept beside its YAML, when there is one.

    :raises MapLoadError: when the geo reference or the shoreline beside it cannot be read.
    """
    if not shore_path(yaml_path).is_file():
        return lake_map
    try:
        reference = load_geo_reference(yaml_path)
        if reference is None:
            raise GeoInputError(f'{shore_path(yaml_path)}: has no {geo_reference_path(yaml_path)}'
                                ' beside it to place it on the map')
        water, no_go = load_shoreline(yaml_path, reference)
    except GeoInputError as error:
        raise MapLoadError(str(error)) from None
    return LakeMap(lake_map.occupancy, lake_map.resolution, lake_map.origin,
                   shore_in_grid(water, no_go, lake_map.origin))


def geo_message(reference, lake_map):
    """
    Return the JSON text that map_server publishes beside the map: where it lies on the Earth.

    It holds the reference (``GeoReference.as_dict``), the grid it belongs to (so that a
    subscriber pairs it with the right ``/map``), and the surveyed shoreline as GeoJSON in
    longitude and latitude, or null.  A map without a reference (``reference`` None) gives
    ``NO_GEO_REFERENCE``.
    """
    if reference is None:
        return NO_GEO_REFERENCE
    document = reference.as_dict()
    document['grid'] = {'width': lake_map.width, 'height': lake_map.height,
                        'resolution': lake_map.resolution, 'origin': list(lake_map.origin)}
    shoreline = shore_lonlat(lake_map, reference)
    document['shoreline'] = None if shoreline is None else mapping(shoreline)
    return json.dumps(document)


def shore_lonlat(lake_map, reference):
    """Return the map's surveyed open water (``LakeMap.shore``) in longitude and latitude."""
    if lake_map.shore is None:
        return None
    return shapely.transform(lake_map.shore, lambda xy: reference.to_lonlat(
        grid_to_map(xy, lake_map.origin)))


@dataclass(frozen=True)
class GeoMessage:
    """A parsed ``geo_message``: the reference, its grid's key, the shoreline in lon/lat."""

    reference: GeoReference
    grid: tuple
    shoreline: object

    def matches(self, lake_map):
        """Tell whether this message belongs to ``lake_map`` (same size, cells and origin)."""
        return self.grid == _grid_key(lake_map)

    def attach_shore(self, lake_map):
        """Return ``lake_map`` with this message's shoreline (unchanged when it has none)."""
        if self.shoreline is None:
            return lake_map
        water = shapely.transform(self.shoreline, self.reference.from_lonlat)
        return LakeMap(lake_map.occupancy, lake_map.resolution, lake_map.origin,
                       shore_in_grid(water, None, lake_map.origin))


def _grid_key(lake_map):
    return (lake_map.width, lake_map.height, float(lake_map.resolution),
            tuple(float(value) for value in lake_map.origin))


def parse_geo_message(text):
    """
    Return the GeoMessage of a ``geo_message`` text, or None for a map without a reference.

    :raises GeoInputError: saying what is wrong with it.
    """
    if text.strip() in ('', NO_GEO_REFERENCE):
        return None
    try:
        document = json.loads(text)
    except ValueError as error:
        raise GeoInputError(f'geo reference message: not JSON ({error})') from None
    reference = parse_geo_reference(document, 'geo reference message')
    grid = document.get('grid')
    try:
        key = (int(grid['width']), int(grid['height']), float(grid['resolution']),
               tuple(float(value) for value in grid['origin']))
        shoreline = None if document.get('shoreline') is None else \
            shape(document['shoreline'])
    except (TypeError, KeyError, ValueError, AttributeError) as error:
        raise GeoInputError(f'geo reference message: bad grid or shoreline ({error})') from None
    return GeoMessage(reference, key, shoreline)


def load_geo_reference(yaml_path):
    """
    Return the GeoReference beside a map YAML, or None when the map has none.

    :raises GeoInputError: when the sidecar exists but cannot be read.
    """
    path = geo_reference_path(yaml_path)
    if not path.is_file():
        return None
    try:
        document = yaml.safe_load(path.read_text(encoding='utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        raise GeoInputError(f'{path}: cannot read the geo reference ({error})') from None
    return parse_geo_reference(document, path)


def _crs(text, what):
    from pyproj import CRS
    from pyproj.exceptions import CRSError
    if not isinstance(text, str) or not text.strip():
        raise GeoInputError(f'{what}: no CRS given')
    try:
        return CRS.from_user_input(text)
    except CRSError:
        raise GeoInputError(f'{what}: unknown CRS {text!r}') from None


def _projected_crs(text, what):
    crs = _crs(text, what)
    if not crs.is_projected or any(axis.unit_name not in ('metre', 'meter')
                                   for axis in crs.axis_info[:2]):
        raise GeoInputError(f'{what}: {text!r} is not a projected CRS in metres')
    return crs


def utm_crs(longitude, latitude):
    """Return the WGS 84 UTM zone ("EPSG:326zz" north, "EPSG:327zz" south) of a point."""
    if not (-180.0 <= longitude <= 180.0 and -80.0 <= latitude <= 84.0):
        raise GeoInputError(f'({longitude:g}, {latitude:g}) is outside the UTM zones '
                            '(latitudes -80 to 84); give a CRS with --crs')
    zone = min(int((longitude + 180.0) // 6.0) + 1, 60)
    return f'EPSG:{32600 + zone if latitude >= 0.0 else 32700 + zone}'


@dataclass
class Shoreline:
    """
    The polygons of a shoreline file, in the CRS the file declares.

    :ivar water: shapely (Multi)Polygon, the union of the water features; holes are islands.
    :ivar no_go: shapely (Multi)Polygon or None, the union of the no-go zones.
    :ivar crs: the file's CRS as PROJ reads it.
    :ivar source: the file's path, for messages.
    """

    water: object
    no_go: object
    crs: str
    source: str


def _read_features(path, source_crs):
    """Return (crs, [(layer, index, geometry, properties)]) of every layer of a file."""
    import pyogrio
    from pyogrio.errors import DataLayerError, DataSourceError
    path = Path(path)
    if not path.exists():
        raise GeoInputError(f'{path}: no such file')
    if path.is_file() and path.stat().st_size == 0:
        raise GeoInputError(f'{path}: the file is empty')
    try:
        layers = [str(name) for name, _kind in pyogrio.list_layers(path)]
    except (DataSourceError, DataLayerError, OSError) as error:
        raise GeoInputError(f'{path}: not a geometry file GDAL reads '
                            f'({_first_line(error)})') from None
    features, declared = [], set()
    for layer in layers:
        try:
            meta, _fids, geometries, values = pyogrio.raw.read(path, layer=layer)
        except (DataSourceError, DataLayerError, OSError) as error:
            raise GeoInputError(f'{path}: layer {layer!r} cannot be read '
                                f'({_first_line(error)})') from None
        declared.add(meta.get('crs'))
        names = list(meta.get('fields', []))
        for index, wkb in enumerate(geometries):
            properties = {name: _plain(column[index]) for name, column in zip(names, values)}
            geometry = None if wkb is None else shapely.from_wkb(wkb)
            features.append((layer, index, geometry, properties))
    if not features:
        raise GeoInputError(f'{path}: the file holds no features')
    declared.discard(None)
    if source_crs is not None:
        crs = source_crs
    elif len(declared) == 1:
        crs = declared.pop()
    elif not declared:
        raise GeoInputError(f'{path}: the file declares no CRS; give it with --source-crs')
    else:
        raise GeoInputError(f'{path}: its layers declare different CRSs ({sorted(declared)})')
    _crs(crs, f'{path}')
    return crs, features


def _first_line(error):
    return str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__


def _plain(value):
    return value.item() if isinstance(value, np.generic) else value


def _polygons(path, features, what):
    """Check every feature is a valid polygon; return their union (None when there is none)."""
    polygons = []
    for layer, index, geometry, _properties in features:
        where = f'{path}: {what} feature {index + 1} of layer {layer!r}'
        if geometry is None or geometry.is_empty:
            raise GeoInputError(f'{where} has no geometry')
        geometry = shapely.force_2d(geometry)
        if geometry.geom_type not in _POLYGON_TYPES:
            raise GeoInputError(f'{where} is a {geometry.geom_type}; a shoreline or no-go zone '
                                'must be a Polygon or MultiPolygon')
        if not np.isfinite(shapely.get_coordinates(geometry)).all():
            raise GeoInputError(f'{where} has coordinates that are not finite numbers')
        if not geometry.is_valid:
            raise GeoInputError(f'{where} is not a valid polygon: '
                                f'{shapely.is_valid_reason(geometry)}')
        polygons.append(geometry)
    return shapely.union_all(polygons) if polygons else None


def read_shoreline(path, no_go_paths=(), no_go_where=None, source_crs=None):
    """
    Read the water and the no-go zones of a shoreline file.

    :param no_go_paths: further files whose every polygon is a no-go zone.
    :param no_go_where: (key, value): features of ``path`` whose property ``key`` equals
        ``value`` (compared as text) are no-go zones, not water.
    :param source_crs: the CRS to read the files in, for files that declare none.
    :raises GeoInputError: naming the file and the problem.
    """
    crs, features = _read_features(path, source_crs)
    water, zones = [], []
    for feature in features:
        properties = feature[3]
        is_zone = no_go_where is not None and no_go_where[0] in properties \
            and str(properties[no_go_where[0]]) == no_go_where[1]
        (zones if is_zone else water).append(feature)
    if not water:
        raise GeoInputError(f'{path}: every feature is a no-go zone; no water is left')
    water_union = _polygons(path, water, 'water')
    zone_union = _polygons(path, zones, 'no-go') if zones else None
    for other in no_go_paths:
        other_crs, other_features = _read_features(other, source_crs or crs)
        union = _polygons(other, other_features, 'no-go')
        _check_lonlat(union, other_crs, other)
        union = _reproject(union, other_crs, crs, other)
        zone_union = union if zone_union is None else shapely.union(zone_union, union)
    _check_lonlat(water_union, crs, path)
    return Shoreline(water_union, zone_union, crs, str(path))


def _check_lonlat(geometry, crs, path):
    if not _crs(crs, str(path)).is_geographic:
        return
    minx, miny, maxx, maxy = geometry.bounds
    if minx < -180.0 or maxx > 180.0 or miny < -90.0 or maxy > 90.0:
        raise GeoInputError(
            f'{path}: the coordinates are not latitude and longitude (x {minx:g} to {maxx:g}, '
            f'y {miny:g} to {maxy:g}) although the file declares {crs}; give its real CRS '
            'with --source-crs')


def _reproject(geometry, source, target, path):
    from pyproj import Transformer
    if geometry is None or _crs(source, str(path)) == _crs(target, str(path)):
        return geometry
    transformer = Transformer.from_crs(source, target, always_xy=True)
    projected = shapely.transform(
        geometry, lambda xy: np.column_stack(transformer.transform(xy[:, 0], xy[:, 1])))
    if not np.isfinite(shapely.get_coordinates(projected)).all():
        raise GeoInputError(f'{path}: the shoreline cannot be projected from {source} to '
                            f'{target} (coordinates outside the CRS)')
    return projected


def geodesic_area_m2(geometry, crs):
    """Return the area on the WGS 84 ellipsoid, m2, of a polygon given in ``crs``."""
    from pyproj import Geod
    from shapely.geometry.polygon import orient
    lonlat = _reproject(geometry, crs, WGS84, 'the shoreline')
    geod = Geod(ellps='WGS84')
    # Geod signs each ring by its winding: orient exteriors counter-clockwise and holes
    # clockwise, so that islands are taken away whatever order the file wrote them in.
    return float(sum(geod.geometry_area_perimeter(orient(polygon, sign=1.0))[0]
                     for polygon in getattr(lonlat, 'geoms', [lonlat])))


def rasterise(geometry, origin, resolution, width, height):
    """
    Return bool [height, width]: True where a cell's centre lies inside ``geometry``.

    An even-odd scanline over every ring (exterior and holes) of a valid polygon: the crossings
    of each row of cell centres are found edge by edge, so the cost grows with the number of
    crossings and cells, not with the product of edges and cells.

    :param origin: (x, y) of the lower-left corner of cell (0, 0), in the polygon's units.
    """
    inside = np.zeros((height, width), dtype=bool)
    if geometry is None or geometry.is_empty:
        return inside
    origin_x, origin_y = origin
    rows, starts = [], []
    for ring in _rings(geometry):
        points = np.asarray(ring.coords)[:, :2]
        x1, y1, x2, y2 = points[:-1, 0], points[:-1, 1], points[1:, 0], points[1:, 1]
        low = np.ceil((np.minimum(y1, y2) - origin_y) / resolution - 0.5)
        high = np.ceil((np.maximum(y1, y2) - origin_y) / resolution - 0.5)
        low, high = np.clip(low, 0, height).astype(np.int64), \
            np.clip(high, 0, height).astype(np.int64)
        spans = high - low
        edge, along_span = ragged_ranges(spans)
        if not len(edge):
            continue
        row = low[edge] + along_span
        centre_y = origin_y + (row + 0.5) * resolution
        t = (centre_y - y1[edge]) / (y2[edge] - y1[edge])
        crossing_x = x1[edge] + t * (x2[edge] - x1[edge])
        # The first cell whose centre lies right of the crossing toggles inside and out.
        first = np.floor((crossing_x - origin_x) / resolution - 0.5).astype(np.int64) + 1
        rows.append(row)
        starts.append(np.clip(first, 0, width))
    if not rows:
        return inside
    flat = np.concatenate(rows) * (width + 1) + np.concatenate(starts)
    toggles = np.bincount(flat, minlength=height * (width + 1)).reshape(height, width + 1)
    return (np.cumsum(toggles[:, :width], axis=1) & 1).astype(bool)


def _rings(geometry):
    for polygon in getattr(geometry, 'geoms', [geometry]):
        yield polygon.exterior
        yield from polygon.interiors


@dataclass(frozen=True)
class Island:
    """One hole in the water: its area and whether the raster kept it."""

    area_m2: float
    land_cells: int
    centre_lonlat: tuple


@dataclass
class ImportResult:
    """A rasterised shoreline and what the import found on the way."""

    lake_map: LakeMap
    geo_reference: GeoReference
    source: str
    source_crs: str
    geodesic_area_m2: float
    islands: list
    water_bodies: int
    water: object = None
    no_go: object = None
    warnings: list = field(default_factory=list)

    @property
    def raster_area_m2(self):
        """Return the water cells' area, m2, in the projected CRS."""
        return float(self.lake_map.water.sum()) * self.lake_map.resolution ** 2

    @property
    def area_error(self):
        """Return the raster's water area relative to the geodesic area, less 1."""
        return self.raster_area_m2 / self.geodesic_area_m2 - 1.0

    def report(self):
        """Return the figures ``import`` prints, as a mapping."""
        lake_map = self.lake_map
        return {
            'source': self.source, 'source_crs': self.source_crs,
            'crs': self.geo_reference.crs, 'datum': self.geo_reference.datum,
            'resolution_m': lake_map.resolution, 'width': lake_map.width,
            'height': lake_map.height, 'cells': lake_map.width * lake_map.height,
            'water_cells': int(lake_map.water.sum()),
            'geodesic_area_m2': self.geodesic_area_m2, 'raster_area_m2': self.raster_area_m2,
            'area_error': self.area_error, 'islands': len(self.islands),
            'water_bodies': self.water_bodies, 'warnings': list(self.warnings),
        }


def _grid_of(water, resolution, max_cells, source):
    """
    Return (origin x, origin y, width, height) of the grid that holds ``water`` (projected).

    One cell of land lies all round, so that the lake never touches the map's edge.

    :raises GeoInputError: for a grid larger than ``max_cells`` (None: any size).
    """
    minx, miny, maxx, maxy = water.bounds
    origin_x = math.floor(minx / resolution) * resolution - resolution
    origin_y = math.floor(miny / resolution) * resolution - resolution
    width = int(math.ceil((maxx - origin_x) / resolution)) + 1
    height = int(math.ceil((maxy - origin_y) / resolution)) + 1
    if max_cells is not None and width * height > max_cells:
        raise GeoInputError(
            f'{source}: at {resolution:g} m the lake needs {width} x {height} = '
            f'{width * height:,} cells, more than --max-map-cells {max_cells:,}; choose a '
            'coarser --resolution or raise --max-map-cells')
    return origin_x, origin_y, width, height


def import_shoreline(shoreline, resolution, crs=None, max_cells=None):
    """
    Project a Shoreline to a metric CRS and rasterise it.

    :param resolution: cell edge, metres.
    :param crs: the projected CRS; None: the WGS 84 UTM zone of the water's centroid.
    :param max_cells: largest grid (width * height) accepted, checked before any cell is made.
    :raises GeoInputError: for a bad resolution or CRS, or a grid larger than ``max_cells``.
    """
    if isinstance(resolution, bool) or not isinstance(resolution, (int, float)) \
            or not math.isfinite(resolution) or resolution <= 0:
        raise GeoInputError(f'--resolution must be a positive number of metres, '
                            f'got {resolution!r}')
    source = shoreline.source
    if crs is None:
        centroid = _reproject(shoreline.water, shoreline.crs, WGS84, source).centroid
        crs = utm_crs(centroid.x, centroid.y)
    _projected_crs(crs, '--crs')
    # The grid of the edges as given first: splitting them below (a vertex a cell) would take
    # all the memory there is for a grid far over max_cells.  Their split keeps their
    # vertices, so its grid is never the smaller.
    _grid_of(_reproject(shoreline.water, shoreline.crs, crs, source), resolution, max_cells,
             source)
    # The file's edges are straight in its own CRS: split them to a cell or less before
    # projecting, so that a long edge keeps its shape in the projected CRS too.
    step = resolution / 111_320.0 if _crs(shoreline.crs, source).is_geographic else resolution
    water = _reproject(shapely.segmentize(shoreline.water, step), shoreline.crs, crs, source)
    no_go = None if shoreline.no_go is None else _reproject(
        shapely.segmentize(shoreline.no_go, step), shoreline.crs, crs, source)
    origin_x, origin_y, width, height = _grid_of(water, resolution, max_cells, source)
    origin = (origin_x, origin_y)
    inside = rasterise(water, origin, resolution, width, height)
    if no_go is not None:
        inside &= ~rasterise(no_go, origin, resolution, width, height)
    occupancy = np.where(inside, FREE, OCCUPIED).astype(np.int8)
    reference = GeoReference(str(crs), float(origin_x), float(origin_y))
    lake_map = LakeMap(occupancy, float(resolution), (0.0, 0.0, 0.0))
    open_water = water if no_go is None else shapely.difference(water, no_go)
    result = ImportResult(lake_map, reference, source, shoreline.crs,
                          geodesic_area_m2(open_water, crs), [], 0, water, no_go)
    _find_islands_and_channels(result, water, origin, inside)
    return result


def _find_islands_and_channels(result, water, origin, inside):
    resolution = result.lake_map.resolution
    for polygon in getattr(water, 'geoms', [water]):
        for ring in polygon.interiors:
            hole = shapely.Polygon(ring)
            window, cells = _cells_in(hole, origin, resolution, inside.shape)
            point = hole.representative_point()
            lonlat = tuple(result.geo_reference.to_lonlat(
                [[point.x - origin[0], point.y - origin[1]]])[0])
            island = Island(float(hole.area), int((cells & ~inside[window]).sum()), lonlat)
            result.islands.append(island)
            if island.land_cells == 0:
                result.warnings.append(
                    f'an island of {island.area_m2:,.0f} m2 at ({lonlat[1]:.6f}, '
                    f'{lonlat[0]:.6f}) has no cell centre on it at {resolution:g} m: it is '
                    'lost, and the map shows water there')
    eight = np.ones((3, 3), dtype=bool)
    result.water_bodies = int(ndimage.label(inside, structure=eight)[1])
    for number, polygon in enumerate(getattr(water, 'geoms', [water]), 1):
        window, cells = _cells_in(polygon, origin, resolution, inside.shape)
        pieces = ndimage.label(cells & inside[window], structure=eight)[1]
        where = f'water polygon {number} ({polygon.area / 1e6:,.3f} km2)'
        if pieces == 0:
            result.warnings.append(f'{where} has no cell centre in it at {resolution:g} m: '
                                   'it is lost')
        elif pieces > 1:
            result.warnings.append(
                f'{where} falls into {pieces} separate bodies of water at {resolution:g} m (8 '
                'neighbours): a channel narrower than a cell is closed; a finer --resolution '
                'keeps it open')


def _cells_in(polygon, origin, resolution, shape):
    """Return (window, bool cells) of the grid cells whose centres lie in ``polygon``."""
    height, width = shape
    minx, miny, maxx, maxy = polygon.bounds
    x0 = min(max(int(math.floor((minx - origin[0]) / resolution)), 0), width)
    y0 = min(max(int(math.floor((miny - origin[1]) / resolution)), 0), height)
    x1 = min(max(int(math.ceil((maxx - origin[0]) / resolution)) + 1, x0), width)
    y1 = min(max(int(math.ceil((maxy - origin[1]) / resolution)) + 1, y0), height)
    window = (slice(y0, y1), slice(x0, x1))
    cells = rasterise(polygon, (origin[0] + x0 * resolution, origin[1] + y0 * resolution),
                      resolution, x1 - x0, y1 - y0)
    return window, cells


def write_import(result, yaml_path):
    """
    Write the Nav2 map (YAML + PGM) and its geo reference beside it, all or nothing.

    Every file is written under a temporary name first and renamed at the end, so a failure
    leaves no partial files and no file the user had is overwritten half-way.
    Returns the paths written: (yaml, image, geo reference, shoreline).
    """
    yaml_path = Path(yaml_path)
    folder = yaml_path.parent
    if not folder.is_dir():
        raise GeoInputError(f'{yaml_path}: folder {folder} does not exist')
    final = [yaml_path, yaml_path.with_suffix('.pgm'), geo_reference_path(yaml_path),
             shore_path(yaml_path)]
    staging = temporary_name(yaml_path)
    staged_names = [staging, staging.with_suffix('.pgm'), temporary_name(final[2]),
                    temporary_name(final[3])]
    with all_or_nothing(GeoInputError) as staged:
        # The YAML last: a map is only there once everything it points at is.
        staged.update(list(zip(staged_names, final))[1:] + [(staging, yaml_path)])
        save_map(result.lake_map, staging)
        # The YAML names its image: point it at the final name before the rename.
        document = yaml.safe_load(staging.read_text(encoding='utf-8'))
        document['image'] = final[1].name
        staging.write_text(yaml.safe_dump(document, default_flow_style=None, sort_keys=False),
                           encoding='utf-8')
        reference = dict(result.geo_reference.as_dict())
        reference['map'] = yaml_path.name
        reference['source'] = Path(result.source).name
        reference['shoreline'] = final[3].name
        staged_names[3].write_text(json.dumps(_shore_document(result)) + '\n',
                                   encoding='utf-8')
        staged_names[2].write_text(
            f'# Where {yaml_path.name} lies on the Earth: map x = easting - {reference["easting"]}'
            f', map y = northing - {reference["northing"]} in {reference["crs"]}.\n'
            '# Written by lake-coverage import; Nav2 never reads this file.\n'
            + yaml.safe_dump(reference, sort_keys=False), encoding='utf-8')
    return tuple(final)

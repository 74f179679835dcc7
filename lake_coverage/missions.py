"""
Real missions out: a sailed path in latitude and longitude, for GIS tools, phones and autopilots.

The stage after ``sailing``: ``build_mission`` takes a SailedPath on a map with a geographic
reference, thins it into waypoints whose legs keep the boat's clearance, and ``write_exports``
writes it in the formats its file names ask for:

- ``.geojson``: the whole path as a LineString with the plan's figures, and the start point;
- ``.gpx``: the whole path as a track and the waypoints as a route (GPX 1.1);
- ``.waypoints``: a QGC WPL 110 mission (ArduPilot, Mission Planner): a home item, then one
  MAV_CMD_NAV_WAYPOINT per waypoint with the acceptance radius as its second parameter;
- ``.plan``: the same mission as a QGroundControl plan file (JSON);
- ``.png``: a picture of the path and the waypoints over the shoreline, in longitude and
  latitude.

Coordinates are written with 9 decimals (0.1 mm); a MAVLink autopilot stores them as
integers of 1e-7 degrees (about 1 cm), which is its rounding, not ours.
"""

from dataclasses import dataclass
import json
import math
from pathlib import Path
from xml.etree import ElementTree

from lake_coverage.errors import LakeCoverageError
from lake_coverage.files import all_or_nothing, temporary_name
from lake_coverage.geometry import map_to_grid
from lake_coverage.sailing import LandClearance
from lake_coverage.shore import shore_segments
import numpy as np
import shapely

EXPORT_FORMATS = ('.geojson', '.gpx', '.waypoints', '.plan', '.png')

MAV_CMD_NAV_WAYPOINT = 16
MAV_FRAME_GLOBAL = 0
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_AUTOPILOT_ARDUPILOTMEGA = 3
MAV_TYPE_SURFACE_BOAT = 11
_DIGITS = 9
#: How far a cut corner may come inside the clearance and still keep it: rounding, not room.
CORNER_SLACK_M = 1e-6


def _corners_keep(corner_clearance_m, clearance_m, lowest_clearance_m):
    """Tell whether cut corners this far from land keep what legs this far off must keep."""
    return corner_clearance_m >= min(clearance_m, lowest_clearance_m) - CORNER_SLACK_M


class ExportError(LakeCoverageError):
    """A route cannot be exported as asked (no geo reference, a bad file, too many items)."""


@dataclass
class Mission:
    """
    A sailed path and its waypoints, in the map frame and in latitude and longitude.

    :ivar path_map: (N, 2) the sailed path's points, map metres, without repeated positions.
    :ivar path_lonlat: (N, 2) the same points, longitude and latitude in degrees.
    :ivar waypoints_map: (K, 2) the thinned waypoints, map metres; the first is the start.
    :ivar waypoints_lonlat: (K, 2) the same, degrees.
    :ivar max_deviation_m: the thinning tolerance: no path point is farther from the legs.
    :ivar acceptance_radius_m: the waypoint acceptance radius written into the mission.
    :ivar clearance_m: the clearance the legs must keep from the map's land.
    :ivar lowest_clearance_m: the legs' smallest distance to the map's land, metres.
    :ivar shore_clearance_m: the legs' smallest distance to the surveyed shoreline and no-go
        zones (``LakeMap.shore``), or None when the map has none.
    :ivar legs_in_water: whether every leg lies inside the surveyed open water; None when the
        map has no shoreline.
    :ivar corner_clearance_m: the smallest distance to land, the shoreline included, of the
        corners an autopilot cuts inside the acceptance radius (``corner_cuts``), metres;
        ``lowest_clearance_m`` where no corner is cut.
    :ivar keeping_radius_m: the acceptance radius itself when its corners keep the clearance
        (``corners_keep_clearance``), else a smaller one, in whole millimetres, whose corners
        were checked to (found by halving; 0 sails the legs).
    """

    path_map: np.ndarray
    path_lonlat: np.ndarray
    waypoints_map: np.ndarray
    waypoints_lonlat: np.ndarray
    max_deviation_m: float
    acceptance_radius_m: float
    clearance_m: float
    lowest_clearance_m: float
    shore_clearance_m: object
    legs_in_water: object
    corner_clearance_m: float
    keeping_radius_m: float

    @property
    def corners_keep_clearance(self):
        """
        Tell whether the cut corners keep what the legs must keep.

        That is the clearance, or less where the path itself comes closer, to a micrometre.
        """
        return _corners_keep(self.corner_clearance_m, self.clearance_m, self.lowest_clearance_m)

    @property
    def mission_items(self):
        """Return the number of items of a MAVLink mission: home plus every waypoint."""
        return 1 + len(self.waypoints_map)

    def report(self):
        """Return the mission's figures as a mapping, for JSON and logs."""
        return {'waypoints': len(self.waypoints_map), 'mission_items': self.mission_items,
                'max_deviation_m': self.max_deviation_m,
                'acceptance_radius_m': self.acceptance_radius_m,
                'clearance_m': self.clearance_m, 'lowest_clearance_m': self.lowest_clearance_m,
                'shore_clearance_m': self.shore_clearance_m,
                'legs_in_water': self.legs_in_water,
                'corner_clearance_m': self.corner_clearance_m,
                'keeping_radius_m': self.keeping_radius_m}


def distinct_points(poses):
    """Return the (x, y) of ``poses`` (N, >= 2) without consecutive repeats (pivots)."""
    points = np.asarray(poses, dtype=np.float64)[:, :2]
    if len(points) == 0:
        return points
    keep = np.ones(len(points), dtype=bool)
    keep[1:] = np.any(np.abs(np.diff(points, axis=0)) > 1e-9, axis=1)
    return points[keep]


def thin(points, tolerance_m, legs_clear):
    """
    Return the indices of the vertices of ``points`` kept as waypoints, the ends included.

    Douglas-Peucker with one more test: a leg is kept only when every path point between its
    ends lies within ``tolerance_m`` of it and ``legs_clear`` accepts it; otherwise it is split
    at its farthest point.  A leg between two neighbouring vertices is a piece of the path
    itself and is always kept.  The legs of one round of splits are checked together:
    ``legs_clear(starts, ends)`` takes (K, 2) arrays and returns K booleans.
    """
    points = np.asarray(points, dtype=np.float64)
    count = len(points)
    if count < 3:
        return np.arange(count)
    kept = np.zeros(count, dtype=bool)
    kept[[0, count - 1]] = True
    spans = [(0, count - 1)]
    while spans:
        close_enough, splits = [], []
        for first, last in spans:
            farthest, deviation = _farthest(points, first, last)
            (close_enough if deviation <= tolerance_m else splits).append(
                (first, last, farthest))
        if close_enough:
            ends = np.array([(first, last) for first, last, _ in close_enough])
            clear = legs_clear(points[ends[:, 0]], points[ends[:, 1]])
            splits += [span for span, ok in zip(close_enough, clear) if not ok]
        spans = []
        for first, last, farthest in splits:
            kept[farthest] = True
            spans += [(low, high) for low, high in ((first, farthest), (farthest, last))
                      if high - low >= 2]
    return np.flatnonzero(kept)


def _farthest(points, first, last):
    """Return (index, distance) of the inner point farthest from the leg first-last."""
    inner = points[first + 1:last]
    start, end = points[first], points[last]
    along = end - start
    length_squared = float(along @ along)
    offset = inner - start
    if length_squared > 0.0:
        projected = np.clip((offset @ along) / length_squared, 0.0, 1.0)
        offset = offset - projected[:, None] * along
    deviation = np.hypot(offset[:, 0], offset[:, 1])
    farthest = int(np.argmax(deviation))
    return first + 1 + farthest, float(deviation[farthest])


def check_mission_options(max_deviation_m=None, acceptance_radius_m=None, max_items=None):
    """
    Refuse a deviation or radius that is not a finite length >= 0, or fewer than 2 items.

    :raises ExportError: naming the option.
    """
    for name, value in (('--max-deviation', max_deviation_m),
                        ('--acceptance-radius', acceptance_radius_m)):
        if value is not None and (not math.isfinite(value) or value < 0.0):
            raise ExportError(f'{name} must be a finite number of metres >= 0, got {value!r}')
    if max_items is not None and max_items < 2:
        raise ExportError(f'--max-items must be at least 2 (home and one waypoint), got '
                          f'{max_items}')


def build_mission(sailed, lake_map, reference, max_deviation_m=None, acceptance_radius_m=None):
    """
    Thin a SailedPath into a mission whose legs keep its clearance from the map's land.

    :param lake_map: the LakeMap planned on; with its ``shore``, the legs are checked against
        the surveyed shoreline too.
    :param reference: the map's GeoReference.
    :param max_deviation_m: thinning tolerance; default a quarter of the tool width, the pose
        spacing of the sailed path's curves.
    :param acceptance_radius_m: written into every waypoint; default the thinning tolerance.
        The legs are checked as straight lines: an autopilot that cuts a corner inside its
        acceptance radius leaves them by up to that radius.
    :raises ExportError: for a negative or non-finite tolerance or radius.
    """
    check_mission_options(max_deviation_m, acceptance_radius_m)
    asked = sailed.tool_width_m / 4.0 if max_deviation_m is None else max_deviation_m
    land = LandClearance(lake_map.water, lake_map.resolution, lake_map.shore)
    path = distinct_points(sailed.poses)
    # A leg may come no closer to land than the path itself does: the clearance, or the
    # path's own lowest distance where the path is closer (the report says so).
    clearance = min(sailed.clearance_m, sailed.lowest_clearance_m)

    def legs_clear(starts, ends):
        return ~land.segments_within(map_to_grid(starts, lake_map.origin),
                                     map_to_grid(ends, lake_map.origin), clearance)
    waypoints = path[thin(path, asked, legs_clear)]
    legs = map_to_grid(waypoints, lake_map.origin)
    lowest = float(land.distances(legs).min())
    shore_clearance = in_water = None
    if lake_map.shore is not None:
        pieces = shapely.points(legs) if len(legs) == 1 else \
            shapely.linestrings(np.stack([legs[:-1], legs[1:]], axis=1))
        _, found = shapely.STRtree(shore_segments(lake_map.shore)).query_nearest(
            pieces, return_distance=True)
        shore_clearance = float(found.min())
        # Every waypoint inside, and no leg meeting the shoreline: every leg inside.
        in_water = bool(shore_clearance > 0.0
                        and shapely.contains_xy(lake_map.shore, legs[:, 0], legs[:, 1]).all())
    radius = float(asked if acceptance_radius_m is None else acceptance_radius_m)

    def corner_clearance(radius_m):
        starts, ends = corner_cuts(legs, radius_m)
        return min(lowest, float(land.segment_distances(starts, ends).min())) if len(starts) \
            else lowest

    def keeps(radius_m):
        return _corners_keep(corner_clearance(radius_m), sailed.clearance_m, lowest)
    corner = corner_clearance(radius)
    kept = radius
    if not _corners_keep(corner, sailed.clearance_m, lowest):
        # Halve whole millimetres: 0 keeps it (the legs do) and the radius does not; the
        # radius found is one that was checked, so it can be printed as it is.  No cut takes
        # more than half a leg, so a radius beyond the longest leg cuts as that one does.
        longest_m = float(np.hypot(*np.diff(legs, axis=0).T).max())
        kept_mm, too_wide_mm = 0, math.ceil(min(radius, longest_m) * 1000.0)
        while too_wide_mm - kept_mm > 1:
            middle_mm = (kept_mm + too_wide_mm) // 2
            if keeps(middle_mm / 1000.0):
                kept_mm = middle_mm
            else:
                too_wide_mm = middle_mm
        kept = kept_mm / 1000.0
    return Mission(path, reference.to_lonlat(path), waypoints, reference.to_lonlat(waypoints),
                   float(asked), radius, sailed.clearance_m, lowest, shore_clearance, in_water,
                   corner, kept)


def corner_cuts(waypoints, radius_m):
    """
    Return (starts, ends), (K, 2) each: the corners a waypoint's acceptance radius lets be cut.

    An autopilot that takes each waypoint as reached within ``radius_m`` of it, and heads on
    along the next leg, sails a chord across each corner: from ``radius_m`` before the waypoint
    on the leg in to ``radius_m`` after it on the leg out (at most each leg's half, so the cuts
    of two corners do not cross).  The chord is that track's straight model; the legs
    themselves are checked apart.  Only the waypoints between the first and the last have a
    corner; legs of zero length are left out first.
    """
    points = np.asarray(waypoints, dtype=np.float64).reshape(-1, 2)
    steps = np.diff(points, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    keep = np.concatenate([[True], lengths > 0.0])
    points = points[keep]
    steps, lengths = steps[lengths > 0.0], lengths[lengths > 0.0]
    if len(points) < 3 or radius_m <= 0.0:
        return np.zeros((0, 2)), np.zeros((0, 2))
    directions = steps / lengths[:, None]
    back = np.minimum(radius_m, lengths[:-1] / 2.0)
    on = np.minimum(radius_m, lengths[1:] / 2.0)
    corners = points[1:-1]
    return corners - directions[:-1] * back[:, None], corners + directions[1:] * on[:, None]


def route_properties(name, route, sailed, model, reference, mission):
    """Return the properties of the path's GeoJSON feature: what was planned, with what boat."""
    boat = route.grid.boat
    return {'name': name, 'planner': route.planner, 'crs': reference.crs,
            'datum': reference.as_dict(), 'metrics': route.metrics.as_dict(),
            'sailing': sailed.report(),
            'boat': {'tool_width_m': boat.tool_width_m, 'hull_width_m': boat.hull_width_m,
                     'safety_margin_m': boat.safety_margin_m},
            'boat_model': model.as_dict(), 'mission': mission.report()}


def export_format(path):
    """Return the export format of a file name, from its extension."""
    suffix = Path(path).suffix.lower()
    if suffix not in EXPORT_FORMATS:
        raise ExportError(f'{path}: unknown export format {suffix or "(no extension)"!r}; '
                          f'known: {", ".join(EXPORT_FORMATS)}')
    return suffix


def _rounded(value):
    return round(float(value), _DIGITS)


def geojson_document(mission, properties):
    """Return the GeoJSON FeatureCollection: the path (LineString) and the start (Point)."""
    coordinates = [[_rounded(lon), _rounded(lat)] for lon, lat in mission.path_lonlat]
    start = coordinates[0]
    return {
        'type': 'FeatureCollection',
        'features': [
            {'type': 'Feature', 'properties': dict(properties, kind='coverage_path'),
             'geometry': {'type': 'LineString', 'coordinates': coordinates}},
            {'type': 'Feature', 'properties': {'kind': 'start'},
             'geometry': {'type': 'Point', 'coordinates': start}},
        ],
    }


def gpx_text(mission, name):
    """Return a GPX 1.1 document: the start as a waypoint, the mission route, the path track."""
    namespace = 'http://www.topografix.com/GPX/1/1'
    ElementTree.register_namespace('', namespace)

    def element(parent, tag, **attributes):
        return ElementTree.SubElement(parent, f'{{{namespace}}}{tag}', attributes)

    root = ElementTree.Element(f'{{{namespace}}}gpx', {'version': '1.1',
                                                       'creator': 'lake_coverage'})
    element(element(root, 'metadata'), 'name').text = name

    def point(parent, tag, lonlat):
        return element(parent, tag, lat=f'{lonlat[1]:.{_DIGITS}f}',
                       lon=f'{lonlat[0]:.{_DIGITS}f}')

    element(point(root, 'wpt', mission.path_lonlat[0]), 'name').text = 'start'
    route = element(root, 'rte')
    element(route, 'name').text = f'{name}: mission waypoints'
    for index, lonlat in enumerate(mission.waypoints_lonlat):
        element(point(route, 'rtept', lonlat), 'name').text = f'WP{index}'
    track = element(root, 'trk')
    element(track, 'name').text = f'{name}: coverage path'
    segment = element(track, 'trkseg')
    for lonlat in mission.path_lonlat:
        point(segment, 'trkpt', lonlat)
    return ElementTree.tostring(root, encoding='unicode', xml_declaration=True) + '\n'


def waypoints_text(mission):
    """
    Return the QGC WPL 110 mission: item 0 is home (the start), then one waypoint per leg end.

    Fields are tab-separated: index, current, frame, command, param1..4, latitude, longitude,
    altitude, autocontinue.  Waypoints use the frame relative to home at altitude 0 and hold 0 s.
    """
    home = mission.waypoints_lonlat[0]
    lines = ['QGC WPL 110', _wpl_line(0, 1, MAV_FRAME_GLOBAL, 0.0, home)]
    for index, lonlat in enumerate(mission.waypoints_lonlat, 1):
        lines.append(_wpl_line(index, 0, MAV_FRAME_GLOBAL_RELATIVE_ALT,
                               mission.acceptance_radius_m, lonlat))
    return '\n'.join(lines) + '\n'


def _wpl_line(index, current, frame, radius, lonlat):
    fields = [index, current, frame, MAV_CMD_NAV_WAYPOINT, 0, f'{radius:g}', 0, 0,
              f'{lonlat[1]:.{_DIGITS}f}', f'{lonlat[0]:.{_DIGITS}f}', 0, 1]
    return '\t'.join(str(field) for field in fields)


def qgc_plan_document(mission, speed_mps):
    """Return the QGroundControl plan (JSON, file version 1, mission version 2)."""
    home = mission.waypoints_lonlat[0]
    items = [{
        'AMSLAltAboveTerrain': None, 'Altitude': 0, 'AltitudeMode': 1, 'autoContinue': True,
        'command': MAV_CMD_NAV_WAYPOINT, 'doJumpId': number, 'frame':
            MAV_FRAME_GLOBAL_RELATIVE_ALT,
        'params': [0, mission.acceptance_radius_m, 0, None, _rounded(lat), _rounded(lon), 0],
        'type': 'SimpleItem'} for number, (lon, lat) in enumerate(mission.waypoints_lonlat, 1)]
    return {
        'fileType': 'Plan', 'version': 1, 'groundStation': 'lake_coverage',
        'mission': {'version': 2, 'firmwareType': MAV_AUTOPILOT_ARDUPILOTMEGA,
                    'vehicleType': MAV_TYPE_SURFACE_BOAT, 'cruiseSpeed': speed_mps,
                    'hoverSpeed': speed_mps, 'globalPlanAltitudeMode': 1,
                    'plannedHomePosition': [_rounded(home[1]), _rounded(home[0]), 0],
                    'items': items},
        'geoFence': {'circles': [], 'polygons': [], 'version': 2},
        'rallyPoints': {'points': [], 'version': 2},
    }


def export_texts(paths, mission, properties, speed_mps, max_items=None, shoreline=None):
    """
    Return {path: text or bytes} of every export asked for, checked before any file is written.

    :param shoreline: the open water in longitude and latitude, drawn under a ``.png``.

    :raises ExportError: for an unknown extension, a missing folder, or a MAVLink mission with
        more items than ``max_items``.
    """
    texts = {}
    for path in paths:
        kind = export_format(path)
        if not Path(path).parent.is_dir():
            raise ExportError(f'{path}: folder {Path(path).parent} does not exist')
        if kind in ('.waypoints', '.plan') and max_items is not None \
                and mission.mission_items > max_items:
            raise ExportError(
                f'{path}: the mission needs {mission.mission_items} items (home and '
                f'{len(mission.waypoints_map)} waypoints at {mission.max_deviation_m:g} m '
                f'deviation), more than --max-items {max_items}; allow a larger '
                '--max-deviation or split the lake')
        if kind == '.geojson':
            texts[path] = json.dumps(geojson_document(mission, properties)) + '\n'
        elif kind == '.gpx':
            texts[path] = gpx_text(mission, properties.get('name', 'lake_coverage'))
        elif kind == '.waypoints':
            texts[path] = waypoints_text(mission)
        elif kind == '.png':
            texts[path] = _picture(mission, properties, shoreline)
        else:
            texts[path] = json.dumps(qgc_plan_document(mission, speed_mps), indent=1) + '\n'
    return texts


def _picture(mission, properties, shoreline):
    from io import BytesIO
    from lake_coverage.render import draw_geo_route
    sailing = properties.get('sailing', {})
    title = (f'{properties.get("name", "")}: {properties.get("planner", "")} in '
             f'{properties.get("crs", "")}\n{sailing.get("length_m", 0.0) / 1000.0:,.1f} km, '
             f'{sailing.get("estimated_time_s", 0.0) / 3600.0:,.1f} h, swept '
             f'{sailing.get("swept_coverage", 0.0):.1%}; {mission.mission_items} mission items; '
             f'{mission.lowest_clearance_m:.1f} m from land at the least')
    picture = BytesIO()
    draw_geo_route(shoreline, mission.path_lonlat, mission.waypoints_lonlat, picture, title)
    return picture.getvalue()


def write_texts(texts):
    """Write every file under a temporary name, then rename them all: all or nothing."""
    with all_or_nothing(ExportError) as staged:
        for path, text in texts.items():
            temporary = temporary_name(path)
            staged[temporary] = Path(path)
            if isinstance(text, bytes):
                temporary.write_bytes(text)
            else:
                temporary.write_text(text, encoding='utf-8')

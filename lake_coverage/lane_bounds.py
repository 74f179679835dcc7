"""
Lower bounds on what any route of straight lanes at one angle turns, and on the time it takes.

The family bounded: straight lanes at one angle (any angle, any offset), a tool width apart,
each lane a whole run of the navigable region along its line (from shore to shore), sailed in
any order and direction, joined by whatever the boat can sail.  The lanes of ``lanes`` and the
planners are of this kind; the bounds hold whichever angle and order a planner chooses.

**Turning.**  Between one lane and the next a route either comes about (it turns at least 180
degrees) or goes on ahead: a transit that turns less than 180 degrees keeps its heading within
90 degrees of the lane's, so it only moves forward along the lanes, and the next lane starts
beyond the end of the last.  So the lanes sailed without coming about form chains of lanes that
lie one after another along the lanes' direction, and two lanes that both cross one cross-
section (a segment across the lanes) are never in one chain.  A cross-section of the region of
length l crosses at least ceil(l / w) - 1 lines w apart, each within one lane, whatever their
offset.  With W such lanes on one cross-section (its pieces added up) the route comes about at
least W - 1 times: it turns at least 180 (W - 1) degrees.

**Time.**  Under ``boat_model``'s time model a lane of length L takes at least L / speed and
turning takes at least its angle / the yaw rate, at different times.  The lanes' swaths (the
tool's width along each lane) hold every point q of the region whose line point across the
lanes, at most w / 2 away, lies in the region; the rest lies within w / 2 of the boundary,
measured across the lanes, so its area is at most w / 2 times the boundary's length projected
on the lanes' direction.  So the lanes are at least (area - w / 2 x projected boundary) / w
long, and the route takes at least that over the speed, plus (W - 1) come-abouts of
pi / yaw rate each.

**Every angle.**  Each bound is the least over intervals of ``step_deg``, and holds for every
angle in its interval, not only at the sampled one: the projected boundary grows by at most the
perimeter times the angle, and a cross-section found in the region eroded by epsilon (the
farthest any point of the region moves when turned by half the step about the middle of its
bounding box) still lies in the region when turned to any angle of its interval, with the same
pieces.

**Coming about at every lane end.**  A route that comes about between every two of its N lanes
(the planners' boustrophedon routes do) turns at least 180 (N - 1) degrees and takes at least
its lanes' length over the speed plus N - 1 come-abouts (``come_about_time_s``).  Given N, this
holds for every angle: the projected boundary is at most the perimeter.  N is the caller's.

What is not bounded: routes whose lanes stop short of the shore, lanes at several angles, and
routes of no lanes.  Only the turning bound (and not the time's) then still holds for the lanes
that cross the cross-section whole.
"""

from dataclasses import dataclass
import math

from lake_coverage.boat_model import BoatModel
from lake_coverage.lanes import map_water
import numpy as np
import shapely

#: The arcs of an eroded polygon: pieces per quarter circle.
_QUAD_SEGMENTS = 16
#: An eroded polygon's chords lie inside the true arcs when drawn at r / cos(pi / 4n).
_GROW = 1.0 / math.cos(math.pi / (4 * _QUAD_SEGMENTS))
#: The eroded region of a cross-section's search is widened by this share, so that a turned
#: cross-section's points lie strictly inside the region, never on its boundary.
_EPSILON_SLACK = 1.01


@dataclass(frozen=True)
class LaneRouteBound:
    """
    The least any route of whole lanes at one angle turns and takes, on one navigable region.

    :ivar lanes_across: W, the lanes that cross one cross-section, at the angles where fewest do.
    :ivar turning_deg: 180 (W - 1), degrees.
    :ivar turning_angle_deg: the middle of the interval of lane angles where W is least.
    :ivar lane_length_m: the least total length of the lanes, at the angle of ``time_s``.
    :ivar time_s: the least estimated time, seconds.
    :ivar time_angle_deg: the middle of the interval of lane angles where the time is least.
    :ivar area_m2: the region's area.
    """

    lanes_across: int
    turning_deg: float
    turning_angle_deg: float
    lane_length_m: float
    time_s: float
    time_angle_deg: float
    area_m2: float


def navigable_region(lake_map, clearance_m, points):
    """
    Return the parts of the water a boat centre may be in that a path passes through.

    The navigable region is every point at least ``clearance_m`` from land, from the map's edge
    and from a surveyed shoreline.  Returned are its connected pieces within a millimetre of any
    of ``points`` (grid metres, float array (N, 2)): a shapely geometry in grid metres, within
    the true region (its arcs' chords lie inside the true arcs), so that every bound taken on it
    holds on the true one.  Pieces joined only where the region is a line (a channel exactly two
    clearances wide) are pieces of their own; a path that sails the channel passes through both.
    """
    water = map_water(lake_map)
    region = water.buffer(-clearance_m * _GROW, quad_segs=_QUAD_SEGMENTS) \
        if clearance_m > 0 else water
    pieces = np.array([piece for piece in getattr(region, 'geoms', [region])
                       if isinstance(piece, shapely.Polygon) and not piece.is_empty],
                      dtype=object)
    if len(pieces) == 0:
        return shapely.Polygon()
    visited = shapely.multipoints(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    near = clearance_m * (_GROW - 1.0) + 1e-3
    return shapely.union_all(pieces[shapely.dwithin(pieces, visited, near)])


def _edges(region):
    """Return float array (E, 2): every edge of the region's rings, as vectors."""
    rings = []
    for piece in getattr(region, 'geoms', [region]):
        for ring in (piece.exterior, *piece.interiors):
            rings.append(np.diff(np.asarray(ring.coords), axis=0))
    return np.vstack(rings) if rings else np.zeros((0, 2))


def lanes_on_cross_sections(region, angle_rad, tool_width_m, section_step_m):
    """
    Return the most lanes at ``angle_rad`` that one cross-section of ``region`` is sure to cross.

    Cross-sections run across the lanes, ``section_step_m`` apart along them; each of a
    section's pieces of length l crosses at least ceil(l / w) - 1 lane lines, whatever their
    offset.  A lower bound on the true most: the sections are samples.
    """
    if region.is_empty:
        return 0
    along = np.array([math.cos(angle_rad), math.sin(angle_rad)])
    across = np.array([-along[1], along[0]])
    turned = shapely.transform(region, lambda points: points @ np.column_stack([along, across]))
    min_x, min_y, max_x, max_y = turned.bounds
    positions = np.arange(min_x + section_step_m / 2.0, max_x, section_step_m)
    if len(positions) == 0:
        return 0
    ends = np.stack([np.column_stack([positions, np.full_like(positions, min_y - 1.0)]),
                     np.column_stack([positions, np.full_like(positions, max_y + 1.0)])], axis=1)
    sections = shapely.intersection(shapely.linestrings(ends), turned)
    parts, owners = shapely.get_parts(sections, return_index=True)
    lengths = shapely.length(parts)
    crossed = np.maximum(np.ceil(lengths / tool_width_m - 1e-12) - 1.0, 0.0)
    return int(np.bincount(owners, weights=crossed, minlength=len(positions)).max())


def come_about_time_s(region, tool_width_m, lanes, model=None):
    """
    Return the least time (s) of a route of ``lanes`` whole lanes that comes about after each.

    Its lanes are at least (area - half the tool width x the perimeter) / tool width long, at
    any angle, and its N - 1 come-abouts take pi / yaw rate each.
    """
    model = model or BoatModel()
    if region.is_empty:
        return max(0, lanes - 1) * math.pi / math.radians(model.yaw_rate_dps)
    length = max(0.0, region.area - tool_width_m / 2.0 * region.length) / tool_width_m
    return length / model.speed_mps + max(0, lanes - 1) * math.pi / math.radians(
        model.yaw_rate_dps)


def lane_route_bound(region, tool_width_m, model=None, step_deg=1.0, section_step_m=None):
    """
    Return the LaneRouteBound of ``region`` (``navigable_region``) for a tool and a boat model.

    :param tool_width_m: the lanes' spacing and the tool's width, metres.
    :param model: the ``boat_model.BoatModel`` (its speed and yaw rate); None for the default.
    :param step_deg: the width of each interval of lane angles, degrees; 180 / step_deg of them.
    :param section_step_m: the cross-sections' spacing along the lanes, metres (the tool width
        by default).  A coarser spacing gives a lower, still valid, bound.
    """
    model = model or BoatModel()
    if region.is_empty:
        return LaneRouteBound(0, 0.0, 90.0, 0.0, 0.0, 90.0, 0.0)
    section_step_m = section_step_m or tool_width_m
    half_step = math.radians(step_deg) / 2.0
    min_x, min_y, max_x, max_y = region.bounds
    # Turned about the middle of its bounding box by at most half the step, no point of the
    # region moves farther than its farthest vertex from there times that angle.
    vertices = shapely.get_coordinates(region)
    reach = float(np.hypot(vertices[:, 0] - (min_x + max_x) / 2.0,
                           vertices[:, 1] - (min_y + max_y) / 2.0).max())
    epsilon = reach * half_step * _EPSILON_SLACK
    searched = region.buffer(-epsilon * _GROW, quad_segs=_QUAD_SEGMENTS)
    edges = _edges(region)
    perimeter = float(region.length)
    area = float(region.area)
    come_about_s = math.pi / math.radians(model.yaw_rate_dps)
    fewest = best = None
    for middle_deg in np.arange(step_deg / 2.0, 180.0, step_deg):
        angle = math.radians(middle_deg)
        lanes = lanes_on_cross_sections(searched, angle, tool_width_m, section_step_m)
        projected = float(np.abs(edges @ np.array([math.cos(angle), math.sin(angle)])).sum())
        # Across the whole interval the projection grows by at most the perimeter x the angle.
        length = max(0.0, area - tool_width_m / 2.0 * (projected + perimeter * half_step)) \
            / tool_width_m
        time_s = length / model.speed_mps + max(0, lanes - 1) * come_about_s
        if fewest is None or lanes < fewest[0]:
            fewest = (lanes, float(middle_deg))
        if best is None or time_s < best[0]:
            best = (time_s, length, float(middle_deg))
    return LaneRouteBound(lanes_across=fewest[0], turning_deg=180.0 * max(0, fewest[0] - 1),
                          turning_angle_deg=fewest[1], lane_length_m=best[1], time_s=best[0],
                          time_angle_deg=best[2], area_m2=area)

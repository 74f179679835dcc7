"""
The sailed path: a planned route made into a curve the boat can sail, and measured.

The stage after planning.  A route is a staircase of coverage-cell centres; its waypoints (where
the heading changes) are the corners of a polyline.  ``sail_route`` first sails each diagonal
step that would pass a land corner closer than the clearance round it, through the cell beside
it (``clear_corners``), then replaces each corner by a turn the boat's turning radius allows:

1. a *fillet*: a circular arc of the turning radius tangent to both legs, where its tangent
   length ``r tan(angle / 2)`` fits in half of each leg (a U-turn between lanes one tool width
   apart, at the default radius of half the tool width, is two fillets: a half circle);
2. otherwise a *Dubins turn*: two corners too close for their fillets are taken together, and
   the shortest curve of bounded curvature (OMPL's Dubins state space) joins the first corner,
   heading in, to the last, heading out; a reversal becomes a bulb turn beyond its corner;
3. for a boat that cannot pivot (``BoatModel.can_pivot`` False), a *cut turn*: a Dubins curve
   that begins up to ``CUT_REACH_RADII`` radii before the first corner or ends as far after the
   last, so that it cuts the lane ends short where no turn from the corner itself fits;
4. a turn whose curve would come closer to land than the clearance or leave the navigable
   coverage cells (the grid the boat counts its visits on), or a boat with radius 0, *pivots*
   on the corner instead: two poses at one point.  Pivots are counted in the report.

A boat that can pivot also pivots on a corner whose fillet would leave unswept at least
``SWEEPING_PIVOT_CELLS`` of a cell that the pivot sweeps and nothing else on the path does: the
outer corner of a lane's end at the shore, which a fillet cuts across.

A boat that can pivot also pivots where the Dubins turn would take longer than the pivots
under the time model (``boat_model``): a Dubins turn that loops round a reversal turns far
more than its corners' 180 degrees, at the yaw rate.  Fillets never take longer.

With ``shore_pass`` the path also goes right round every shore where the route first meets it
(``lake_coverage.shore_pass``), in straight legs that keep the clearance and the navigable
cells; a leg that a turn at its end shortens onto cells that are not is sailed cell by cell.
A boat that can pivot pivots on the pass's convex corners (left turns of at least
``SHORE_PIVOT_MIN_TURN_DEG``): a curve there leaves the corner of the water unswept.

Clearance is measured along the whole path, exactly: the distance from every straight piece
of the polyline to every square of a cell that is not water and to the map's edge (shapely's
STRtree of the land squares next to water).  Curves are sampled at most a quarter of the tool
width apart, and the polyline through the samples is the path.

Lengths are metres and angles radians unless a name says otherwise.  Geometry is computed in
the grid's own frame (origin at the map origin, axes along the grid) and returned in the map
frame.
"""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
import math
import os
import time

from lake_coverage.arrays import ragged_ranges
from lake_coverage.boat_model import piece_lengths_and_turns, piece_times, pivot_pieces
from lake_coverage.boat_model import STRAIGHT_TURN_RAD, time_floor_s, turn_radii_m
from lake_coverage.errors import LakeCoverageError
from lake_coverage.geometry import feet_on_segments, without_repeated_poses, wrap_angle
from lake_coverage.lanes import map_water, water_polygon
from lake_coverage.preparation import reachable_from
from lake_coverage.route import measure_route, merge_consecutive_duplicates, waypoints_of
from lake_coverage.shore import segment_geometries, shore_segments
from lake_coverage.shore_pass import merged_in_line, pulled_points, shore_loops
from lake_coverage.simulation import BoatSimulation
import numpy as np
from ompl import base as ompl_base
import shapely

# Lengths in metres are compared with this slack, so that a lane exactly the clearance from the
# shore is not reported as closer by rounding.
_SLACK_M = 1e-9
# The edge of the square tiles swept_area unites pieces in, in tool widths.
_SWEEP_TILE = 128
# The grid, metres, on which swept_area unites again a tile whose union GEOS got wrong.
_SNAP_GRID_M = 1e-6
# Pieces per quarter circle of the buffers of tool_reach.
_REACH_QUAD_SEGMENTS = 16
#: How much further apart than a curve's length over its pieces two of its poses may be, metres.
_CURVE_SLACK_M = 1e-6


@dataclass(frozen=True)
class SailedPath:
    """
    The path the boat sails and its figures.

    :ivar poses: float array (N, 3): x, y (map frame, metres) and yaw (radians) of the path.
    :ivar model: the resolved ``boat_model.BoatModel``.
    :ivar tool_width_m: the width the tool sweeps across the path.
    :ivar clearance_m: the clearance the path must keep from land, metres.
    :ivar length_m: the polyline's length.
    :ivar turning_deg: the sum of the heading changes along the path, degrees.
    :ivar estimated_time_s: ``boat_model.estimated_time_s`` of the poses.
    :ivar turning_time_s: the part of it beyond the length at cruise speed: what the yaw rate
        costs, on curves tighter than speed / yaw rate and on pivots.
    :ivar time_floor_s: ``boat_model.time_floor_s`` of the sweepable area.
    :ivar lowest_clearance_m: the smallest distance from the path to land or the map's edge.
    :ivar too_close_m: metres of path closer to land than ``clearance_m``.
    :ivar fillets: corners turned on an arc of the turning radius.
    :ivar dubins_turns: groups of corners turned on a Dubins curve, cut turns included.
    :ivar cut_turns: of those, the turns that begin before their first corner or end after
        their last (a boat that cannot pivot): they cut a lane end short.
    :ivar pivots: corners turned on the spot.
    :ivar tightest_radius_m: the smallest radius of curvature of a curved piece, or None.
    :ivar sweepable_m2: the navigable water reachable from the start (the route's).
    :ivar swept_m2: the part of it the tool sweeps along the path (``swept_area``).
    :ivar swept_twice_m2: area the tool sweeps more than once, counted as often as it is
        (``swept_area``).
    :ivar corners_cleared: diagonal steps of the route sailed round a land corner instead
        (``clear_corners``).
    :ivar cells: int array (N, 2): the coverage cells the path visits in order, the route's
        with those detours (and the shore loops' cells, with the shore pass).
    :ivar revisits: visits beyond the first of ``cells``.
    :ivar repetition_rate: ``revisits`` / the distinct cells of ``cells``.
    :ivar boat_coverage: the share of the reachable coverage cells the polyline of ``poses``
        enters, counted as the boat node counts them (``simulation.BoatSimulation``).
    :ivar boat_repetition_rate: its visits beyond the first over the cells it enters.
    :ivar smoothing_time_s: wall time of making the path (the land index, clearing corners,
        the turns), seconds.
    :ivar measuring_time_s: wall time of measuring it (clearance, swept area), seconds.
    :ivar tool_reach_m2: the part of the sweepable water the tool can reach at all
        (``tool_reach``): no path sweeps more.
    :ivar shore_loops: the shore rings the path sails right round (``shore_pass``); 0 when it
        was made without the shore pass.
    :ivar shore_corner_pivots: of the pivots, those on the shore pass's convex corners, where
        a boat that can pivot turns on the spot to sweep the corner (``sail_route``).
    :ivar quicker_pivots: of the pivots, those of a boat that can pivot where it could sail a
        Dubins turn that keeps the clearance, but one that would take longer under the time
        model (``sail_route``).
    :ivar sweeping_pivots: of the pivots, those of a boat that can pivot on a corner where a
        fillet fits, but would leave water unswept that only the pivot sweeps: the outer corner
        of a lane's end at the shore (``SWEEPING_PIVOT_CELLS``).
    """

    poses: np.ndarray
    model: object
    tool_width_m: float
    clearance_m: float
    length_m: float
    turning_deg: float
    estimated_time_s: float
    time_floor_s: float
    lowest_clearance_m: float
    too_close_m: float
    fillets: int
    dubins_turns: int
    pivots: int
    tightest_radius_m: object
    sweepable_m2: float
    swept_m2: float
    swept_twice_m2: float
    corners_cleared: int
    cells: np.ndarray
    revisits: int
    repetition_rate: float
    boat_coverage: float = 0.0
    boat_repetition_rate: float = 0.0
    smoothing_time_s: float = 0.0
    measuring_time_s: float = 0.0
    tool_reach_m2: float = 0.0
    turning_time_s: float = 0.0
    shore_loops: int = 0
    cut_turns: int = 0
    shore_corner_pivots: int = 0
    quicker_pivots: int = 0
    sweeping_pivots: int = 0

    @property
    def swept_coverage(self):
        """Return the share of the sweepable water the tool sweeps along the path."""
        return self.swept_m2 / self.sweepable_m2 if self.sweepable_m2 else 0.0

    @property
    def swept_coverage_bound(self):
        """Return the share of the sweepable water the tool can reach: no path's is higher."""
        return self.tool_reach_m2 / self.sweepable_m2 if self.sweepable_m2 else 0.0

    @property
    def time_over_floor(self):
        """Return the estimated time over its floor (1 is the best any route can do)."""
        return self.estimated_time_s / self.time_floor_s if self.time_floor_s else 0.0

    def time_figures(self):
        """
        Return the estimated time, its ratio to the floor, and the floor, as printed.

        Seconds with one decimal and the ratio with three (``format_figure``): a speed of
        1e300 m/s gives a floor of about 1e-299 s, which those decimals would print as 0.0,
        and a ratio of 301 digits.
        """
        return (format_figure(self.estimated_time_s, 1), format_figure(self.time_over_floor, 3),
                format_figure(self.time_floor_s, 1))

    @property
    def unsailable_pivots(self):
        """
        Return (how many, the first's map-frame x and y) of the pivots the boat cannot sail.

        A boat that cannot pivot still gets a pivot where no curve fits (a dead end narrower
        than its turning circle): it must turn there some other way, by reversing, say.  For a
        boat that can pivot, and a path without pivots, (0, None).
        """
        if self.model.can_pivot or not self.pivots:
            return 0, None
        first = pivot_pieces(self.poses)[0]
        return self.pivots, (float(self.poses[first, 0]), float(self.poses[first, 1]))

    def report(self):
        """Return the figures (no poses) as a plain dictionary, for JSON and logs."""
        return {
            'boat_model': self.model.as_dict(),
            'estimated_time_s': self.estimated_time_s,
            'turning_time_s': self.turning_time_s,
            'time_floor_s': self.time_floor_s,
            'time_over_floor': self.time_over_floor,
            'length_m': self.length_m,
            'turning_deg': self.turning_deg,
            'clearance_m': self.clearance_m,
            'lowest_clearance_m': self.lowest_clearance_m,
            'too_close_m': self.too_close_m,
            'fillets': self.fillets,
            'dubins_turns': self.dubins_turns,
            'cut_turns': self.cut_turns,
            'pivots': self.pivots,
            'unsailable_pivots': self.unsailable_pivots[0],
            'tightest_radius_m': self.tightest_radius_m,
            'sweepable_m2': self.sweepable_m2,
            'swept_m2': self.swept_m2,
            'swept_coverage': self.swept_coverage,
            'tool_reach_m2': self.tool_reach_m2,
            'swept_coverage_bound': self.swept_coverage_bound,
            'swept_twice_m2': self.swept_twice_m2,
            'corners_cleared': self.corners_cleared,
            'shore_loops': self.shore_loops,
            'shore_corner_pivots': self.shore_corner_pivots,
            'quicker_pivots': self.quicker_pivots,
            'sweeping_pivots': self.sweeping_pivots,
            'revisits': self.revisits,
            'repetition_rate': self.repetition_rate,
            'boat_coverage': self.boat_coverage,
            'boat_repetition_rate': self.boat_repetition_rate,
            'smoothing_time_s': self.smoothing_time_s,
            'measuring_time_s': self.measuring_time_s,
        }

    def as_dict(self):
        """Return the JSON ``path`` section: the frame and the points [x, y, yaw]."""
        return {'frame': 'map', 'points': self.poses.tolist()}


def format_figure(value, decimals):
    """
    Return ``value`` with ``decimals`` decimals and thousands separators, where that is legible.

    A value of a billion or more, one too small to show in those decimals (but not 0), and
    one not finite are given to 3 significant digits, with an exponent where one is needed.
    """
    magnitude = abs(value)
    if not math.isfinite(value) or magnitude >= 1e9 or 0 < magnitude < 0.5 * 10.0 ** -decimals:
        return f'{value:.3g}'
    return f'{value:,.{decimals}f}'


class LandClearance:
    """
    Exact distances from segments to land: the squares of the cells that are not water.

    Only squares of land cells that touch water (by a side or a corner) are kept: the nearest
    land to any point on water is one of them.  The map's edge counts as land.

    :param water: bool [y, x], the map's water.
    :param resolution: metres per map cell.
    :param shore: None, or the surveyed open water in grid metres (``LakeMap.shore``): its
        shoreline's segments count as land too.
    """

    def __init__(self, water, resolution, shore=None):
        water = np.asarray(water, dtype=bool)
        height, width = water.shape
        self.resolution = float(resolution)
        padded = np.pad(water, 1, constant_values=False)
        near_water = np.zeros_like(water)
        for dy in (0, 1, 2):
            for dx in (0, 1, 2):
                near_water |= padded[dy:dy + height, dx:dx + width]
        rows, columns = np.nonzero(~water & near_water)
        boxes = list(shapely.box(columns * resolution, rows * resolution,
                                 (columns + 1) * resolution, (rows + 1) * resolution))
        edge = shapely.LinearRing([(0, 0), (width * resolution, 0),
                                   (width * resolution, height * resolution),
                                   (0, height * resolution)])
        shoreline = [] if shore is None else list(shore_segments(shore))
        self.land = np.array(boxes + [edge] + shoreline, dtype=object)
        self.tree = shapely.STRtree(self.land)

    def distances(self, points, within_m=None):
        """
        Return the distance to land of each piece of the polyline ``points`` (M, 2).

        :param within_m: None, or metres: a piece further than this from land is given inf,
            and the others their exact distance.  Only the land that near is measured: on
            reservoir-1600's path of 42,647 pieces, 0.16 s within its clearance and a tenth
            of a cell, against 0.85 s for every piece's nearest land.
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        pieces = shapely.points(points) if len(points) == 1 else \
            segment_geometries(points[:-1], points[1:])
        if within_m is None:
            return self._nearest(pieces)
        near, land = self.tree.query(pieces, predicate='dwithin', distance=within_m)
        distance = np.full(len(pieces), np.inf)
        np.minimum.at(distance, near, shapely.distance(pieces[near], self.land[land]))
        return distance

    def lowest_distance(self, points, near_m, near_distances=None):
        """
        Return the least distance to land of the polyline ``points`` (M, 2), exactly.

        ``near_m`` is a guess at it (the clearance the path keeps): only the land within it of
        the path is measured (``distances``), and all of it when none is that near.
        ``near_distances``: ``distances(points, within_m=near_m)``, when the caller has them.
        """
        if near_distances is None:
            near_distances = self.distances(points, within_m=near_m)
        nearest = near_distances.min()
        return float(nearest if np.isfinite(nearest) else self.distances(points).min())

    def point_distances(self, points):
        """Return the distance to land of each point (K, 2)."""
        return self._nearest(shapely.points(np.asarray(points, dtype=np.float64).reshape(-1, 2)))

    def segment_distances(self, starts, ends):
        """Return the distance to land of each segment from ``starts`` to ``ends`` (K, 2)."""
        return self._nearest(segment_geometries(starts, ends))

    def segments_within(self, starts, ends, clearance_m):
        """
        Tell which segments from ``starts`` to ``ends`` come closer to land than the clearance.

        A segment exactly ``clearance_m`` away (a lane along the shore) keeps it.
        """
        segments = segment_geometries(starts, ends)
        found = np.zeros(len(segments), dtype=bool)
        pairs = self.tree.query(segments, predicate='dwithin', distance=clearance_m - _SLACK_M)
        found[pairs[0]] = True
        return found

    def _nearest(self, pieces):
        indices, found = self.tree.query_nearest(pieces, return_distance=True)
        distance = np.full(len(pieces), np.inf)
        np.minimum.at(distance, indices[0], found)
        return distance

    def too_close_m(self, points, clearance_m, distances=None):
        """
        Return the length of the polyline ``points`` closer to land than ``clearance_m``.

        :param distances: ``self.distances(points)``, when the caller has them already.
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(points) < 2:
            return 0.0
        if distances is None:
            distances = self.distances(points)
        close = np.flatnonzero(distances < clearance_m - _SLACK_M)
        total = 0.0
        for index in close:
            piece = shapely.LineString(points[index:index + 2])
            near = self.land[self.tree.query(piece, predicate='dwithin', distance=clearance_m)]
            # The land's clearance zone; arcs of its corners in 64 chords a quarter circle.
            zone = shapely.union_all(shapely.buffer(near, clearance_m, quad_segs=64))
            total += shapely.length(shapely.intersection(piece, zone))
        return float(total)

    def pieces_within(self, points, clearance_m):
        """
        Tell which pieces of the polyline ``points`` come closer to land than the clearance.

        Bool, one per piece from ``points[i]`` to ``points[i + 1]``; a single point is one
        piece of no length.
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        if len(points) == 1:
            points = np.vstack([points, points])
        return self.segments_within(points[:-1], points[1:], clearance_m)

    def clear(self, points, clearance_m):
        """Tell whether the whole polyline ``points`` keeps ``clearance_m`` from land."""
        return not self.pieces_within(points, clearance_m).any()


def sail_route(route, lake_map, model, shore_pass=False, visited=None):
    """
    Return the SailedPath of a CoverageRoute for the boat of ``model``.

    :param route: a ``route.CoverageRoute`` (its grid places the coverage cells on the map).
    :param lake_map: the LakeMap the route was planned on: its water is what the path keeps
        clear of.
    :param model: a ``boat_model.BoatModel``; a turning radius of None is half the tool width.
        The path turns no tighter than its ``path_turn_radius_m`` (wider in a current).
    :param shore_pass: also sail once right round every shore of the covered water, where
        the route first meets it (``shore_pass``).
    :param visited: None, or bool [y, x] over the route's coverage grid: the cells a boat has
        sailed already, for the rest of a path after a replan.  With ``shore_pass``, only the
        shores none of whose cells it has visited are sailed round (``shore_pass.shore_loops``).
    :raises PlanningInputError: for a bad model (``BoatModel.resolved``).
    """
    return smooth_route(route, lake_map, model, shore_pass, visited).measured()


def smooth_route(route, lake_map, model, shore_pass=False, visited=None):
    """
    Return the SmoothedPath of ``sail_route``: the path made, not yet measured.

    For a caller that needs only the path (its ``poses``): measuring it (the swept area, the
    clearance along it, the cells the boat counts) takes longer than making it.

    :raises PlanningInputError: for a bad model (``BoatModel.resolved``).
    """
    model = model.resolved(route.grid.boat.tool_width_m)
    began = time.perf_counter()
    *parts, shore_loops = _smooth(route, lake_map, model, shore_pass, visited)
    return SmoothedPath(route, lake_map, model, *parts, time.perf_counter() - began,
                        shore_loops)


@dataclass
class SmoothedPath:
    """
    A route's sailed path, made and not yet measured (``smooth_route``).

    :ivar model: the resolved ``boat_model.BoatModel`` it was made for.
    :ivar land: the ``LandClearance`` of ``lake_map``.
    :ivar cells: the route's cells after ``clear_corners`` (with the shore loops' cells, when
        made with the shore pass), and ``corners_cleared`` the steps it replaced.
    :ivar builder: the ``_PathBuilder`` that made it (its counts of fillets, Dubins turns and
        pivots).
    :ivar local: its poses in grid metres; ``poses`` in the map frame.
    :ivar smoothing_time_s: wall time of making it, seconds.
    :ivar shore_loops: the shore rings it sails round (``shore_pass.shore_loops``), or 0.
    """

    route: object
    lake_map: object
    model: object
    land: object
    cells: np.ndarray
    corners_cleared: int
    builder: object
    local: np.ndarray
    smoothing_time_s: float
    shore_loops: int = 0

    @property
    def poses(self):
        """Return the path in the map frame: N x 3 of x, y, yaw."""
        return _to_map_frame(self.local, self.lake_map.origin)

    def measured(self):
        """Return the SailedPath of this path, its figures measured, as ``sail_route`` does."""
        route, lake_map, model = self.route, self.lake_map, self.model
        land, cells, corners_cleared, builder, local = (
            self.land, self.cells, self.corners_cleared, self.builder, self.local)
        tool_width = route.grid.boat.tool_width_m
        clearance_m = route.grid.boat.clearance_m
        began = time.perf_counter()
        sailed_metrics = measure_route(cells, route.grid.navigable, tool_width)
        lengths, turns = piece_lengths_and_turns(local)
        times = piece_times(local, model)
        sweepable = sweepable_water(route.grid.navigable, route.start, tool_width)
        swept, swept_twice = swept_area(local, tool_width, sweepable)
        reach = tool_reach(sweepable, lake_map, clearance_m, tool_width)
        poses = self.poses
        # The cells the boat node counts along this path: the path crosses only navigable cells.
        boat = BoatSimulation(route.grid.lake_map)
        try:
            boat.start_path(poses[:, :2])
        except ValueError as error:
            raise LakeCoverageError(f'the sailed path is not one the boat can count: {error} '
                                    '(a defect of the sailing stage; please report it)') from None
        boat.advance(math.inf, 1.0)
        # Exact within the clearance and a tenth of a cell, which the lanes along a shore
        # keep; a piece further away is neither too close nor, unless all are, the lowest.
        near_m = clearance_m + 0.1 * land.resolution
        distances = land.distances(local[:, :2], within_m=near_m)
        lowest = land.lowest_distance(local[:, :2], near_m, distances)
        radii = turn_radii_m(local)
        return SailedPath(
            poses=poses,
            model=model,
            tool_width_m=tool_width,
            clearance_m=clearance_m,
            length_m=float(lengths.sum()),
            turning_deg=float(np.degrees(turns.sum())),
            estimated_time_s=float(times.sum()),
            time_floor_s=time_floor_s(route.sweep.sweepable_m2, tool_width, model),
            lowest_clearance_m=lowest,
            too_close_m=land.too_close_m(local[:, :2], clearance_m, distances),
            fillets=builder.fillets,
            dubins_turns=builder.dubins_turns,
            cut_turns=builder.cut_turns,
            pivots=builder.pivots,
            tightest_radius_m=float(radii.min()) if len(radii) else None,
            sweepable_m2=float(sweepable.area),
            swept_m2=swept,
            swept_twice_m2=swept_twice,
            corners_cleared=corners_cleared,
            cells=cells,
            revisits=sailed_metrics.revisits,
            repetition_rate=sailed_metrics.repetition_rate,
            boat_coverage=boat.progress(),
            boat_repetition_rate=boat.repetition_rate(),
            smoothing_time_s=self.smoothing_time_s,
            measuring_time_s=time.perf_counter() - began,
            tool_reach_m2=float(reach.area),
            turning_time_s=float((times - lengths / model.speed_mps).sum()),
            shore_loops=self.shore_loops,
            shore_corner_pivots=builder.chosen_pivots,
            quicker_pivots=builder.quicker_pivot_count(),
            sweeping_pivots=builder.sweeping_pivots,
        )


def _smooth(route, lake_map, model, shore_pass=False, visited=None):
    """
    Return (land, cells, corners cleared, the _PathBuilder, its poses, shore loops).

    The poses are in grid metres; the shore loops are counted, 0 without the shore pass.
    """
    tool_width = route.grid.boat.tool_width_m
    clearance_m = route.grid.boat.clearance_m
    navigable = route.grid.navigable
    land = LandClearance(lake_map.water, lake_map.resolution, lake_map.shore)

    def cleared(cells):
        return clear_corners(cells, navigable, land, clearance_m, tool_width,
                             lake_map.shore is not None)

    def path(corners, on_loop=None):
        pivot_at = None
        if on_loop is not None and model.can_pivot:
            pivot_at = on_loop & _convex_corners(corners)
        # With the shore pass too: a replanned rest goes round only the shores the boat has
        # not met, and the corners its loops sweep are found swept.
        sweeping_pivot_m2 = SWEEPING_PIVOT_CELLS * tool_width ** 2 if model.can_pivot else None
        builder = _PathBuilder(corners, model.path_turn_radius_m, tool_width / 4.0, land,
                               clearance_m, navigable, tool_width, not model.can_pivot,
                               pivot_at, model if model.can_pivot else None, sweeping_pivot_m2)
        return builder, builder.build()

    def finished(builder, poses):
        poses = builder.pivot_where_fillets_miss(poses)
        # A replanned rest starts on the boat's own cell, swept already.
        poses = _on_to_end_cells_edges(poses, land, clearance_m, navigable, tool_width,
                                       from_start=visited is None)
        # Two fillets that meet give their common end twice: a piece of no length and no
        # turn, which a follower may take for a pivot, or for a heading of atan2(0, 0).
        return without_repeated_poses(poses)

    cells, corners_cleared = cleared(route.cells)
    if not shore_pass:
        builder, poses = path((waypoints_of(cells) + 0.5) * tool_width)
        return land, cells, corners_cleared, builder, finished(builder, poses), 0

    def legs_ok(starts, ends):
        return ~land.segments_within(starts, ends, clearance_m) & on_navigable_cells(
            list(np.stack([starts, ends], axis=1)), navigable, tool_width)
    cells, points, kept, on_loop, cleared_on_pass, loops = _with_shore_pass(
        route, cells, cleared, legs_ok, visited)
    while True:
        builder, poses = path(points[kept], on_loop[kept])
        # A leg that keeps to navigable cells from end to end may not where the turns at its
        # ends shorten it: the boat counts the cells between the ends of what is left.  Such a
        # leg gets back the points it left out.
        restored = _legs_off_cells(points[kept], poses, navigable, tool_width)
        kept_at = np.flatnonzero(kept)
        for leg in restored:
            kept[kept_at[leg]:kept_at[leg + 1]] = True
        if np.count_nonzero(kept) == len(kept_at):
            return (land, cells, corners_cleared + cleared_on_pass, builder,
                    finished(builder, poses), loops)


def _on_to_end_cells_edges(poses, land, clearance_m, navigable, tool_width, from_start=True):
    """
    Return ``poses`` (N, 3, grid metres) sailed on past their last pose, and back from their first.

    The tool sweeps only the water it passes over, so a path that ends on its last cell's
    centre leaves the half of that cell ahead unswept, and one that begins on its first
    cell's centre the half behind.  Each end goes on along its heading toward the cell's
    edge: by up to half a tool width less a micrometre, so that the pose stays in its cell, and
    no further than the straight piece keeps ``clearance_m`` from land and to navigable cells.
    ``from_start`` False leaves the first pose where it is.
    """
    ends = [(-1, 1.0)] + ([(0, -1.0)] if from_start else [])
    for index, sign in ends:
        x, y, yaw = poses[index]
        step = sign * np.array([math.cos(yaw), math.sin(yaw)])

        def fits(length):
            piece = np.array([[x, y], [x, y] + length * step])
            return land.clear(piece, clearance_m) and \
                bool(on_navigable_cells([piece], navigable, tool_width)[0])
        length = tool_width / 2.0 - 1e-6
        if not fits(length):
            low, high = 0.0, length
            for _ in range(24):  # to about 1e-7 of the tool width
                middle = (low + high) / 2.0
                low, high = (middle, high) if fits(middle) else (low, middle)
            length = low
        if length <= _SLACK_M:
            continue
        pose = np.array([[x + length * step[0], y + length * step[1], yaw]])
        neighbour = None if len(poses) < 2 else poses[-2] if index == -1 else poses[1]
        if neighbour is not None and neighbour[2] == yaw and \
                math.hypot(neighbour[0] - x, neighbour[1] - y) > _SLACK_M:
            # The end of a straight run: a straight run is two poses still.
            poses = poses.copy()
            poses[index] = pose[0]
        else:
            poses = np.vstack([poses, pose] if index == -1 else [pose, poses])
    return poses


def _legs_off_cells(corners, poses, navigable, cell_m):
    """
    Return the legs (index of their first corner) whose straight pieces leave the cells.

    :param corners: (K, 2) the corners the path was built on; ``poses`` (N, 3) the path.
    """
    pieces = np.stack([poses[:-1, :2], poses[1:, :2]], axis=1)
    pieces = pieces[np.hypot(*(pieces[:, 1] - pieces[:, 0]).T) > _SLACK_M]
    if not len(pieces):
        return []
    failed = pieces[~on_navigable_cells(list(pieces), navigable, cell_m)]
    legs = set()
    for piece in failed:
        # The leg the piece lies on: the nearest to its middle.
        _, distances = feet_on_segments(piece.mean(axis=0), corners[:-1], corners[1:])
        legs.add(int(np.argmin(distances)))
    return sorted(legs)


#: A boat that can pivot pivots on a corner where that sweeps at least this share of a
#: coverage cell that its fillet leaves unswept (``_PathBuilder.pivot_where_fillets_miss``).
#: On the default boat's lane ends a fillet leaves either none of the sector or about 0.11
#: of a cell; on the quick lakes thresholds of 0.02 to 0.08 pivot the same corners
#: (docs/sailing.md).
SWEEPING_PIVOT_CELLS = 0.02


#: The shore pass is sailed in straight legs that pass within this many tool widths of its
#: cells' centres.  Not enough for a staircase shore at 45 degrees, whose centres a straight
#: leg passes at 1 / sqrt(2) of a cell: such a leg cuts the steps' convex corners, and the tool
#: leaves them unswept, so a staircase is sailed step by step, pivoting on its corners.  At
#: 0.75, slopes and all, the benchmark suite's mean swept coverage with the pass was 99.62 %
#: against 99.78 % now, for 2.0 % less time (docs/sailing.md).
SHORE_PASS_TOLERANCE = 0.5


def _convex_corners(corners):
    """
    Return bool per corner of a polyline: it turns left by ``SHORE_PIVOT_MIN_TURN_DEG`` or more.

    On a shore loop, which keeps the water on its left, those are the convex corners of the
    water, whose outer corner only a pivot sweeps.  The polyline's ends are not corners.
    """
    convex = np.zeros(len(corners), dtype=bool)
    if len(corners) > 2:
        legs = np.diff(corners, axis=0)
        headings = np.arctan2(legs[:, 1], legs[:, 0])
        least = math.radians(SHORE_PIVOT_MIN_TURN_DEG) - STRAIGHT_TURN_RAD
        convex[1:-1] = wrap_angle(np.diff(headings)) >= least
    return convex


#: A boat that can pivot pivots on the shore pass's left turns of at least this many degrees.
SHORE_PIVOT_MIN_TURN_DEG = 45.0


def _with_shore_pass(route, cells, cleared, legs_ok, visited=None):
    """
    Return the route with its shore loops in it: cells, points, kept, on loop, cleared, loops.

    :param cells: the route's cells after ``clear_corners``; ``cleared`` clears the corners of
        a run of cells (``clear_corners`` with the route's grid and land); ``legs_ok`` tells
        which straight legs keep the clearance and the navigable cells; ``visited`` as
        ``sail_route`` has it.
    :returns: the cells sailed (the route's with each loop's between); every point the path
        may turn at, in grid metres (the route's waypoints, each loop's cell centres) and which
        of them it does (``kept``: on a loop those ``pulled_points`` keeps); which of them are
        a loop's (``on loop``); the diagonal steps of the loops sailed round a land corner; the
        loops' count.
    """
    tool_width = route.grid.boat.tool_width_m
    navigable = route.grid.navigable
    sailed_cells, points, kept, on_loops, count, begin = [], [], [], [], 0, 0
    loops = shore_loops(cells, reachable_from(navigable, tuple(route.start)), visited)
    for at, loop in loops:
        # The route up to the loop's cell, then the loop from that cell back to it; where
        # they meet, the loop's point.
        sailed_cells.append(cells[begin:at])
        waypoints = (waypoints_of(cells[begin:at + 1]) + 0.5) * tool_width
        points.append(waypoints[:-1])
        kept.append(np.ones(len(waypoints) - 1, dtype=bool))
        on_loops.append(np.zeros(len(waypoints) - 1, dtype=bool))
        loop_cells, loop_count = cleared(loop)
        count += loop_count
        centres = (loop_cells + 0.5) * tool_width
        sailed_cells.append(loop_cells[:-1])
        points.append(centres[:-1])
        pulled = np.zeros(len(centres), dtype=bool)
        pulled[pulled_points(centres, legs_ok, SHORE_PASS_TOLERANCE * tool_width)] = True
        kept.append(pulled[:-1])
        on_loops.append(np.ones(len(centres) - 1, dtype=bool))
        begin = at
    sailed_cells.append(cells[begin:])
    waypoints = (waypoints_of(cells[begin:]) + 0.5) * tool_width
    points.append(waypoints)
    kept.append(np.ones(len(waypoints), dtype=bool))
    on_loops.append(np.zeros(len(waypoints), dtype=bool))
    points, kept = np.vstack(points), np.concatenate(kept)
    # Where the path runs straight on through a loop's cell it does not turn there.
    at = np.flatnonzero(kept)
    kept[:] = False
    kept[at[merged_in_line(points[at], np.arange(len(at)), legs_ok)]] = True
    return np.vstack(sailed_cells), points, kept, np.concatenate(on_loops), count, len(loops)


def clear_corners(cells, navigable, land, clearance_m, cell_m, every_diagonal=False):
    """
    Return the route with no diagonal step closer to land than the clearance, and their count.

    A diagonal step between two cell centres passes the corner the four cells share; where one
    of the two cells beside it is not navigable, that corner may be land's.  Such a step, when
    it comes closer to land than ``clearance_m``, is sailed as two straight steps through the
    other cell beside it (navigable, or the step would slip between two obstacles), the first of
    the two whose steps keep the clearance.  A step with no such way round is kept, and shows in
    ``too_close_m``.

    :param cells: int array (N, 2) of (x, y) coverage cells of ``cell_m`` metres.
    :param every_diagonal: measure every diagonal step, not only those beside a cell that is not
        navigable: on a map with a surveyed shoreline, whose corners are anywhere.
    :returns: (cells, steps replaced); the cells visit each detour's cell, so that the boat's
        count of visits is that of the path it sails.
    """
    cells = merge_consecutive_duplicates(cells)
    steps = np.diff(cells, axis=0)
    diagonal = np.flatnonzero((steps[:, 0] != 0) & (steps[:, 1] != 0)) if len(steps) else []
    if len(diagonal) == 0:
        return cells, 0
    # Only a step with a cell beside it that is not navigable cuts a corner; the others keep
    # to navigable squares, and the path's measured clearance covers them.
    begin, end = cells[diagonal], cells[diagonal + 1]
    beside = navigable[begin[:, 1], end[:, 0]] & navigable[end[:, 1], begin[:, 0]]
    if not every_diagonal:
        diagonal = diagonal[~beside]
    if len(diagonal) == 0:
        return cells, 0
    centres = (cells + 0.5) * cell_m
    too_close = land.segments_within(centres[diagonal], centres[diagonal + 1], clearance_m)
    # Both ways round each such step, checked together: two straight steps each.
    steps_round = []
    for index in diagonal[too_close]:
        (x0, y0), (x1, y1) = cells[index], cells[index + 1]
        steps_round += [(int(index), (x, y)) for x, y in ((x1, y0), (x0, y1))
                        if navigable[y, x]]
    detours = {}
    if steps_round:
        via = (np.array([cell for _, cell in steps_round]) + 0.5) * cell_m
        before = centres[[index for index, _ in steps_round]]
        after = centres[[index + 1 for index, _ in steps_round]]
        blocked = land.segments_within(np.vstack([before, via]), np.vstack([via, after]),
                                       clearance_m)
        blocked = blocked[:len(via)] | blocked[len(via):]
        for (index, cell), closed in zip(steps_round, blocked):
            if not closed and index not in detours:
                detours[index] = cell
    if not detours:
        return cells, 0
    pieces, begin = [], 0
    for index, cell in sorted(detours.items()):
        pieces += [cells[begin:index + 1], np.array([cell])]
        begin = index + 1
    pieces.append(cells[begin:])
    return np.concatenate(pieces), len(detours)


def sweepable_water(navigable, start, cell_m):
    """
    Return the navigable water reachable from ``start`` as one shapely geometry (grid frame).

    :param navigable: bool [y, x] over coverage cells of ``cell_m`` metres.
    """
    return water_polygon(reachable_from(navigable, tuple(start)), cell_m)


def tool_reach(sweepable, lake_map, clearance_m, tool_width):
    """
    Return the part of ``sweepable`` the tool can reach at all, from anywhere the boat may be.

    The boat's centre keeps ``clearance_m`` from land, from the map's edge and from a surveyed
    shoreline; the tool is a segment of ``tool_width`` centred on it, so every point it sweeps
    is within half the tool width of such a centre.  What lies farther (a strip along a straight
    shore where the hull is wider than the tool, the corners of the water beside a convex
    shore) no path sweeps, and the area returned bounds every path's swept area from above.  It
    is an upper bound in its arithmetic too: the centres are taken a millimetre per metre of
    map cell nearer land than the clearance (a channel exactly two clearances wide keeps its
    centre line), and half the tool width is widened so that the buffer's polygon holds the
    circle's.

    :param sweepable: the sweepable water (``sweepable_water``), in grid metres.
    :param lake_map: the LakeMap the path was planned on (its water and ``shore``).
    """
    water = map_water(lake_map)
    slack = 1e-3 * lake_map.resolution
    centres = water.buffer(-max(0.0, clearance_m - slack), quad_segs=_REACH_QUAD_SEGMENTS) \
        if clearance_m > slack else water
    # A polygon of n pieces per quarter circle holds the circle when drawn at r / cos(pi / 4n).
    reach = centres.buffer(tool_width / 2.0 / math.cos(math.pi / (4 * _REACH_QUAD_SEGMENTS)),
                           quad_segs=_REACH_QUAD_SEGMENTS)
    return shapely.intersection(sweepable, reach)


def tool_pieces(poses, tool_width):
    """
    Return what the tool sweeps along a pose path, as an object array of shapely polygons.

    The tool is a segment of ``tool_width``, across the heading and centred on the path.  Along
    a piece between two poses it sweeps the quadrilateral between its positions at both ends;
    on a pivot it sweeps the two sectors its halves turn through.  The pieces overlap where
    the path sweeps the same water twice.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    half = tool_width / 2.0
    normals = np.column_stack([-np.sin(poses[:, 2]), np.cos(poses[:, 2])]) * half
    left, right = poses[:, :2] + normals, poses[:, :2] - normals
    lengths, turns = piece_lengths_and_turns(poses)
    moving = lengths > _SLACK_M
    index = np.flatnonzero(moving)
    rings = np.stack([left[index], left[index + 1], right[index + 1], right[index]], axis=1)
    quads = shapely.polygons(rings)
    # A quadrilateral whose tool positions cross (a curve tighter than half the tool) is valid
    # as the two triangles it folds into.  A convex one (its corners all turn one way) is
    # valid as it is, and most are.
    edges = np.roll(rings, -1, axis=1) - rings
    following = np.roll(edges, -1, axis=1)
    corner_turns = edges[..., 0] * following[..., 1] - edges[..., 1] * following[..., 0]
    folded = ~((corner_turns > 0).all(axis=1) | (corner_turns < 0).all(axis=1))
    quads[folded] = shapely.make_valid(quads[folded])
    pieces = [quads]
    at = np.flatnonzero(~moving & (turns > STRAIGHT_TURN_RAD))
    pivot_turns = wrap_angle(poses[at + 1, 2] - poses[at, 2])
    rim_points = np.maximum(2, np.ceil(np.abs(pivot_turns) * 16)).astype(np.int64)
    # The pivots' sectors, those of one count of rim points at a time.
    for count in np.unique(rim_points):
        of_count = rim_points == count
        centres = poses[at[of_count], :2]
        angles = poses[at[of_count], 2][:, None] + \
            pivot_turns[of_count][:, None] * np.linspace(0.0, 1.0, count)[None, :]
        rims = np.stack([-np.sin(angles), np.cos(angles)], axis=2) * half
        for side in (1.0, -1.0):
            pieces.append(shapely.polygons(np.concatenate(
                [centres[:, None, :], centres[:, None, :] + side * rims], axis=1)))
    return np.concatenate(pieces)


def swept_area(poses, tool_width, water):
    """
    Return what the tool sweeps of ``water`` along a pose path: (once or more, more than once).

    The tool sweeps the pieces of ``tool_pieces``.  Areas are square metres: the first is of
    ``water``; the second counts area swept n times n - 1 times, wherever the tool sweeps it
    (over the water within the clearance too).
    """
    pieces = tool_pieces(poses, tool_width)
    if not len(pieces):
        return 0.0, 0.0
    # The union of every piece, tile by tile: square tiles of _SWEEP_TILE tool widths part the
    # plane, so the areas add up exactly, and many small unions cost less than one large one.
    tile = _SWEEP_TILE * tool_width
    minx, miny, maxx, maxy = shapely.total_bounds(pieces)
    corners_x, corners_y = np.meshgrid(np.arange(minx, maxx, tile), np.arange(miny, maxy, tile))
    corners_x, corners_y = corners_x.ravel(), corners_y.ravel()
    tiles = shapely.box(corners_x, corners_y, corners_x + tile, corners_y + tile)
    tile_of, piece_of = shapely.STRtree(pieces).query(tiles, predicate='intersects')
    order = np.argsort(tile_of, kind='stable')
    tile_of, piece_of = tile_of[order], piece_of[order]
    starts = np.flatnonzero(np.r_[True, np.diff(tile_of) != 0])
    tiles = tiles[tile_of[starts]]
    groups = np.split(piece_of, starts[1:])
    # GEOS runs without the GIL: the tiles' unions run on every core, in order.
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        unions = np.array(list(pool.map(lambda group: shapely.union_all(pieces[group]),
                                        groups)), dtype=object)
    for index in _unions_missing_pieces(unions, tiles, pieces, piece_of, starts):
        unions[index] = _polygons(shapely.union_all(pieces[groups[index]],
                                                    grid_size=_SNAP_GRID_M))
    unions = shapely.intersection(unions, tiles)
    water_in_tiles = shapely.intersection(water, tiles)
    swept = float(shapely.area(shapely.intersection(unions, water_in_tiles)).sum())
    twice = float(shapely.area(pieces).sum()) - float(shapely.area(unions).sum())
    return swept, max(0.0, twice)


def _unions_missing_pieces(unions, tiles, pieces, piece_of, starts):
    """
    Return the indices of the tiles' unions that leave out a point inside one of their pieces.

    GEOS's floating-point overlay (3.14.1) can unite two rectangles that share a long slanted
    edge into one of them (libgeos/geos#1344): lanes a tool width apart, sailed in a frame
    turned to them, do.  Each piece's centroid, in the tile it lies in, must be in that tile's
    union; a union that leaves one out is wrong, and is united again on a grid.
    """
    # A piece's centroid is inside it, the pieces being convex but for a few folded ones
    # (``tool_pieces``), whose union is then checked again for nothing.
    inner = shapely.centroid(pieces)
    x, y = shapely.get_x(inner)[piece_of], shapely.get_y(inner)[piece_of]
    group_of = np.repeat(np.arange(len(starts)), np.diff(np.r_[starts, len(piece_of)]))
    low_x, low_y, high_x, high_y = shapely.bounds(tiles)[group_of].T
    in_tile = (x >= low_x) & (x < high_x) & (y >= low_y) & (y < high_y)
    shapely.prepare(unions)
    held = shapely.contains_xy(unions[group_of[in_tile]], x[in_tile], y[in_tile])
    return np.unique(group_of[in_tile][~held]).tolist()


def _polygons(geometry):
    """Return the polygons of ``geometry``: a union on a grid can leave lines and points."""
    if geometry.geom_type in ('Polygon', 'MultiPolygon'):
        return geometry
    return shapely.MultiPolygon([part for part in shapely.get_parts(geometry)
                                 if part.geom_type == 'Polygon'])


def _to_map_frame(local, origin):
    origin_x, origin_y, yaw = origin
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    x, y = local[:, 0], local[:, 1]
    return np.column_stack([origin_x + cos_yaw * x - sin_yaw * y,
                            origin_y + sin_yaw * x + cos_yaw * y,
                            wrap_angle(local[:, 2] + yaw)])


#: A boat that cannot pivot may begin a turn up to this many turning radii before its corner,
#: or end it as far after.  On ragged-2000 (the benchmark's) with the default boat, 3 radii
#: left 616 corners pivoting, 6 left 179 and 12 as many; 6 took no longer than 3 (1.7 s).
CUT_REACH_RADII = 6.0


def _cut_pairs(step, step_m):
    """
    Return the (cut in, cut out) pairs, metres, whose larger cut is ``step`` steps of ``step_m``.

    Each cut is a whole number of steps; the pairs of the least sum come first, and of
    those the most even (where two are as even, the one that cuts the leg in less).
    """
    cuts = [(other * step_m, step * step_m) for other in range(step + 1)]
    pairs = cuts + [(cut_out, cut_in) for cut_in, cut_out in cuts if cut_in != cut_out]
    return sorted(pairs, key=lambda pair: (pair[0] + pair[1], abs(pair[0] - pair[1])))


#: The turn of a corner that ``_PathBuilder.pivot_at`` makes pivot.
_CHOSEN_PIVOT = object()
#: The turn of a corner pivoted for the water a fillet leaves (``sweeping_pivot_m2``).
_SWEEPING_PIVOT = object()


def _pivots(turn):
    """Tell whether a group's turn is pivots on its corners: none fits, or one was chosen."""
    return turn is None or turn is _CHOSEN_PIVOT or turn is _SWEEPING_PIVOT


#: ``outer_sectors_unswept`` samples each sector at this many radii and this many headings.
_SECTOR_RADII, _SECTOR_HEADINGS = 3, 4


def outer_sectors_unswept(corners, headings_in, turns, poses, tool_width):
    """
    Return, per corner, about how much of its outer sector a path leaves unswept, in m2.

    The outer sector of a corner is what the tool's half on the outside of the turn sweeps
    when the boat pivots there: the sector of radius half ``tool_width`` centred on the corner,
    from the heading in to the heading out, on the side away from the turn.  It is sampled at
    ``_SECTOR_RADII`` x ``_SECTOR_HEADINGS`` points, each in the middle of a piece of equal
    area (rings of equal area, at equal angles), and the area returned is the sector's times
    the share of its points no piece covers: a figure to decide by, not one to report.

    :param corners: (K, 2) points; ``headings_in`` and ``turns`` (left positive) K radians.
    :param poses: (N, 3) the path, which sweeps its ``tool_pieces``.
    """
    turns = np.asarray(turns, dtype=np.float64)
    radius = tool_width / 2.0
    rings = radius * np.sqrt((np.arange(_SECTOR_RADII) + 0.5) / _SECTOR_RADII)
    steps = (np.arange(_SECTOR_HEADINGS) + 0.5) / _SECTOR_HEADINGS
    # The tool's heading at each sample, and how far out of the turn the sample lies: the
    # outer half of the tool points right of the heading on a left turn, left on a right.
    angles = np.repeat(headings_in[:, None] + turns[:, None] * steps[None, :], _SECTOR_RADII,
                       axis=1)
    outward = -np.sign(turns)[:, None] * np.tile(rings, _SECTOR_HEADINGS)[None, :]
    points = np.stack([-np.sin(angles) * outward, np.cos(angles) * outward], axis=2) + \
        corners[:, None, :]
    samples = _SECTOR_RADII * _SECTOR_HEADINGS
    # The path's pieces whose boxes meet a sector's box, then each of its points in each.
    low, high = points.min(axis=1), points.max(axis=1)
    pieces = tool_pieces(poses, tool_width)
    sector_of, piece_of = shapely.STRtree(pieces).query(
        shapely.box(low[:, 0], low[:, 1], high[:, 0], high[:, 1]))
    inside = shapely.contains_xy(np.repeat(pieces[piece_of], samples),
                                 points[sector_of, :, 0].ravel(),
                                 points[sector_of, :, 1].ravel())
    covered = np.zeros(len(corners) * samples, dtype=bool)
    covered[(sector_of[:, None] * samples + np.arange(samples)).ravel()[inside]] = True
    unswept = samples - covered.reshape(-1, samples).sum(axis=1)
    return np.abs(turns) / 2.0 * radius ** 2 * unswept / samples


class _PathBuilder:
    """
    Turn the corners of a polyline into fillets, Dubins turns and pivots; count each.

    The candidate turns of all corners are made first and checked together (one query of the
    land index for all of them), fillets before Dubins curves, and with ``cut`` cut turns last.
    """

    def __init__(self, corners, radius, spacing, land, clearance_m, navigable, cell_m,
                 cut=False, pivot_at=None, pivoting_model=None, sweeping_pivot_m2=None):
        self.corners = np.asarray(corners, dtype=np.float64).reshape(-1, 2)
        #: None, or the least area in m2 a pivot must sweep that a fillet leaves unswept
        #: (``pivot_where_fillets_miss``), for the corner to be pivoted instead.
        self.sweeping_pivot_m2 = sweeping_pivot_m2
        #: bool per corner: turned on a fillet (before ``pivot_where_fillets_miss``).
        self._filleted = np.zeros(len(self.corners), dtype=bool)
        #: None, or the ``BoatModel`` of a boat that can pivot, whose times decide: a group
        #: of corners is pivoted where its Dubins turn would take longer than the pivots.
        self.pivoting_model = pivoting_model
        #: (first, last, heading in, heading out) of each group whose Dubins turn was left
        #: for taking longer than pivoting (``quicker_pivot_count``).
        self._slower_groups = []
        #: bool per corner: turned on the spot because no turn was taken (not ``pivot_at``).
        self._pivoted = np.zeros(len(self.corners), dtype=bool)
        #: The time of the Dubins curve of each shape of ``_curves``, by its key.
        self._dubins_times = {}
        #: bool per corner: pivot there whatever fits (the shore pass's convex corners).
        self.pivot_at = np.zeros(len(self.corners), dtype=bool) if pivot_at is None else \
            np.asarray(pivot_at, dtype=bool)
        self.radius = radius
        self.spacing = spacing
        self.land = land
        self.clearance_m = clearance_m
        self.navigable = navigable
        self.cell_m = cell_m
        self.cut = cut
        # The Dubins curves' shapes, each made once: for the cut turns of both rounds of turns
        # (``build``), and for timing the turns against pivots and counting those pivots.
        #: No Dubins curve longer than this stays on the coverage grid (``longest_dubins_m``).
        rows, columns = np.shape(navigable)
        self.longest_m = longest_dubins_m(columns * cell_m, rows * cell_m)
        self._curves = _MovedDubinsCurves(radius, spacing, self.longest_m) if radius > 0 \
            else None
        self.fillets = self.dubins_turns = self.cut_turns = self.pivots = 0
        #: Of the pivots, those ``pivot_at`` asked for, and those on a corner whose water
        #: only a pivot sweeps (``sweeping_pivot_m2``).
        self.chosen_pivots = self.sweeping_pivots = 0

    def _sailable(self, curves):
        """Tell which turns keep the clearance and cross only navigable coverage cells."""
        if not curves:
            return np.zeros(0, dtype=bool)
        sailable = self._on_navigable_cells([curve[:, :2] for curve in curves])
        # The exact clearance only for the turns that stay on navigable cells: it costs more.
        kept = np.flatnonzero(sailable)
        sailable[kept] = self._clear_of_land([curves[index] for index in kept])
        return sailable

    def _clear_of_land(self, curves):
        """Tell which turns keep the clearance from land along every piece (exactly)."""
        clear = np.ones(len(curves), dtype=bool)
        if curves:
            points = [curve[:, :2] for curve in curves]
            owner = np.concatenate([np.full(len(curve) - 1, index)
                                    for index, curve in enumerate(points)])
            starts = np.concatenate([curve[:-1] for curve in points])
            ends = np.concatenate([curve[1:] for curve in points])
            clear[owner[self.land.segments_within(starts, ends, self.clearance_m)]] = False
        return clear

    def _on_navigable_cells(self, polylines):
        """Tell which polylines cross only navigable coverage cells (``on_navigable_cells``)."""
        return on_navigable_cells(polylines, self.navigable, self.cell_m)

    def _turn(self, groups, turns, geometry):
        """
        Turn each group of corners whose turn is None with a fillet or a Dubins curve.

        :param groups: (first, last) corner indices; ``turns`` the poses of each, or None,
            filled in where a turn keeps the clearance and the navigable cells.
        :param geometry: (headings, angles, tangents, lend) of the legs and corners.
        """
        corners = self.corners
        headings, angles, tangents, lend = geometry
        fits = [index for index, (first, last) in enumerate(groups)
                if turns[index] is None and first == last and angles[first - 1] < math.pi - 1e-6
                and tangents[first - 1] <= min(lend[first - 1], lend[first]) + _SLACK_M]
        at = np.array([groups[i][0] for i in fits], dtype=np.int64)
        arcs = _fillets(corners[at], headings[at - 1], headings[at], self.radius,
                        tangents[at - 1], self.spacing) if fits else []
        for index, arc, ok in zip(fits, arcs, self._sailable(arcs)):
            if ok:
                turns[index] = arc
                self.fillets += 1
                self._filleted[groups[index][0]] = True
        # From the first corner to the last: a Dubins curve that began before the corner
        # would cut off the end of a lane, and the tool would leave it unswept.
        rest = [index for index, turn in enumerate(turns) if turn is None]
        if self.pivoting_model is not None:
            rest = self._quicker_than_pivots(groups, rest, geometry)
        # Moved into place from the shapes made once (``_quicker_than_pivots`` has made most
        # of them): making each curve with OMPL took a quarter of smoothing on reservoir-1600.
        firsts, lasts = np.array([groups[index] for index in rest],
                                 dtype=np.int64).reshape(-1, 2).T
        curves = self._curves.between(corners[firsts], headings[firsts - 1], corners[lasts],
                                      headings[lasts]) if rest else []
        made = [(index, curve) for index, curve in zip(rest, curves) if curve is not None]
        for (index, curve), ok in zip(made, self._sailable([curve for _, curve in made])):
            if ok:
                turns[index] = curve
                self.dubins_turns += 1
        if self.cut:
            self._cut_turns(groups, turns, geometry)

    def _quicker_than_pivots(self, groups, rest, geometry):
        """
        Return the groups of ``rest`` whose Dubins turn takes no longer than pivoting.

        Pivoting turns each corner on the spot and sails the leg between them straight; the
        curve joins the same first and last corner, so the rest of the path is the same.  A
        Dubins turn that loops round (most turn 240 to 400 degrees where the corners turn
        180) is slower under the time model whenever the yaw rate limits its speed.  A curve
        depends only on where its end lies in the frame of its start, and a grid route has few
        such ends, so each one's time is worked out once, on its shape (``_MovedDubinsCurves``),
        and the curves that would be slower are never made.  The groups left out are kept, for
        ``quicker_pivot_count``.
        """
        if not rest:
            return rest
        firsts, lasts = np.array([groups[index] for index in rest]).T
        headings, angles, _, _ = geometry
        model = self.pivoting_model
        begins, ends = self.corners[firsts], self.corners[lasts]
        heading_in, heading_out = headings[firsts - 1], headings[lasts]
        # A group is one corner or two, and the leg between two is from the first to the last.
        pivots_s = (angles[firsts - 1] + np.where(lasts > firsts, angles[lasts - 1], 0.0)) / \
            model.yaw_rate_rps + np.hypot(*(ends - begins).T) / model.speed_mps
        relative, rounded = self._curves.relative(begins, heading_in, ends, heading_out)
        quicker = []
        for index, first, last, key, at, limit_s in zip(rest, firsts, lasts, map(tuple, rounded),
                                                        relative, pivots_s):
            if key not in self._dubins_times:
                shape = self._curves.shape(key, at)
                # A curve not made (too long to stay on the map, or come apart) is no turn
                # the boat could sail.
                self._dubins_times[key] = math.inf if shape is None else float(
                    piece_times(shape, model).sum())
            if self._dubins_times[key] == math.inf:
                continue
            if self._dubins_times[key] > limit_s + _SLACK_M:
                self._slower_groups.append((first, last, headings[first - 1], headings[last]))
            else:
                quicker.append(index)
        return quicker

    def quicker_pivot_count(self):
        """
        Return how many of the pivots replace a Dubins turn the boat could sail, but slower.

        Those are the corners pivoted (after ``build``) of a group whose Dubins turn was left
        for taking longer (``_quicker_than_pivots``) and which keeps the clearance and the
        navigable cells.  Checking that costs what leaving the curves unmade saves, so it is
        done here, when the path is measured, with the shapes ``_quicker_than_pivots`` timed
        moved into place (``_MovedDubinsCurves``).
        """
        if not self._slower_groups:
            return 0
        firsts, lasts, headings_in, headings_out = (np.array(values) for values in
                                                    zip(*self._slower_groups))
        curves = self._curves.between(self.corners[firsts], headings_in, self.corners[lasts],
                                      headings_out)
        replaced = np.zeros(len(self.corners), dtype=bool)
        for first, last, sailable in zip(firsts, lasts, self._sailable(curves)):
            replaced[first:last + 1] |= sailable
        return int(np.count_nonzero(replaced & self._pivoted))

    def _cut_turns(self, groups, turns, geometry):
        """
        Turn each group whose turn is still None with a Dubins curve that cuts a lane end short.

        The curve begins ``cut_in`` before the first corner, on the leg in, and ends ``cut_out``
        after the last, on the leg out.  The larger cut grows a step at a time (a spacing, or a
        quarter radius if that is more) up to ``CUT_REACH_RADII`` radii; at each, every pair of
        cuts in steps with that larger one is tried, the least in all first (``_cut_pairs``),
        each within what the leg lends the turn (half of it, so that it never meets the turn at
        the leg's other end).  The first curve that keeps the clearance and the navigable cells
        is taken.
        """
        corners = self.corners
        headings, _, _, lend = geometry
        along = np.column_stack([np.cos(headings), np.sin(headings)])
        curves = self._curves
        waiting = [index for index, turn in enumerate(turns) if turn is None]
        # Steps of a spacing, or of a quarter radius for a radius of more than a tool width:
        # so that the candidates of a corner stay a few hundred whatever the radius.
        step_m = max(self.spacing, self.radius / 4.0)
        steps = math.ceil(CUT_REACH_RADII * self.radius / step_m - _SLACK_M)
        for step in range(1, steps + 1):
            if not waiting:
                return
            owners, legs_in, legs_out, cuts_in, cuts_out = [], [], [], [], []
            pairs = _cut_pairs(step, step_m)
            for index in waiting:
                first, last = groups[index]
                for cut_in, cut_out in pairs:
                    if cut_in > lend[first - 1] + _SLACK_M or cut_out > lend[last] + _SLACK_M:
                        continue
                    owners.append(index)
                    legs_in.append(first - 1)
                    legs_out.append(last)
                    cuts_in.append(cut_in)
                    cuts_out.append(cut_out)
            if not owners:
                continue
            legs_in, legs_out = np.array(legs_in), np.array(legs_out)
            made = curves.between(
                corners[legs_in + 1] - np.array(cuts_in)[:, None] * along[legs_in],
                headings[legs_in], corners[legs_out] + np.array(cuts_out)[:, None] *
                along[legs_out], headings[legs_out])
            # The first of each group's candidates that stays on the cells is checked against
            # the land first, and the group's others only if it fails: most pass, and the
            # exact clearance is what costs.
            on_cells = {}
            # A curve too long to stay on the map, or come apart, was not made (None).
            kept = [at for at, curve in enumerate(made) if curve is not None]
            for at, ok in zip(kept, self._on_navigable_cells([made[at][:, :2] for at in kept])):
                if ok:
                    on_cells.setdefault(owners[at], []).append(at)
            firsts = [candidates[0] for candidates in on_cells.values()]
            rest = []
            for at, ok in zip(firsts, self._clear_of_land([made[at] for at in firsts])):
                if ok:
                    self._take_cut(turns, owners[at], made[at])
                else:
                    rest += on_cells[owners[at]][1:]
            for at, ok in zip(rest, self._clear_of_land([made[at] for at in rest])):
                if ok and turns[owners[at]] is None:
                    self._take_cut(turns, owners[at], made[at])
            waiting = [index for index in waiting if turns[index] is None]

    def _take_cut(self, turns, index, curve):
        """Turn group ``index`` on the cut turn ``curve``, and count it."""
        turns[index] = curve
        self.dubins_turns += 1
        self.cut_turns += 1

    def build(self):
        corners = self.corners
        if len(corners) == 1:
            return np.array([[*corners[0], 0.0]])
        legs = np.diff(corners, axis=0)
        lengths = np.hypot(legs[:, 0], legs[:, 1])
        headings = np.arctan2(legs[:, 1], legs[:, 0])
        # What each leg lends the turns at its ends: half, or all of it at the path's ends.
        lend = lengths / 2.0
        lend[0] = lengths[0] if len(lengths) > 1 else lend[0]
        lend[-1] = lengths[-1] if len(lengths) > 1 else lend[-1]
        angles = np.abs(wrap_angle(np.diff(headings)))
        tangents = self.radius * np.tan(np.minimum(angles, math.pi - 1e-6) / 2.0)
        groups, corner = [], 1
        while corner < len(corners) - 1:
            # Two corners whose fillets overlap on the leg between them (a U-turn between lanes
            # closer than twice the radius) are turned as one; never more, so that a turn
            # skips at most the one leg between its two corners.  Not over a longer leg: a
            # reversal's tangent is endless, and a Dubins curve from it to the next corner
            # would sail beside the leg instead of along it, and leave it unswept.
            last = corner
            if corner + 1 < len(corners) - 1 and \
                    tangents[corner - 1] + tangents[corner] > lengths[corner] + _SLACK_M and \
                    lengths[corner] <= 2.0 * self.radius + _SLACK_M and \
                    not self.pivot_at[corner:corner + 2].any():
                last = corner + 1
            groups.append((corner, last))
            corner = last + 1
        turns = [None] * len(groups)
        for index, (first, last) in enumerate(groups):
            # A corner the path goes straight through (where two pieces of a path meet in a
            # line) is no turn: one pose, neither a fillet nor a pivot.
            if first == last and angles[first - 1] <= STRAIGHT_TURN_RAD:
                turns[index] = np.array([[*corners[first], headings[first]]])
            elif self.pivot_at[first]:
                turns[index] = _CHOSEN_PIVOT
        if self.radius > 0:
            geometry = (headings, angles, tangents, lend)
            self._turn(groups, turns, geometry)
            # A pair no curve turns as one is turned corner by corner: a fillet for the one
            # whose tangent fits in half the leg, a curve or a pivot for the other (a reversal,
            # mostly), so that one corner that cannot be sailed does not pivot both.
            split = []
            for (first, last), turn in zip(groups, turns):
                split += [((first, last), turn)] if turn is not None or first == last else \
                    [((first, first), None), ((last, last), None)]
            if len(split) > len(groups):
                groups, turns = [group for group, _ in split], [turn for _, turn in split]
                self._turn(groups, turns, geometry)
        # Kept for ``pivot_where_fillets_miss``, which turns some fillets into pivots.
        self._assembly = (groups, turns, headings)
        for (first, last), turn in zip(groups, turns):
            if _pivots(turn):
                self.pivots += last - first + 1
                self._pivoted[first:last + 1] = turn is None
            self.chosen_pivots += turn is _CHOSEN_PIVOT
        return self._poses(groups, turns, headings)

    def _poses(self, groups, turns, headings):
        """Return the path's poses: each group's turn, or pivots on its corners."""
        corners = self.corners
        poses = [[*corners[0], headings[0]]]
        for (first, last), turn in zip(groups, turns):
            if not _pivots(turn):
                poses.extend(turn)
                continue
            # Pivot on every corner of the group, sailing the legs between them straight.
            for corner in range(first, last + 1):
                poses.append([*corners[corner], headings[corner - 1]])
                poses.append([*corners[corner], headings[corner]])
        poses.append([*corners[-1], headings[-1]])
        return np.array(poses)

    def pivot_where_fillets_miss(self, poses):
        """
        Pivot instead of each fillet whose corner a pivot sweeps ``sweeping_pivot_m2`` more of.

        Called after ``build``, with the ``poses`` it returned: the shore pass builds its path
        until its legs keep to the cells, and these pivots, which sail each leg to its corner,
        change none of that.  Returns the poses with those pivots (``poses`` when none is
        made).

        Pivoting on a corner, the tool's outer half sweeps the sector of half the tool width
        between the two headings; a fillet cuts across it, and where the corner ends a lane at
        the shore, nothing else on the path sweeps the part it leaves.  Each filleted corner's
        sector is measured against the path with all its fillets (``outer_sectors_unswept``);
        those where it leaves at least ``sweeping_pivot_m2`` unswept are pivoted.  The sector
        lies in the corner's own coverage cell, which the route visits, so all of it is water
        the boat should sweep.
        """
        if self.sweeping_pivot_m2 is None or not self.fillets:
            return poses
        groups, turns, headings = self._assembly
        # Fillets still: not the corners an earlier call pivoted.
        filleted = [index for index, (first, last) in enumerate(groups)
                    if first == last and self._filleted[first]
                    and isinstance(turns[index], np.ndarray) and len(turns[index]) > 1]
        if not filleted:
            return poses
        at = np.array([groups[index][0] for index in filleted])
        unswept = outer_sectors_unswept(
            self.corners[at], headings[at - 1], wrap_angle(headings[at] - headings[at - 1]),
            poses, self.cell_m)
        chosen = np.array(filleted)[unswept >= self.sweeping_pivot_m2]
        if not len(chosen):
            return poses
        for index in chosen:
            turns[index] = _SWEEPING_PIVOT
        self.fillets -= len(chosen)
        self.pivots += len(chosen)
        self.sweeping_pivots += len(chosen)
        return self._poses(groups, turns, headings)


def on_navigable_cells(polylines, navigable, cell_m):
    """
    Tell which polylines cross only navigable coverage cells, as the boat counts them.

    The boat counts the cells on the 8-connected line between each two poses' cells
    (``geometry.line_cells``).  For poses in the same or neighbouring cells those are just
    the two cells; the few longer pieces are walked cell by cell.

    :param polylines: a list of float arrays (K, 2) in grid metres.
    :param navigable: bool [y, x] over coverage cells of ``cell_m`` metres.
    """
    height, width = navigable.shape
    if not polylines:
        return np.zeros(0, dtype=bool)
    lengths = np.array([len(line) for line in polylines])
    owner = np.repeat(np.arange(len(polylines)), lengths)
    cells = np.floor(np.concatenate(polylines) / cell_m).astype(np.int64)
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < width) & \
        (cells[:, 1] >= 0) & (cells[:, 1] < height)
    good = inside.copy()
    good[inside] = navigable[cells[inside, 1], cells[inside, 0]]
    sailable = np.ones(len(polylines), dtype=bool)
    sailable[owner[~good]] = False
    # Pieces within one polyline whose ends are two or more cells apart: the cells of
    # ``line_cells`` for all of them at once, in its arithmetic.
    same_owner = owner[1:] == owner[:-1]
    steps = np.diff(cells, axis=0)
    counts = np.abs(steps).max(axis=1)
    long = np.flatnonzero(same_owner & (counts > 1))
    long = long[sailable[owner[long]]]
    if len(long):
        piece, along = ragged_ranges(counts[long] + 1)
        fractions = along / counts[long][piece]
        begin = cells[long][piece]
        crossed = np.rint(begin + fractions[:, None] * steps[long][piece]).astype(np.int64)
        within = (crossed[:, 0] >= 0) & (crossed[:, 0] < width) & \
            (crossed[:, 1] >= 0) & (crossed[:, 1] < height)
        good = within.copy()
        good[within] = navigable[crossed[within, 1], crossed[within, 0]]
        sailable[owner[long[piece[~good]]]] = False
    return sailable


def _fillets(corners, headings_in, headings_out, radius, tangents, spacing):
    """
    Return, for each corner, the poses along the fillet of ``radius`` tangent to both legs.

    The polyline is the arc's circumscribed polygon: each of its pieces is tangent to the arc,
    so no point of it comes nearer the arc's centre than ``radius`` (an inscribed polygon's
    chords would, and a fillet round a land corner would lose the clearance between them).  Its
    vertices are at most ``spacing`` apart, and each piece turns no tighter than ``radius``.
    All the corners at once: one at a time, the arithmetic of a few poses cost less than the
    calls that did it.

    :param corners: (N, 2) corner points; ``headings_in``, ``headings_out`` and ``tangents``
        (the distance from each corner to the arc's tangent points) have N each.
    :returns: a list of N arrays (pieces + 2, 3) of x, y, yaw: the tangent points and between
        them the polygon's vertices.
    """
    turns = wrap_angle(headings_out - headings_in)
    sides = np.copysign(1.0, turns)
    along_in = np.column_stack([np.cos(headings_in), np.sin(headings_in)])
    along_out = np.column_stack([np.cos(headings_out), np.sin(headings_out)])
    starts = corners - tangents[:, None] * along_in
    ends = corners + tangents[:, None] * along_out
    centres = starts + (radius * sides)[:, None] * np.column_stack([-along_in[:, 1],
                                                                    along_in[:, 0]])
    # n tangent pieces of angle turn / n between the two tangent points; a middle piece is
    # 2 r tan(turn / 2n) long.
    pieces = np.maximum(1, np.ceil(np.abs(turns) / (2.0 * math.atan(spacing / (2.0 * radius))))
                        ).astype(np.int64)
    half_steps = turns / (2 * pieces)
    # Vertex k is where the tangents at headings heading_in + k step and + (k + 1) step meet.
    owner, k = ragged_ranges(pieces)
    first = np.cumsum(pieces) - pieces
    yaws = headings_in[owner] + (2 * k + 1) * half_steps[owner]
    reach = (sides * radius / np.cos(half_steps))[owner]
    middle = np.column_stack([centres[owner, 0] + reach * np.sin(yaws),
                              centres[owner, 1] - reach * np.cos(yaws), yaws])
    poses = np.empty((len(owner) + 2 * len(corners), 3))
    # Fillet i's rows: its start, its pieces' vertices, its end.
    row_of_start = first + 2 * np.arange(len(corners))
    poses[row_of_start, :2], poses[row_of_start, 2] = starts, headings_in
    poses[row_of_start + pieces + 1, :2], poses[row_of_start + pieces + 1, 2] = \
        ends, headings_out
    poses[np.arange(len(owner)) + 2 * owner + 1] = middle
    return np.split(poses, (row_of_start + pieces + 2)[:-1])


class _MovedDubinsCurves:
    """
    Shortest Dubins curves of one radius, each made once per relative pose and moved into place.

    A Dubins curve depends only on where its end lies in the frame of its start.  The cut
    turns of a grid route try the same few hundred such poses thousands of times, and OMPL
    makes each pose of a curve in a call from Python: so each is made once, from the origin
    heading along x, and rotated and moved with numpy, all of a batch at once.
    """

    def __init__(self, radius, spacing, longest_m=math.inf):
        self.space = ompl_base.DubinsStateSpace(radius)
        self.spacing = spacing
        #: Curves longer than this are not made: their shape is None (``_dubins``).
        self.longest_m = longest_m
        self.made = {}

    @staticmethod
    def relative(begins, headings_in, ends, headings_out):
        """
        Return where each end lies in the frame of its begin, and that rounded: its shape's key.

        :returns: two float arrays (N, 3) of x, y (metres) and the heading out, radians.
        """
        cos, sin = np.cos(headings_in), np.sin(headings_in)
        dx, dy = (ends - begins).T
        relative = np.column_stack([cos * dx + sin * dy, cos * dy - sin * dx,
                                    wrap_angle(headings_out - headings_in)])
        return relative, np.round(relative, 9)

    def shape(self, key, relative):
        """
        Return the curve from the origin to ``relative``, made the first time ``key`` is.

        None for a curve not made: longer than ``longest_m``, or come apart (``_dubins``).
        """
        if key not in self.made:
            self.made[key] = _dubins(self.space, (0.0, 0.0), 0.0, relative[:2], relative[2],
                                     self.spacing, longest_m=self.longest_m)
        return self.made[key]

    def between(self, begins, headings_in, ends, headings_out):
        """
        Return the curves from each of ``begins``, heading in, to ``ends``, heading out.

        :param begins: (N, 2) and ``ends`` (N, 2), metres; the headings (N,), radians.
        :returns: a list of N arrays (K, 3) of x, y, yaw, the ends exactly as given; None for
            a curve not made (``shape``).
        """
        relative, rounded = self.relative(begins, headings_in, ends, headings_out)
        keys, first, inverse = np.unique(rounded, axis=0, return_index=True,
                                         return_inverse=True)
        shapes = [self.shape(key, relative[at]) for key, at in zip(map(tuple, keys), first)]
        made = np.array([shape is not None for shape in shapes], dtype=bool)[inverse.ravel()]
        if not made.all():
            curves = [None] * len(made)
            kept = np.flatnonzero(made)
            if len(kept):
                for at, curve in zip(kept, self.between(begins[kept], headings_in[kept],
                                                        ends[kept], headings_out[kept])):
                    curves[at] = curve
            return curves
        cos, sin = np.cos(headings_in), np.sin(headings_in)
        sizes = np.array([len(shape) for shape in shapes])
        starts = np.cumsum(sizes) - sizes
        counts = sizes[inverse.ravel()]
        owner, offsets = ragged_ranges(counts)
        local = np.concatenate(shapes)[starts[inverse.ravel()][owner] + offsets]
        c, s = cos[owner], sin[owner]
        poses = np.column_stack([begins[owner, 0] + c * local[:, 0] - s * local[:, 1],
                                 begins[owner, 1] + s * local[:, 0] + c * local[:, 1],
                                 local[:, 2] + headings_in[owner]])
        # The ends exactly on the legs, as _dubins makes them.
        lasts = np.cumsum(counts) - 1
        poses[lasts - counts + 1] = np.column_stack([begins, headings_in])
        poses[lasts] = np.column_stack([ends, headings_out])
        return np.split(poses, np.cumsum(counts)[:-1])


def longest_dubins_m(width_m, height_m):
    """
    Return the length, metres, beyond which no shortest Dubins curve lies within a rectangle.

    That is 3 pi times its diagonal D.  A shortest Dubins curve is three arcs, or two arcs and
    a straight piece, and each piece within the rectangle is at most pi D long.  A straight
    piece is at most D.  An arc of radius R <= D / 2 is at most a whole circle, 2 pi R <= pi D.
    A wider arc is less than a half circle (a half circle's ends are 2 R > D apart), so its
    length R phi is at most pi / 2 times its chord, and the chord is at most D.  A longer curve
    leaves the map, whose edge is land: so it is not made (``_dubins``), however wide the
    turning radius a user asks for.
    """
    return 3.0 * math.pi * math.hypot(width_m, height_m)


def dubins_poses(radius, begin, end, spacing, longest_m=math.inf):
    """
    Return poses (K x 3) along the shortest Dubins curve of ``radius`` from ``begin`` to ``end``.

    :param begin: (x, y, yaw) and ``end`` the same, metres and radians; the curve's first and
        last poses are exactly these.
    :param spacing: the most the poses are apart along the curve, metres.
    :param longest_m: return None, making nothing, for a curve longer than this
        (``longest_dubins_m`` of the map); None too for a curve that came apart (``_dubins``).
    """
    return _dubins(ompl_base.DubinsStateSpace(float(radius)), begin[:2], begin[2], end[:2],
                   end[2], spacing, longest_m=longest_m)


def _dubins(space, begin, heading_in, end, heading_out, spacing, longest_m=math.inf):
    """
    Return poses along the shortest path of OMPL's Dubins ``space`` (its turning radius).

    :param longest_m: a path longer than this is not made (None is returned): beyond
        ``longest_dubins_m`` of the map it cannot stay on the map.  None is returned as well for
        a path whose consecutive poses lie further apart than its length over its pieces.
    """
    start, goal, state = space.allocState(), space.allocState(), space.allocState()
    start.setXY(float(begin[0]), float(begin[1]))
    start.setYaw(float(heading_in))
    goal.setXY(float(end[0]), float(end[1]))
    goal.setYaw(float(heading_out))
    length = space.distance(start, goal)
    if length > longest_m:
        return None
    pieces = max(1, math.ceil(length / spacing))
    poses = []
    for fraction in np.linspace(0.0, 1.0, pieces + 1):
        space.interpolate(start, goal, float(fraction), state)
        poses.append([state.getX(), state.getY(), state.getYaw()])
    poses = np.array(poses)
    # The ends exactly on the legs, so that the straight pieces beside them stay straight.
    poses[0] = [float(begin[0]), float(begin[1]), float(heading_in)]
    poses[-1] = [float(end[0]), float(end[1]), float(heading_out)]
    # Consecutive poses of a curve are at most its length over its pieces apart.  OMPL's
    # curves of a radius far beyond the map's size come apart and break that: on the 8 x 5 m
    # paper lake, one of 1e7 m ran 0.75 m north, then jumped 1.25 m back to its end.
    if np.any(np.hypot(*np.diff(poses[:, :2], axis=0).T) > length / pieces + _CURVE_SLACK_M):
        return None
    return poses

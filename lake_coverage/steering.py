"""
A kinematic boat that steers along a sailed path: line-of-sight guidance, limits, a current.

The boat's state is its position (map frame, metres) and heading (radians).  Through the water
it moves at speed ``v`` along its heading; over the ground it also drifts with a steady current
``(cx, cy)`` m/s.  Its limits are the time model's (``boat_model``): ``v`` at most the cruise
speed, and while it moves a yaw rate at most ``yaw_rate_dps`` and at most ``v / turn_radius_m``,
so that it never turns tighter than its radius through the water.

Guidance is line of sight (LOS), the marine form of pure pursuit: the boat aims at the point
``lookahead_m`` along the path ahead of its projection, and crabs into the current so that its
course over the ground, not its heading, points there.  It slows before the path's curves to the
speed the yaw rate allows on them, and to a stop where the path pivots (two poses at one point):
there it turns on the spot, holding its position against the current, as the time model charges
a pivot.

It never lets its hull touch land: before each step it checks that its centre keeps half the
hull width from every land square, all along the step.  Pursuit cuts inside the path's corners,
and a boat with no safety margin sails its path exactly half the hull from land, so a pursuit
step that would not keep clear is replaced by, in turn: a step along the path itself, a step
back toward it at part of its speed (a course over the ground at 45 degrees to the path,
crabbed into the current, and no slower than it), and (a boat that can pivot) a turn on the
spot toward the path's heading or to the heading of that step back (``recovery_turns``).  If
none keeps clear, or the current is stronger than the boat, or it makes no headway along the
path for ``stall_s``, the boat stops and holds its position, and ``stopped`` says why.  It
brakes to a stop at a constant deceleration.

Visits are counted from the tool's footprint: the tool is a segment of the tool width across the
heading, centred on the boat, and a cell is visited each time the tool starts to sweep over its
centre, where that centre is water of the land map too (a tool wider than the hull reaches
over land the hull keeps off: a rock of the real lake is not swept).
"""

from dataclasses import asdict, dataclass
import math
import time

from lake_coverage.boat_model import (
    path_turn_radius_in_m, piece_lengths_and_turns, STRAIGHT_TURN_RAD, turn_radii_m)
from lake_coverage.coverage_grid import inflate_obstacles
from lake_coverage.curved_way import curved_way
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import (
    cell_centre, centres_on_water, map_point_to_grid, map_to_grid, points_to_cells,
    without_repeated_poses, wrap_angle)
from lake_coverage.simulation import (
    jump_reason, last_piece_near, RETRACE_CELLS, retraced_behind, VisitCounts, way_round,
    WAY_ROUND_LIMIT)
import numpy as np
import shapely

#: How far the boat moves in one integration step, in tool widths at most.
STEP_TOOL_WIDTHS = 0.1
#: How fast the heading closes on the guidance heading, per second (a proportional gain).
HEADING_GAIN = 2.0
#: The boat brakes to a stop (a pivot, the path's end) at a constant deceleration that takes
#: it from cruise speed to rest in this many seconds.
STOPPING_S = 2.0
#: On a pose (a pivot, the path's end) within this many metres of it; past a piece's end
#: once the boat's projection on the piece is that near it.
ARRIVED_M = 1e-3
#: A boat this close to the path's line, metres, is on it: a step along the path itself
#: starts from its foot (floating point keeps pursuit a few nanometres off the line).
ON_THE_PATH_M = 1e-6
#: A boat that makes good less than this many tool widths along its path ...
STALL_TOOL_WIDTHS = 0.1
#: ... in this many seconds of boat time (at least; see ``SteeringBoat.stall_s``) stops: the
#: guard against land holds it back (say, a current that sets it onto the shore).
STALL_S = 60.0
#: A boat with no clear way to a new path's first pose tries points along the path up to
#: this many turning radii (or tool widths, if more) beyond the join distance ...
JOIN_ALONG_RADII = 4.0
#: ... this many of them at most.
JOIN_TRIES = 16
#: A Dubins curve that turns, by which a boat that cannot pivot joins a path, keeps this many
#: tool widths beyond half the hull from land: pursuit runs a little wide on it, and on one
#: exactly half the hull from land the boat stopped before land for good.
JOIN_CURVE_SLACK_TOOL_WIDTHS = 0.1
#: How many ground speeds, from cruise speed down, a curve's speed in a current is chosen from.
CURVE_SPEED_TRIES = 24
#: A cell centre on the edge of the area the tool sweeps in a step is under the tool: within
#: this many square metres over the edge's length (nanometres for a tool of a metre).  A boat
#: that pivots on a cell's centre holds the tool across it all the turn, but rounding put the
#: centre a hair off one side of the turn's triangles or the other, step by step, and each
#: return counted a visit.
ON_EDGE_M2 = 1e-9


class SteeringBoat(VisitCounts):
    """
    The boat: its state and limits, the path it follows, and what its tool has swept.

    :param grid: the LakeMap visits are counted on (the coverage grid).
    :param land_map: the LakeMap whose land the hull keeps clear of (the map).
    :param model: a resolved ``boat_model.BoatModel``.
    :param tool_width_m: the width of the tool's footprint.
    :param hull_width_m: the boat's width; its centre keeps half of it from land.
    :param current: (cx, cy), the steady current over the ground, m/s.
    :param keep_track: keep every pose sailed in ``track`` (for measuring the track); a node
        that sails for hours passes False.
    :param sweepable: bool [y, x] on ``grid``: the water progress counts, or None for all of
        it (``VisitCounts``): the real lake's, when ``grid`` shows water that is land in it.
    """

    def __init__(self, grid, land_map, model, tool_width_m, hull_width_m,
                 current=(0.0, 0.0), keep_track=True, sweepable=None):
        self.grid = grid
        self.land_map = land_map
        self.model = model
        self.tool_width_m = float(tool_width_m)
        self.half_hull_m = float(hull_width_m) / 2.0
        self.current = (float(current[0]), float(current[1]))
        super().__init__(grid.occupancy.shape, sweepable)
        #: The grid's water whose centre is the land map's water too, as nested lists, read a
        #: few cells a step.  On a grid laid on the land map itself that is all of its water.
        self._water = (grid.water & centres_on_water(grid, land_map)).tolist()
        self._points = np.zeros((0, 2))
        self._under_tool = set()
        self.x = self.y = self.yaw = 0.0
        self.speed = self.time_s = self.distance_m = 0.0
        #: Over the ground in the last step: (vx, vy) m/s and the yaw rate, rad/s.
        self.velocity, self.yaw_rate = (0.0, 0.0), 0.0
        self.cross_track_m = self.max_cross_track_m = 0.0
        self._square_sum, self._samples = 0.0, 0
        self.stopped = None
        self.finished = True
        self.keep_track = keep_track
        self.track = []
        self._clear_for_m = 0.0
        self._given = np.zeros((0, 2))
        self.leg_m = None
        self.jump_m, self.jump_reason, self._jump_reason = 0.0, '', ''
        self.joined_along_m, self.joined_behind = 0.0, False
        self._sailing_back = self._went_round = False
        self._pivot_counted = None
        #: Where (x, y, map frame) the boat turned on the spot at a pivot of its paths though
        #: its model cannot pivot (``can_pivot`` false): the path has no other manoeuvre there.
        self.pivots_it_cannot_make = []
        #: How many times it turned on the spot off the path's pivots, because no step toward
        #: or along the path kept its hull off land (a boat that can pivot).
        self.recovery_turns = 0
        #: The heading a recovery turn turns to, until it gets there; None when not turning.
        self._recovering = None
        #: Headway: the furthest the boat's foot has been along the path (metres from its
        #: start), and the boat time it got there.
        self._headway = (0.0, 0.0)
        self._piece_starts = np.zeros(1)
        self._piece_speeds = np.zeros(0)
        #: Boat time handed to ``advance`` and not yet sailed: less than one step.
        self._owed_s = 0.0
        #: Boat time the last ``advance`` left unsailed at its deadline, seconds.
        self.unsailed_s = 0.0

    def start_path(self, poses, join_within_m=0.0):
        """
        Begin following ``poses`` (N x 3: x, y, yaw, map frame).

        A boat that has followed a path already, and is no further than ``join_within_m``
        from the first pose, sails there from where it is (a planner starts the rest of a path
        at a cell near the boat, not at it), by a way that keeps its hull off land
        (``polyline_clearance_m``).  A boat that can pivot turns on the spot to a straight leg,
        sails it, and turns to the first pose's heading; where land is in the way, it sails
        round it by straight legs through the water (``_way_round``).  One that cannot
        (``can_pivot`` false) sails the shortest Dubins curve of the radius it holds in its
        current.  Where no such way reaches the first pose, it tries points a little further
        along the path (``_join``), and leaves out the path before the one it joins at.  Where
        none is clear either, it is put on the first pose, and ``jump_m`` says how far; but
        never on one where its hull would touch land (the path is refused, and the boat keeps
        the one it has).

        :raises ValueError: when the path is empty, has poses that are not finite or are off
            the land map, or when the boat would be put on a first pose within half its hull of
            land (its first path's too).
        """
        poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
        if len(poses) == 0:
            raise ValueError('the path has no poses')
        if not np.isfinite(poses).all():
            raise ValueError('the path has poses that are not finite numbers')
        local = map_to_grid(poses[:, :2], self.land_map.origin)
        height, width = self.land_map.occupancy.shape
        outside = ((local < 0.0) | (local > self.land_map.resolution * np.array(
            [width, height]))).any(axis=1)
        if outside.any():
            index = int(np.flatnonzero(outside)[0])
            raise ValueError(f'pose {index} at ({poses[index, 0]:.2f}, {poses[index, 1]:.2f}) m '
                             'is outside the map')
        sailed_before = len(self._points) > 0
        was = (self.x, self.y)
        self._sailing_back = self._went_round = False
        self._jump_reason = ''
        joined = self._join(poses, join_within_m) if sailed_before else None
        if joined is None:
            clearance = self.polyline_clearance_m(poses[:1, :2])
            if clearance < self.half_hull_m - 1e-9:
                way = 'no clear way reaches its first pose' if sailed_before else \
                    'it starts at its first pose'
                raise ValueError(
                    f'{way} ({poses[0, 0]:.1f}, {poses[0, 1]:.1f}), and the boat put there '
                    f'would have its hull on land ({clearance:.2f} m from it, under half the '
                    f'hull, {self.half_hull_m:g} m)')
        self._given = poses[:, :2].copy()
        #: The length of the way it joins this path by, metres (0: it only turns on the spot
        #: to the first heading), or None: it starts on the first pose.
        self.leg_m = None
        #: How far along the path the way meets it, metres (0: on its first pose).
        self.joined_along_m = 0.0
        #: Whether it joined the path behind the boat, on the way it came (``_join_behind``).
        self.joined_behind = False
        if joined is not None:
            way, after, self.joined_along_m, self.joined_behind = joined
            self.leg_m = float(np.hypot(*np.diff(way[:, :2], axis=0).T).sum())
            poses = np.vstack([way, after])
        # A pose that repeats the one before (the end of one fillet and the start of the next,
        # say) is no pivot: the boat would brake to rest there, and one that cannot pivot
        # cannot turn again until it has way on.
        poses = without_repeated_poses(poses)
        self._points, self._yaws = poses[:, :2].copy(), poses[:, 2].copy()
        self._lengths = np.hypot(*np.diff(self._points, axis=0).T) if len(poses) > 1 else \
            np.zeros(0)
        self.x, self.y, self.yaw = (float(value) for value in poses[0])
        #: How far the boat was put to start this path, metres: a boat that had sailed and
        #: found no clear way to join it (0 when it joined, or for its first path), and why
        #: (``simulation.jump_reason``; '' when it was not put there).
        self.jump_m = math.hypot(self.x - was[0], self.y - was[1]) \
            if sailed_before and joined is None else 0.0
        self.jump_reason = self._jump_reason if self.jump_m > 0 else ''
        self.speed = 0.0
        self._piece = 0
        self._piece_starts = np.concatenate([[0.0], np.cumsum(self._lengths)])
        self._piece_speeds = self._curve_speeds()
        self._headway = (0.0, self.time_s)
        self._recovering = None
        self._clear_for_m = 0.0
        self._pivot_counted = None
        self.stopped = None
        self.finished = len(poses) == 1
        self.track = [(self.x, self.y, self.yaw)]
        (column, row), = points_to_cells(self._points[:1], self.grid).tolist()
        height, width = self.grid.occupancy.shape
        if 0 <= column < width and 0 <= row < height:
            self._count_reachable_from(self.grid.water, (column, row))
        else:
            self._count_reachable(np.zeros_like(self.reachable))
        self._sweep(self.x, self.y, self.yaw)

    def _join(self, poses, join_within_m):
        """
        Return (way, the path after it, metres along, behind), or None: start on the first pose.

        ``way`` (K x 3) runs from the boat onto the path and ends on it.  The boat leaves out
        the path before the point it joins at, so it tries first the points that leave out
        nothing, or only the path's start that retraces the way it came (which it sailed):

        1. when the first pose is within ``join_within_m``: a way to it (``_way_to``), then to
           the points a little further along the path (``_join_points``) on that retracing
           start (``behind`` is true: they are on the way it came);
        2. the points of that start near the boat (``_join_behind``; ``behind`` is true);
        3. when the first pose is within ``join_within_m``: a way round the land to it
           (``_way_round``), then the points further along that leave out path not sailed;
        4. otherwise, when the first pose is near the way it came: back along that way
           (``_way_back``), else round the land (``_way_round``) to the first pose.
        """
        gap = math.hypot(poses[0, 0] - self.x, poses[0, 1] - self.y)
        near = gap <= join_within_m
        came = self._way_came()[1] if len(self._lengths) else np.array([(self.x, self.y)])
        sailed = len(self._lengths) > 0 and len(poses) > 1
        retraced = retraced_behind(poses[:, :2], came, join_within_m, self.grid.resolution) \
            if sailed else None
        # How far the path's start retraces the way the boat came, metres along it (-1: it
        # does not start on it): from the way's piece it starts on, not the last one near.
        on_way = retraced_behind(poses[:, :2], came, RETRACE_CELLS * self.grid.resolution,
                                 self.grid.resolution) if sailed else None
        retraced_m = float(on_way[4][-1]) if on_way is not None and len(on_way[4]) else -1.0
        ahead = list(self._join_points(poses, join_within_m)) if near else []
        limit_m = WAY_ROUND_LIMIT * (gap + join_within_m)

        def way_round_first():
            way = self._way_round(poses[0], limit_m)
            return () if way is None else ((way, 1, 0.0, False),)

        def straight(candidates, behind=False):
            for pose, after, along in candidates:
                way = self._way_to(pose)
                if way is not None:
                    yield way, after, along, behind

        tries = (
            lambda: straight(ahead[:1]),
            # Points on the way it came: behind the boat, which sailed the path before them.
            lambda: straight((point for point in ahead[1:] if point[2] <= retraced_m + 1e-9),
                             behind=True),
            lambda: straight(self._join_behind(poses, join_within_m, retraced), behind=True),
            lambda: way_round_first() if near else (),
            lambda: straight(point for point in ahead[1:] if point[2] > retraced_m + 1e-9))
        for attempt in tries:
            for way, after, along, behind in attempt():
                return way, poses[after:], along, behind
        way = None if near else self._way_back(poses, join_within_m)
        if way is not None:
            self._sailing_back = True
            return way, poses[1:], 0.0, True
        if not near and last_piece_near(poses[0, :2], came, join_within_m) is not None:
            way = self._way_round(poses[0], limit_m)
            if way is not None:
                return way, poses[1:], 0.0, True
        kind = 'a Dubins curve, or a curved way round the land, can_pivot false' \
            if not self.model.can_pivot else \
            'a straight leg, or a way round the land' if near else \
            'a straight leg, its last path backwards, or a way round the land'
        self._jump_reason = jump_reason(poses[0, :2], (self.x, self.y), came, join_within_m,
                                        kind, kept='its hull')
        return None

    def _way_back(self, poses, join_within_m):
        """
        Return the poses (K x 3) from the boat back along the way it came to the first pose.

        For a boat that can pivot, when the first pose is within ``join_within_m`` of the way
        it came on its current path, behind its current piece, and no straight leg reaches it
        (``_join_behind``): it turns about on the spot, sails its path backwards (its poses in
        reverse order, each heading turned about) to the point nearest the first pose, and a
        straight leg from there to it.  None when it cannot pivot, or when that way does not
        keep its hull off land.
        """
        if not self.model.can_pivot or len(self._lengths) == 0:
            return None
        index, came = self._way_came()
        # Only the pieces behind the current one: a straight leg was the way along that.
        near = last_piece_near(poses[0, :2], came[:index + 1], join_within_m)
        if near is None:
            return None
        last, foot = near
        points, yaws = self._points[last + 1:index + 1][::-1], self._yaws[last + 1:index + 1][::-1]
        gap = points[0] - (self.x, self.y)
        about = math.atan2(gap[1], gap[0]) if math.hypot(*gap) > 1e-9 else \
            wrap_angle(yaws[0] + math.pi)
        # Each heading turned about: yaw + pi, in [-pi, pi).
        backwards = np.column_stack([points, yaws % (2 * math.pi) - math.pi])
        leg = poses[0, :2] - foot
        heading = math.atan2(leg[1], leg[0]) if math.hypot(*leg) > 1e-9 else poses[0, 2]
        # It reaches the foot with the heading it had (no pivot there), then turns to the leg.
        way = np.vstack([[(self.x, self.y, self.yaw), (self.x, self.y, about)], backwards,
                         [(*foot, backwards[-1, 2]), (*foot, heading),
                          (*poses[0, :2], heading), poses[0]]])
        way = without_repeated_poses(way)
        if self.polyline_clearance_m(way[:, :2]) < self.half_hull_m - 1e-9:
            return None
        return way

    def _way_came(self):
        """
        Return (current piece, the way the boat came on its path: N x 2 metres, to the boat).

        The way is the path's points up to the current piece's start, the boat's foot on that
        piece, and the boat; its pieces before the current piece's index are the path's own.
        """
        index = min(self._piece, len(self._lengths) - 1)
        return index, np.vstack([self._points[:index + 1], self._foot(), (self.x, self.y)])

    def _join_behind(self, poses, join_within_m, retraced):
        """
        Yield (pose, index of the next pose, metres along) of points behind the boat to join at.

        A path whose first pose is within ``join_within_m`` of the way the boat came on its
        current path (that path's pieces up to the boat's foot on it, then the boat), d metres
        back, may retrace that way: a rest planned from where the boat was, while it sailed on.
        The points of its retracing start (``simulation.retraced_behind``: within
        ``RETRACE_CELLS`` of the way, and of its first d + ``join_within_m`` metres) that are
        within ``join_within_m`` of the boat are yielded, furthest along first and
        ``JOIN_TRIES`` at most, each with its piece's heading.  The furthest is just ahead of
        the boat where the path goes on along its way (the boat sails on onto it, where the
        nearest, just behind, would turn it about), or where the path leaves its way behind
        the boat.  The boat that joins one leaves out the path before it, which it sailed.
        Last, when the first pose is further than ``join_within_m`` from the boat, the first
        pose itself: the boat sails back there (a rest planned anew from where it was leaves
        its way at once).  ``retraced`` is ``simulation.retraced_behind`` of the path and that
        way, or None: the path does not start near it.
        """
        if retraced is None:
            return
        _, _, samples, pieces, along = retraced
        within = np.hypot(samples[:, 0] - self.x, samples[:, 1] - self.y) <= join_within_m
        for best in np.flatnonzero(within)[::-1][:JOIN_TRIES]:
            piece = int(pieces[best])
            start, end = poses[piece, :2], poses[piece + 1, :2]
            heading = math.atan2(end[1] - start[1], end[0] - start[0]) \
                if math.hypot(*(end - start)) >= 1e-9 else poses[piece, 2]
            yield np.array([*samples[best], heading]), piece + 1, float(along[best])
        if math.hypot(poses[0, 0] - self.x, poses[0, 1] - self.y) > join_within_m:
            yield poses[0], 1, 0.0

    def _join_points(self, poses, join_within_m):
        """
        Yield (pose, index of the next pose, metres along) of the points the boat may join at.

        The first pose, then points on the path's pieces every ``reach / JOIN_TRIES`` (at least
        a quarter of the tool width) up to ``reach`` along it: ``join_within_m`` and
        ``JOIN_ALONG_RADII`` turning radii (or tool widths, if more).  Each has its piece's
        heading.
        """
        yield poses[0], 1, 0.0
        reach = join_within_m + JOIN_ALONG_RADII * max(self.model.turn_radius_m,
                                                       self.tool_width_m)
        spacing = max(reach / JOIN_TRIES, 0.25 * self.tool_width_m)
        lengths = np.hypot(*np.diff(poses[:, :2], axis=0).T)
        begun = 0.0
        for index, length in enumerate(lengths):
            if begun >= reach:
                return
            if length < 1e-9:
                continue
            start, end = poses[index, :2], poses[index + 1, :2]
            heading = math.atan2(end[1] - start[1], end[0] - start[0])
            # Points on this piece at multiples of the spacing along the path.
            first = math.floor(begun / spacing) + 1
            for along in np.arange(first, math.floor((begun + length) / spacing) + 1) * spacing:
                if along > reach:
                    return
                x, y = start + (end - start) * ((along - begun) / length)
                yield np.array([x, y, heading]), index + 1, float(along)
            begun += length

    def _way_to(self, pose):
        """
        Return the poses (K x 3) from the boat to ``pose``, ending on it, or None if none is clear.

        For a boat that can pivot, a straight leg: zero-length pieces are pivots, to the leg's
        heading and at its end to ``pose``'s.  For one that cannot, a Dubins curve
        (``_curve_to``).
        """
        if not self.model.can_pivot:
            return self._curve_to(pose)
        here = (self.x, self.y, self.yaw)
        if math.hypot(pose[0] - self.x, pose[1] - self.y) < 1e-9:
            return np.array([here, (self.x, self.y, pose[2])])
        heading = math.atan2(pose[1] - self.y, pose[0] - self.x)
        leg = np.array([here, (self.x, self.y, heading), (pose[0], pose[1], heading), pose])
        if self.polyline_clearance_m(leg[:, :2]) < self.half_hull_m - 1e-9:
            return None
        return leg

    def _way_round(self, pose, limit_m):
        """
        Return the poses (K x 3) from the boat round land to ``pose``, ending on it, or None.

        For a boat that can pivot: a shortest way through the land map's cells whose centres
        keep half the hull from land (4 neighbours: a step between two such centres keeps it
        too), from a cell whose centre a straight leg from the boat reaches to one whose
        centre a leg reaches ``pose`` from, pulled tight into the fewest straight legs that
        keep the hull off land.  The boat pivots between legs, as on ``_way_to``'s leg.  The
        cells searched are those a way at most ``limit_m`` long could pass through.  None
        when those cells are more than ``simulation.WAY_ROUND_MAX_CELLS``, or when the way
        found among them is longer than ``limit_m`` (or there is none): the search is
        ``simulation.way_round``'s.  For one that cannot pivot: ``_curved_way_round``.
        """
        if not self.model.can_pivot:
            return self._curved_way_round(pose, limit_m)

        def clear(*points):
            return self.polyline_clearance_m(np.array(points)) >= self.half_hull_m - 1e-9

        corners = way_round((self.x, self.y), pose[:2], self.land_map, self._navigable_centres,
                            clear, limit_m)
        if corners is None:
            return None
        legs = np.diff(corners, axis=0)
        headings = np.arctan2(legs[:, 1], legs[:, 0])
        way = [(self.x, self.y, self.yaw)]
        for (start, end), heading in zip(zip(corners[:-1], corners[1:]), headings):
            way += [(*start, heading), (*end, heading)]
        way = without_repeated_poses(np.vstack([way, pose]))
        if not clear(*way[:, :2]):
            return None
        self._went_round = True
        return way

    def _curved_way_round(self, pose, limit_m):
        """
        Return the poses (K x 3) of a curved way from the boat to ``pose``, or None.

        For a boat that cannot pivot, where land cuts the Dubins curve there (``_curve_to``):
        ``curved_way_between`` from where the boat is.
        """
        way = self.curved_way_between((self.x, self.y, self.yaw), pose, limit_m)
        if way is not None:
            self._went_round = True
        return way

    def curved_way_between(self, begin, end, limit_m):
        """
        Return the poses (K x 3) of a curved way from pose ``begin`` to ``end``, or None.

        The shortest way ``curved_way.curved_way`` finds of pieces of the radius this boat
        holds in its current, and at most ``limit_m`` long.  Its straights keep half the hull
        from land, and what turns keeps ``JOIN_CURVE_SLACK_TOOL_WIDTHS`` more, as
        ``_curve_to``'s curves do.  Its pieces are a quarter of the smaller of a land cell and
        the turn's diameter long, times 1.5: a piece from one cell of the search's lattice
        reaches past the next.  None for a boat of no turning radius (its Dubins curves are
        turns on the spot).
        """
        radius = path_turn_radius_in_m(self.model, math.hypot(*self.current))
        if not (math.isfinite(radius) and radius > 0.0):
            return None
        turning = self.half_hull_m + JOIN_CURVE_SLACK_TOOL_WIDTHS * self.tool_width_m
        return curved_way(begin, end, radius,
                          1.5 * min(self.land_map.resolution, 2.0 * radius) / 4.0,
                          0.25 * self.tool_width_m, self.polyline_clearance_m,
                          self.land_distance, (self.half_hull_m, turning), limit_m)

    def _navigable_centres(self, low, high):
        """
        Return which centres keep half the hull from land: bool [y, x], cells low to high.

        ``low`` and ``high`` are (x, y) cells of the land map, ``high`` excluded: the cells
        whose centre is half the hull from every land square and from the map's edge
        (``coverage_grid.inflate_obstacles`` on them and the land round them).
        """
        land, resolution = self.land_map, self.land_map.resolution
        reach = int(math.ceil(self.half_hull_m / resolution)) + 1
        height, width = land.occupancy.shape
        # The cells and every one within reach of them; off the map is land, and the window's
        # own edge is further than the clearance from the cells asked for.
        padded = np.zeros((high[1] - low[1] + 2 * reach, high[0] - low[0] + 2 * reach), bool)
        rows = slice(max(low[1] - reach, 0), min(high[1] + reach, height))
        columns = slice(max(low[0] - reach, 0), min(high[0] + reach, width))
        padded[rows.start - low[1] + reach:rows.stop - low[1] + reach,
               columns.start - low[0] + reach:columns.stop - low[0] + reach] = \
            land.water[rows, columns]
        safe = inflate_obstacles(padded, self.half_hull_m / resolution)
        return safe[reach:reach + high[1] - low[1], reach:reach + high[0] - low[0]]

    def _curve_to(self, pose):
        """
        Return the shortest Dubins curve (K x 3) from the boat to ``pose``, or None if not clear.

        Its radius is the tightest the boat holds in its current
        (``boat_model.path_turn_radius_in_m``), and its poses are at most a quarter of the tool
        width apart, as the sailed path's are.  Clear: half the hull from land, and a curve
        that turns ``JOIN_CURVE_SLACK_TOOL_WIDTHS`` more.
        """
        from lake_coverage.sailing import dubins_poses, longest_dubins_m
        here = (self.x, self.y, self.yaw)
        if math.hypot(pose[0] - self.x, pose[1] - self.y) < 1e-9 and \
                abs(wrap_angle(pose[2] - self.yaw)) < 1e-9:
            return np.array([here])
        radius = path_turn_radius_in_m(self.model, math.hypot(*self.current))
        if not math.isfinite(radius):
            return None
        land = self.land_map
        curve = dubins_poses(radius, here, pose, 0.25 * self.tool_width_m, longest_dubins_m(
            land.width * land.resolution, land.height * land.resolution))
        if curve is None:
            return None
        turns = len(curve) > 1 and piece_lengths_and_turns(curve)[1].max() > STRAIGHT_TURN_RAD
        needed = self.half_hull_m + (JOIN_CURVE_SLACK_TOOL_WIDTHS * self.tool_width_m
                                     if turns else 0.0)
        if self.polyline_clearance_m(curve[:, :2], needed) < needed - 1e-9:
            return None
        return curve

    def polyline_clearance_m(self, points, within_m=None):
        """
        Return the distance from the polyline through ``points`` to land or the map's edge.

        Exact, to the squares of the land cells (map-frame metres in and out; K x 2, K >= 1).
        Land further than ``within_m`` (None: the hull's half width) is not measured: the
        distance is then at least that.
        """
        land = self.land_map
        resolution = land.resolution
        within_m = self.half_hull_m if within_m is None else within_m
        local = map_to_grid(np.asarray(points, dtype=np.float64).reshape(-1, 2), land.origin)
        height, width = land.occupancy.shape
        # The map's edge: a convex box, so nearest the polyline at one of its points.
        edge = np.minimum(np.minimum(local[:, 0], local[:, 1]),
                          np.minimum(width * resolution - local[:, 0],
                                     height * resolution - local[:, 1])).min()
        if edge <= 0:
            return 0.0
        reach = int(math.ceil(within_m / resolution)) + 1
        low = np.floor(local.min(axis=0) / resolution).astype(int) - reach
        high = np.floor(local.max(axis=0) / resolution).astype(int) + reach + 1
        rows = slice(max(low[1], 0), min(high[1], height))
        columns = slice(max(low[0], 0), min(high[0], width))
        ys, xs = np.nonzero(~land.water[rows, columns])
        far = (reach - 1) * resolution
        if len(xs) == 0:
            return float(min(edge, far))
        xs, ys = (xs + columns.start) * resolution, (ys + rows.start) * resolution
        squares = shapely.box(xs, ys, xs + resolution, ys + resolution)
        line = shapely.LineString(local) if len(local) > 1 else shapely.Point(local[0])
        nearest = shapely.distance(line, squares).min()
        return float(min(edge, nearest, far))

    @property
    def leg_curved(self):
        """Tell whether the boat joined its path on a curve (it cannot pivot), not a leg."""
        return not self.model.can_pivot and bool(self.leg_m)

    @property
    def leg_retraced(self):
        """Tell whether the boat joined its path by sailing its last one backwards."""
        return self._sailing_back

    @property
    def leg_round_land(self):
        """Tell whether the boat joined its path by legs round land (``_way_round``)."""
        return self._went_round

    def change_boat(self, model, current):
        """
        Sail on from where the boat is with another resolved ``model`` and ``current``.

        A boat whose parameters are set while it sails: it keeps its pose, path, visits and
        time, and the speeds of the path's curves are made afresh (its lookahead follows the
        model).

        :raises PlanningInputError: for a current that is not two finite numbers.
        """
        self.current = checked_current(current)
        self.model = model
        if len(self._points):
            self._piece_speeds = self._curve_speeds()

    @property
    def lookahead_m(self):
        """Return how far ahead of its projection on the path the boat steers for, metres."""
        return max(0.25 * self.tool_width_m, 0.25 * self.model.turn_radius_m)

    def turns_too_tight(self, poses):
        """
        Return (tightest, holdable) radii, metres, if ``poses`` turn tighter than this boat holds.

        ``tightest`` is the path's smallest radius of curvature (``boat_model.turn_radii_m``),
        ``holdable`` the boat's radius widened for its current
        (``boat_model.path_turn_radius_in_m``, inf for a current as fast as the boat).  Returns
        None when the path's turns are all within reach; the boat would run wide of the others.
        """
        radii = turn_radii_m(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
        holdable = path_turn_radius_in_m(self.model, math.hypot(*self.current))
        # The relative slack keeps a path planned for exactly this radius from being reported
        # for the rounding of its poses (chords of an arc give its radius to about 1e-12).
        if len(radii) and radii.min() < holdable * (1.0 - 1e-6):
            return float(radii.min()), holdable
        return None

    # What the boat node reads, as it reads a simulation.BoatSimulation.

    @property
    def lake_map(self):
        """Return the grid visits are counted on."""
        return self.grid

    def pose(self):
        """Return (x, y, yaw), metres and radians."""
        return self.x, self.y, self.yaw

    def is_current_path(self, points):
        """Tell whether ``points`` (N x 2 metres) are those of the path being followed."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        return len(self._points) > 0 and np.array_equal(points, self._given)

    def summary(self):
        """Return one line: coverage, repetition, distance, time, cross-track error, stop."""
        state = f'; stopped: {self.stopped}' if self.stopped else ''
        unable = len(self.pivots_it_cannot_make)
        if self.recovery_turns:
            state = (f'; turned on the spot {self.recovery_turns} times off the pivots of its '
                     'paths, where no step kept its hull off land') + state
        if unable:
            state = (f'; turned on the spot at {unable} pivot{"s" * (unable != 1)} of its '
                     'paths, which a boat that cannot pivot (can_pivot false) must turn some '
                     'other way') + state
        return (f'coverage {self.progress():.1%} of {self._reachable_cells} reachable water '
                f'cells of {self.grid.resolution:g} m (from the tool footprint), repetition rate '
                f'{self.repetition_rate():.1%}, sailed {self.distance_m:.1f} m in '
                f'{self.time_s:.1f} s of boat time, cross-track error max '
                f'{self.max_cross_track_m:.3f} m, RMS {self.rms_cross_track_m:.3f} m{state}')

    @property
    def rms_cross_track_m(self):
        """Return the root mean square of the cross-track error over the steps so far."""
        return math.sqrt(self._square_sum / self._samples) if self._samples else 0.0

    def advance(self, seconds, deadline=None, clock=time.monotonic):
        """
        Sail for ``seconds`` of boat time; return True when the path is done or stopped.

        The boat moves in steps of one length (``STEP_TOOL_WIDTHS`` over its fastest ground
        speed); time short of a step is owed to the next call, until the path is done.  So a
        run is the same, step for step, however its time is handed out: in one call, or in a
        node's wall-clock ticks.

        ``deadline``: a time of ``clock()`` (seconds) after which no step begins.  The boat
        time then left is not owed to the next call: ``unsailed_s`` says how much it was (0.0
        when every step was made).  A node that sails faster than its machine steps the boat
        so keeps its ticks short, and the boat's clock runs slower than asked.
        """
        step_s = STEP_TOOL_WIDTHS * self.tool_width_m / (
            self.model.speed_mps + math.hypot(*self.current))
        self._owed_s += float(seconds)
        self.unsailed_s = 0.0
        while self._owed_s >= step_s and not self.finished:
            if deadline is not None and clock() >= deadline:
                self.unsailed_s, self._owed_s = self._owed_s, 0.0
                break
            self._owed_s -= self._step(step_s)
        if self.finished:
            # Time left over when the path is done, or handed out while it is, is not owed to
            # the next path.
            self._owed_s = 0.0
        return self.finished

    # One step.

    def _step(self, dt):
        """Make one step of at most ``dt`` seconds; return the seconds it took."""
        # The hair onto a pose it arrived at takes time of its own (``_arrive``).
        return self._pass_pieces() + self._step_on(dt)

    def _step_on(self, dt):
        """Make the step of ``_step`` past the pieces sailed; return the seconds it took."""
        if self.finished:
            return dt
        if self._stalled():
            self._stop(f'it made good less than {STALL_TOOL_WIDTHS:g} tool widths along the '
                       f'path in {self.stall_s:g} s: the guard against land held it back at '
                       f'({self.x:.1f}, {self.y:.1f})')
            return dt
        pivot = self._pivot_here()
        if pivot is not None:
            if not self.model.can_pivot and self._pivot_counted != self._piece:
                # The path's pivots where no curve fits: turned on the spot all the same, and
                # counted, since the boat it stands for must turn there some other way.
                self._pivot_counted = self._piece
                self.pivots_it_cannot_make.append((self.x, self.y))
            # The path's own turn: a recovery turn begun before it is not taken up after it.
            self._recovering = None
            self._turn_on_the_spot(pivot, dt)
            return dt
        course, ground_speed = self._guidance(dt)
        ground_speed = self._ground_speed_along(course, ground_speed)
        if ground_speed is None:
            self._stop('the current is stronger than the boat: it cannot hold its course')
            return dt
        wx, wy = self._water_velocity(ground_speed * math.cos(course),
                                      ground_speed * math.sin(course))
        speed = math.hypot(wx, wy)
        target = math.atan2(wy, wx) if speed > 1e-9 else self.yaw
        x, y, yaw = self._moved(target, speed, dt)
        if self._keeps_clear(x, y):
            self._recovering = None
            self.speed = speed
            self._go(x, y, yaw, dt)
            return dt
        # Pursuit cuts inside the path's corners, and a boat with no safety margin sails its
        # path exactly half the hull from land: there the path itself is the way.
        used = self._step_along_the_path(ground_speed, dt)
        if used is not None:
            self._recovering = None
            return used
        # As far along the path as the boat is off it: a course 45 degrees to the path's.
        merge = self._foot(abs(self._cross_track()))
        merge_m = math.hypot(merge[0] - self.x, merge[1] - self.y)
        toward = math.atan2(merge[1] - self.y, merge[0] - self.x)
        # The step back is a course over the ground toward the path ahead of the foot, never
        # past the path (beyond it lies the side nearer land), and the boat crabs into the
        # current to make it: its heading through the water is the one to turn to where it
        # must turn on the spot.  It goes no slower over the ground than the current, so that
        # it heads toward the path, not upstream (slower, it would turn into the current and
        # then back again).
        drift = math.hypot(*self.current)
        back = self._crab(toward, max(speed * 0.5, drift)) if merge_m > 1e-6 else None
        back = target if back is None else back[0]
        # On the path already, a step back to it would stand still.
        for fraction in (0.5, 0.2) if merge_m > ON_THE_PATH_M and speed > 1e-9 else ():
            crab = self._crab(toward, max(speed * fraction, drift))
            if crab is None:
                continue
            heading, water_speed, ground = crab
            step_s = min(dt, merge_m / ground) if ground > 1e-9 else dt
            off_heading = abs(wrap_angle(heading - self.yaw))
            if off_heading > math.pi / 2 or (step_s < dt and off_heading > 1e-6):
                # Headed away from the way back, or about to land on the path off its heading
                # (it turns as it steps, and would miss the line): turn to it first.
                break
            x, y, yaw = self._moved(heading, water_speed, step_s)
            if self._keeps_clear(x, y):
                self._recovering = None
                self.speed = water_speed
                self._go(x, y, yaw, step_s)
                return step_s
        # Still not clear: a boat that can pivot turns on the spot toward the path, and sails
        # on along it or back to it the next step.
        if self.model.can_pivot:
            if self._recovering is not None and \
                    abs(wrap_angle(self._recovering - self.yaw)) > 1e-9:
                # A turn once begun goes on to its heading, or the two would take turns.
                self._turn_on_the_spot(self._recovering, dt)
                return dt
            along = self._heading_along_the_path(ground_speed) \
                if abs(self._cross_track()) <= ARRIVED_M else None
            for towards in (along, back):
                if towards is not None and abs(wrap_angle(towards - self.yaw)) > 1e-9:
                    if self._recovering is None:
                        self.recovery_turns += 1
                    self._recovering = towards
                    self._turn_on_the_spot(towards, dt)
                    return dt
        self._stop(f'the next step would bring its hull within {self.half_hull_m:g} m of land '
                   f'at ({self.x:.1f}, {self.y:.1f})')
        return dt

    @property
    def stall_s(self):
        """
        Return the boat time without headway after which the boat stops, seconds.

        ``STALL_S``, or two full turns on the spot, or ten times the headway's distance at
        cruise speed, whichever is longest: a boat slow to turn or to sail is not stalled.
        """
        return max(STALL_S, 4.0 * math.pi / self.model.yaw_rate_rps,
                   10.0 * STALL_TOOL_WIDTHS * self.tool_width_m / self.model.speed_mps)

    def _stalled(self):
        """Note the boat's headway along the path; tell whether it has made none for long."""
        made = self._piece_starts[self._piece] + self._along()
        furthest, since = self._headway
        if made >= furthest + STALL_TOOL_WIDTHS * self.tool_width_m:
            self._headway = (made, self.time_s)
            return False
        return self.time_s - since > self.stall_s

    def _ground_speed_along(self, course, ground_speed):
        """
        Return the ground speed the boat makes along ``course``, at most ``ground_speed``.

        None when the current is stronger than the boat along it.
        """
        # The water velocity that gives that ground velocity against the current.
        cx, cy = self.current
        along = math.cos(course) * cx + math.sin(course) * cy
        room = self.model.speed_mps ** 2 - (cx * cx + cy * cy) + along * along
        if room < 0:
            return None
        # The fastest ground speed along the course the boat can make.
        ground_speed = min(ground_speed, along + math.sqrt(room))
        return None if ground_speed < 0 else ground_speed

    def _crab(self, course, ground_speed):
        """
        Return (heading, speed) through the water and the ground speed along ``course``.

        The ground speed is ``ground_speed``, or less where the current allows no more; None
        when the current is stronger than the boat along ``course``.  With no way to make
        through the water the heading is the boat's own.
        """
        speed = self._ground_speed_along(course, ground_speed)
        if speed is None:
            return None
        wx, wy = self._water_velocity(speed * math.cos(course), speed * math.sin(course))
        water_speed = math.hypot(wx, wy)
        return (math.atan2(wy, wx) if water_speed > 1e-9 else self.yaw), water_speed, speed

    def _water_velocity(self, ground_x, ground_y):
        """Return the velocity through the water, m/s, that makes this one over the ground."""
        return ground_x - self.current[0], ground_y - self.current[1]

    def _piece_direction(self, index):
        """Return the unit direction (ux, uy) of piece ``index`` of the path."""
        start, end = self._points[index], self._points[index + 1]
        length = self._lengths[index]
        return (end[0] - start[0]) / length, (end[1] - start[1]) / length

    def _sailing_direction(self):
        """Return the unit direction of the piece sailed now; None past the end, or on a pivot."""
        index = self._piece
        if index >= len(self._lengths) or self._lengths[index] < 1e-9:
            return None
        return self._piece_direction(index)

    def _heading_along_the_path(self, ground_speed):
        """Return the heading that sails the current piece over the ground, or None."""
        direction = self._sailing_direction()
        if direction is None:
            return None
        crab = self._crab(math.atan2(direction[1], direction[0]), max(ground_speed, 1e-3))
        return None if crab is None or not crab[2] else crab[0]

    def _step_along_the_path(self, ground_speed, dt):
        """
        Sail the path itself for at most ``dt``, no further than its current piece's end.

        The step is straight, from where the boat is to the point that far along the piece
        from its foot, and the boat's heading may turn by one step's turn at most to make it.
        A boat on the path (within ``ARRIVED_M``) may also turn as much as the path does where
        the piece starts: following the path exactly, it turns where the path does, and the
        planner keeps those turns within its radius.  Returns the seconds sailed, or None when
        no such step is clear.
        """
        direction = self._sailing_direction()
        if direction is None:
            return None
        index, (ux, uy) = self._piece, direction
        along = self._along()
        speed = self._ground_speed_along(math.atan2(uy, ux), ground_speed)
        if not speed or speed < 1e-9:
            return None
        start = self._points[index]
        off = abs(self._cross_track())
        was = self.x, self.y, self._clear_for_m

        def refused():
            # A step not made leaves the boat where it was.
            self.x, self.y, self._clear_for_m = was

        reach = speed * dt
        if off <= ON_THE_PATH_M:
            # Pursuit closes on the path only asymptotically, and a path without margin runs
            # exactly half the hull from land: from a hair off it the step along it would
            # graze the clearance by as much.  The boat starts the step on the path instead.
            self.x, self.y = start[0] + ux * along, start[1] + uy * along
            self._clear_for_m -= off
        elif off >= reach:
            return None
        else:
            # Off the line the step meets it at an angle, and is no longer than the boat sails
            # in ``dt``.
            reach = math.sqrt(reach * reach - off * off)
        ahead = min(along + reach, self._lengths[index])
        x, y = start[0] + ux * ahead, start[1] + uy * ahead
        step = math.hypot(x - self.x, y - self.y)
        if step <= 1e-9:
            return refused()
        # Over the ground along the step at ``speed``: the water velocity against the current.
        wx, wy = self._water_velocity(speed * (x - self.x) / step, speed * (y - self.y) / step)
        if math.hypot(wx, wy) > self.model.speed_mps * (1.0 + 1e-9):
            return refused()
        heading = math.atan2(wy, wx)
        limit = self.model.yaw_rate_rps * dt
        if self.model.turn_radius_m > 0:
            limit = min(limit, math.hypot(wx, wy) * dt / self.model.turn_radius_m)
        if index > 0 and self._lengths[index - 1] >= 1e-9 and off <= ARRIVED_M:
            before = self._piece_direction(index - 1)
            limit = max(limit, abs(wrap_angle(math.atan2(uy, ux)
                                              - math.atan2(before[1], before[0]))))
        if abs(wrap_angle(heading - self.yaw)) > limit + 1e-9 or not self._keeps_clear(x, y):
            return refused()
        if self.keep_track and (self.x, self.y) != was[:2]:
            # The hair it moved onto the path is of its track too: from where it was, a
            # straight line to the step's end could cut a corner of the clearance.
            self.track.append((self.x, self.y, self.yaw))
        self.speed = math.hypot(wx, wy)
        used = step / speed
        self._go(x, y, heading, used)
        return used

    def _moved(self, target_yaw, speed, dt):
        """Return the pose after ``dt`` turning toward ``target_yaw`` at ``speed``."""
        limit = self.model.yaw_rate_rps
        if self.model.turn_radius_m > 0:
            limit = min(limit, speed / self.model.turn_radius_m)
        error = wrap_angle(target_yaw - self.yaw)
        yaw = self.yaw + max(-limit, min(limit, HEADING_GAIN * error)) * dt
        x = self.x + (speed * math.cos(yaw) + self.current[0]) * dt
        y = self.y + (speed * math.sin(yaw) + self.current[1]) * dt
        return x, y, yaw

    def _turn_on_the_spot(self, yaw, dt):
        """Turn toward ``yaw`` at the yaw rate, holding position against the current."""
        turn = self.model.yaw_rate_rps * dt
        error = wrap_angle(yaw - self.yaw)
        self.speed = math.hypot(*self.current)
        self._go(self.x, self.y, yaw if abs(error) <= turn else
                 self.yaw + math.copysign(turn, error), dt)

    def _go(self, x, y, yaw, dt):
        self.velocity = ((x - self.x) / dt, (y - self.y) / dt)
        self.yaw_rate = wrap_angle(yaw - self.yaw) / dt
        self._sweep(x, y, yaw)
        self.distance_m += math.hypot(x - self.x, y - self.y)
        self.x, self.y, self.yaw = x, y, wrap_angle(yaw)
        self.time_s += dt
        if self.keep_track:
            self.track.append((self.x, self.y, self.yaw))
        error = self._cross_track()
        self.cross_track_m = error
        self.max_cross_track_m = max(self.max_cross_track_m, abs(error))
        self._square_sum += error * error
        self._samples += 1

    def _stop(self, reason):
        """Hold position (heading into the current), and say why."""
        self.stopped = reason
        self.finished = True
        self.speed = math.hypot(*self.current)
        self.velocity, self.yaw_rate = (0.0, 0.0), 0.0

    # The path.

    def _pass_pieces(self):
        """
        Move on past pieces the boat has sailed, and pivots it has turned; end the path.

        Returns the seconds it took to sail onto a pose it stops at (``_arrive``), or 0.0.
        """
        last = len(self._points) - 1
        arrived_s = 0.0
        while self._piece < last:
            start, end = self._points[self._piece], self._points[self._piece + 1]
            length = self._lengths[self._piece]
            if length < 1e-9:
                # A pivot: passed once the heading is the one that sails the piece after it.
                if abs(wrap_angle(self._pivot_heading(self._piece) - self.yaw)) > 1e-9:
                    return arrived_s
            else:
                along = ((self.x - start[0]) * (end[0] - start[0])
                         + (self.y - start[1]) * (end[1] - start[1])) / length
                near_end = math.hypot(end[0] - self.x, end[1] - self.y) < ARRIVED_M
                if not (near_end or along >= length - ARRIVED_M):
                    return arrived_s
                stops_there = self._piece + 1 == last or self._lengths[self._piece + 1] < 1e-9
                if near_end and stops_there:
                    arrived_s += self._arrive(end)
            self._piece += 1
        self.finished = True
        return arrived_s

    def _arrive(self, pose):
        """
        Sail the hair left onto a pose the boat stops at (a pivot, the path's end).

        Arrived within ``ARRIVED_M``, the boat braking onto it would otherwise stop that far
        short, and the tool would not reach the centre of a lane's last cell.  The hair takes
        the time of braking to rest over it, which is returned (seconds); a hair that would
        bring the hull onto land is not sailed (0.0).
        """
        gap = math.hypot(pose[0] - self.x, pose[1] - self.y)
        if gap == 0.0 or not self._keeps_clear(float(pose[0]), float(pose[1])):
            return 0.0
        self.speed = 0.0
        seconds = math.sqrt(2.0 * gap * STOPPING_S / self.model.speed_mps)
        self._go(float(pose[0]), float(pose[1]), self.yaw, seconds)
        return seconds

    def _pivot_here(self):
        """Return the heading to turn to when the boat stands on a pivot of the path."""
        index = self._piece
        if index < len(self._lengths) and self._lengths[index] < 1e-9:
            return self._pivot_heading(index)
        return None

    def _pivot_heading(self, index):
        """
        Return the heading the pivot ``index`` of the path turns the boat to.

        The path's heading after it, or in a current the heading through the water that sails
        the piece after it at cruise speed over the ground (as far as the current allows): a
        boat that set off on the path's heading would be set off its line before it had
        turned the difference.
        """
        yaw = float(self._yaws[index + 1])
        if self.current == (0.0, 0.0) or index + 1 >= len(self._lengths) or \
                self._lengths[index + 1] < 1e-9:
            return yaw
        ux, uy = self._piece_direction(index + 1)
        crab = self._crab(math.atan2(uy, ux), self.model.speed_mps)
        return yaw if crab is None or not crab[2] else crab[0]

    def _guidance(self, dt):
        """Return (course, speed) over the ground toward the lookahead point."""
        target = self._lookahead_point()
        speed = min(self.model.speed_mps, self._curve_speed())
        # Slow to a stop on a pivot or the path's end, and land on it, never past it.
        distance = self._distance_to_stop()
        if distance is not None:
            # A constant deceleration, cruise to rest in STOPPING_S: the speed from which it
            # stops in the distance left.
            braking = self.model.speed_mps / STOPPING_S
            speed = min(math.sqrt(2.0 * braking * distance), distance / dt, speed)
        return math.atan2(target[1] - self.y, target[0] - self.x), speed

    def _lookahead_point(self):
        """Return the point ``lookahead_m`` along the path from the projection, or a pivot."""
        points, lengths = self._points, self._lengths
        left = self.lookahead_m + self._along()
        for index in range(self._piece, len(lengths)):
            length = lengths[index]
            if length < 1e-9:
                return points[index]
            if left <= length:
                return points[index] + (points[index + 1] - points[index]) * (left / length)
            left -= length
        return points[-1]

    def _curve_speed(self):
        """Return the speed the yaw rate allows on the path's curves just ahead."""
        speed, ahead = self.model.speed_mps, -self._along()
        reach = self.lookahead_m + self.model.speed_mps * STOPPING_S
        for index in range(self._piece, len(self._lengths)):
            length = self._lengths[index]
            if length < 1e-9 or ahead > reach:
                break
            speed = min(speed, self._piece_speeds[index])
            ahead += length
        return speed

    def _curve_speeds(self):
        """
        Return the fastest ground speed, m/s, at which the boat's heading turns as each piece's.

        In still water the heading is the path's, and turns at most at the yaw rate: the
        speed is the yaw rate times the piece's length over its turn (infinite on a piece
        that does not turn).  In a current the heading is the crab heading into it, which
        turns faster than the path where the current comes from behind; and a boat slow
        through the water turns no tighter than its radius there.  So on each turning piece
        the speed is the fastest of ``CURVE_SPEED_TRIES`` ground speeds, from cruise speed
        down, at which the crab headings at the piece's two ends differ by no more than the
        boat can turn while it sails the piece, or the one that comes nearest.  None is so
        slow that the boat goes through the water along its course slower than it must to
        turn at its radius (slower, it crabs ever more sideways and steers ever less).
        """
        lengths, yaws, model = self._lengths, self._yaws, self.model
        turns = np.abs(wrap_angle(yaws[1:] - yaws[:-1]))
        turning = (turns > 1e-9) & (lengths >= 1e-9)
        speeds = np.full(len(lengths), math.inf)
        speeds[turning] = model.yaw_rate_rps * lengths[turning] / turns[turning]
        if self.current == (0.0, 0.0) or not turning.any():
            return speeds
        length = lengths[turning]
        # Rows: the piece's two ends; columns: the turning pieces.
        ends = np.stack([yaws[:-1][turning], yaws[1:][turning]])
        ux, uy = np.cos(ends), np.sin(ends)
        cx, cy = self.current
        drift = math.hypot(cx, cy)
        along = ux * cx + uy * cy
        fastest = along + np.sqrt(np.maximum(
            model.speed_mps ** 2 - drift * drift + along * along, 0.0))

        def shortfall(ground_speed):
            # How many times over the turn the crab heading needs is what the boat can turn.
            ground = np.minimum(ground_speed, fastest)
            wx, wy = ground * ux - cx, ground * uy - cy
            needed = np.abs(wrap_angle(np.arctan2(wy[1], wx[1]) - np.arctan2(wy[0], wx[0])))
            rate = np.full(len(length), model.yaw_rate_rps)
            if model.turn_radius_m > 0:
                rate = np.minimum(rate, np.hypot(wx, wy).min(axis=0) / model.turn_radius_m)
            possible = rate * length / np.maximum(ground.mean(axis=0), 1e-9)
            return needed / np.maximum(possible, 1e-12)

        turning_water = min(model.speed_mps, model.yaw_rate_rps * model.turn_radius_m)
        slowest = np.clip(along.max(axis=0) + turning_water, 0.1 * model.speed_mps,
                          model.speed_mps)
        tries = np.linspace(0.0, 1.0, CURVE_SPEED_TRIES)[:, None]
        candidates = model.speed_mps - tries * (model.speed_mps - slowest)[None, :]
        shortfalls = np.array([shortfall(candidate) for candidate in candidates])
        held = shortfalls <= 1.0
        chosen = np.where(held.any(axis=0), held.argmax(axis=0), shortfalls.argmin(axis=0))
        speeds[turning] = np.minimum(speeds[turning],
                                     candidates[chosen, np.arange(len(length))])
        return speeds

    def _distance_to_stop(self):
        """Return the distance along the path to the next pivot or the end, if near."""
        distance = -self._along()
        for index in range(self._piece, len(self._lengths)):
            if self._lengths[index] < 1e-9:
                return max(distance, 0.0)
            distance += self._lengths[index]
            if distance > self.model.speed_mps * STOPPING_S * 4:
                return None
        return max(distance, 0.0)

    def _along(self):
        """Return how far along its current piece the boat's projection is, metres."""
        index = self._piece
        if index >= len(self._lengths) or self._lengths[index] < 1e-9:
            return 0.0
        start, end = self._points[index], self._points[index + 1]
        length = self._lengths[index]
        return max(0.0, min(length, ((self.x - start[0]) * (end[0] - start[0])
                                     + (self.y - start[1]) * (end[1] - start[1])) / length))

    def _foot(self, ahead_m=0.0):
        """Return the point of the current piece nearest the boat, or ``ahead_m`` on from it."""
        index = min(self._piece, len(self._lengths) - 1)
        start, end = self._points[index], self._points[index + 1]
        length = self._lengths[index]
        if length < 1e-9:
            return start
        return start + (end - start) * (min(length, self._along() + ahead_m) / length)

    def _cross_track(self):
        """Return the signed distance from the boat to the current piece (left positive)."""
        index = min(self._piece, len(self._lengths) - 1)
        if index < 0:
            return 0.0
        start, end = self._points[index], self._points[index + 1]
        length = self._lengths[index]
        if length < 1e-9:
            return math.hypot(self.x - start[0], self.y - start[1])
        return ((end[0] - start[0]) * (self.y - start[1])
                - (end[1] - start[1]) * (self.x - start[0])) / length

    # Land.

    def _keeps_clear(self, x, y):
        """
        Tell whether the hull keeps clear of land all along the straight step to (x, y).

        A step the boat then makes must follow: the margin kept is the one at (x, y).
        """
        moved = math.hypot(x - self.x, y - self.y)
        if moved < self._clear_for_m:
            # The distance to land shrinks by at most the distance moved, along the step too.
            self._clear_for_m -= moved
            return True
        margin = self.land_distance(x, y) - self.half_hull_m
        if margin < -1e-9:
            return False
        # Each point of the step is within half of it of one end: with that much margin at
        # both ends the whole step is clear; else it is measured exactly (past a corner of
        # land the middle of a step comes nearer than its ends).
        if min(margin, self._clear_for_m) < 0.5 * moved and \
                self.polyline_clearance_m([(self.x, self.y), (x, y)]) < self.half_hull_m - 1e-9:
            return False
        self._clear_for_m = margin
        return True

    def land_distance(self, x, y):
        """Return the distance from (x, y) to the nearest land square or the map's edge."""
        land = self.land_map
        resolution = land.resolution
        # In the map's grid frame: its origin may be turned (lanes at an angle).
        (local_x, local_y), = map_to_grid([[x, y]], land.origin)
        height, width = land.occupancy.shape
        edge = min(local_x, local_y, width * resolution - local_x, height * resolution - local_y)
        if edge <= 0:
            return 0.0
        reach = int(math.ceil((self.half_hull_m + self.tool_width_m) / resolution)) + 1
        column, row = int(local_x // resolution), int(local_y // resolution)
        rows = slice(max(row - reach, 0), min(row + reach + 1, height))
        columns = slice(max(column - reach, 0), min(column + reach + 1, width))
        ys, xs = np.nonzero(~land.water[rows, columns])
        far = reach * resolution
        if len(xs) == 0:
            return min(edge, far)
        xs = (xs + columns.start) * resolution
        ys = (ys + rows.start) * resolution
        dx = np.maximum(np.maximum(xs - local_x, local_x - xs - resolution), 0.0)
        dy = np.maximum(np.maximum(ys - local_y, local_y - ys - resolution), 0.0)
        return float(min(edge, np.hypot(dx, dy).min(), far))

    # The tool.

    def _sweep(self, x, y, yaw):
        """Count a visit for each cell whose centre the tool starts sweeping this step."""
        # On Python floats: a step's tool covers a handful of cells, where numpy's overhead
        # for arrays that small was most of a sail's time.  The arithmetic is
        # geometry.points_to_cells' and cell_centre's, in the same order.
        half = self.tool_width_m / 2.0
        # From where it is (not yet moved) to (x, y, yaw).
        x0, y0, yaw0 = self.x, self.y, self.yaw
        corners = ((x0 - half * math.sin(yaw0), y0 + half * math.cos(yaw0)),
                   (x - half * math.sin(yaw), y + half * math.cos(yaw)),
                   (x + half * math.sin(yaw), y - half * math.cos(yaw)),
                   (x0 + half * math.sin(yaw0), y0 - half * math.cos(yaw0)))
        grid = self.grid
        resolution, origin = grid.resolution, grid.origin
        cells = [map_point_to_grid(corner_x, corner_y, origin) for corner_x, corner_y in corners]
        columns = [math.floor(grid_x / resolution) for grid_x, _ in cells]
        rows = [math.floor(grid_y / resolution) for _, grid_y in cells]
        height, width = self.visit_counts.shape
        water = self._water
        low_x = min(point[0] for point in corners) - 1e-12
        high_x = max(point[0] for point in corners) + 1e-12
        low_y = min(point[1] for point in corners) - 1e-12
        high_y = max(point[1] for point in corners) + 1e-12
        under = set()
        for row in range(max(min(rows), 0), min(max(rows), height - 1) + 1):
            for column in range(max(min(columns), 0), min(max(columns), width - 1) + 1):
                centre = cell_centre(column, row, grid)
                # The box test: a tool standing still sweeps its segment, not the whole line.
                if water[row][column] and low_x <= centre[0] <= high_x and \
                        low_y <= centre[1] <= high_y and \
                        (_in_triangle(centre, corners[0], corners[1], corners[2])
                         or _in_triangle(centre, corners[0], corners[2], corners[3])):
                    under.add((column, row))
        entered = under - self._under_tool
        if entered:
            # Most steps enter no cell: no array for them.
            entered = np.array(sorted(entered), dtype=np.int64).reshape(-1, 2)
            self._enter_all(entered[:, 0], entered[:, 1])
        self._under_tool = under


def _in_triangle(point, a, b, c):
    """
    Tell whether ``point`` lies in the triangle ``a``, ``b``, ``c`` (either winding), or on it.

    A point within ``ON_EDGE_M2`` / (edge length) of an edge's line counts as on it.
    """
    def side(p, q):
        return (q[0] - p[0]) * (point[1] - p[1]) - (q[1] - p[1]) * (point[0] - p[0])
    first, second, third = side(a, b), side(b, c), side(c, a)
    return (first >= -ON_EDGE_M2 and second >= -ON_EDGE_M2 and third >= -ON_EDGE_M2) or \
        (first <= ON_EDGE_M2 and second <= ON_EDGE_M2 and third <= ON_EDGE_M2)


@dataclass(frozen=True)
class SteeringReport:
    """
    What the kinematic boat did on a sailed path: its figures, measured on its real track.

    :ivar current: (cx, cy) m/s.
    :ivar finished: whether it reached the path's end (False: it stopped, see ``stopped``).
    :ivar stopped: why it stopped, or None.
    :ivar time_s: boat time it sailed, seconds.
    :ivar max_cross_track_m, rms_cross_track_m: its distance from the path.
    :ivar lowest_clearance_m: the smallest distance from its track to land (exact, polyline).
    :ivar swept_coverage: the share of the sweepable water its tool swept along its track.
    :ivar coverage, repetition_rate: of the coverage cells, visits counted from the tool's
        footprint.
    :ivar pivots_it_cannot_make: the path's pivots it turned on the spot at though its model
        cannot pivot (``SteeringBoat.pivots_it_cannot_make``); 0 for a boat that can.
    :ivar recovery_turns: how often it turned on the spot off the path's pivots, where no step
        toward or along the path kept its hull off land (``SteeringBoat.recovery_turns``).
    """

    current: tuple
    finished: bool
    stopped: object
    time_s: float
    max_cross_track_m: float
    rms_cross_track_m: float
    lowest_clearance_m: float
    swept_coverage: float
    coverage: float
    repetition_rate: float
    pivots_it_cannot_make: int = 0
    recovery_turns: int = 0

    def as_dict(self):
        """Return the figures as a plain dictionary, for JSON."""
        return asdict(self)


def legs_nearer_land(poses, lake_map, land_clearance, distance_m):
    """
    Return the indices of the path's legs that come nearer ``lake_map``'s land than ``distance_m``.

    :param poses: float (N, 2 or 3), map-frame metres; leg ``i`` runs from pose ``i`` to
        ``i + 1`` (a pivot's leg has no length).
    :param land_clearance: ``sailing.LandClearance`` of ``lake_map``'s water (grid metres).
    :param distance_m: half the hull: a leg exactly that far from land keeps clear.
    """
    points = map_to_grid(np.asarray(poses, dtype=np.float64)[:, :2], lake_map.origin)
    return np.flatnonzero(land_clearance.pieces_within(points, distance_m))


def checked_current(current):
    """
    Return a current (cx, cy) as two floats, m/s.

    :raises PlanningInputError: for anything but two finite numbers.
    """
    if len(current) != 2 or not all(math.isfinite(value) for value in current):
        raise PlanningInputError(f'the current must be two finite numbers of m/s, got '
                                 f'{tuple(current)}')
    return float(current[0]), float(current[1])


def steer(route, lake_map, sailed, current=(0.0, 0.0), observe=None, every_s=1.0):
    """
    Sail a SailedPath with the kinematic boat and measure what it did.

    :param route: the CoverageRoute the path was made from (its grid and boat).
    :param lake_map: the LakeMap whose land the hull keeps clear of: the map as loaded, also
        when the route was planned on a grid turned to the lanes.
    :param sailed: the ``sailing.SailedPath``.
    :param current: (cx, cy), m/s over the ground.
    :param observe: None, or ``observe(boat)``, called with the SteeringBoat on the path's
        first pose, then after each ``every_s`` seconds of boat time it sails, the last time
        once it is done or stopped (a recording's samples).  The run is the same step for
        step with or without it (``SteeringBoat.advance``).
    :raises PlanningInputError: for a current that is not two finite numbers.
    """
    current = checked_current(current)
    boat = route.grid.boat
    steering = SteeringBoat(route.grid.lake_map, lake_map, sailed.model, boat.tool_width_m,
                            boat.hull_width_m, current)
    steering.start_path(sailed.poses)
    # Bounded: a boat that cannot make progress stops on its own, but never sail for more
    # than ten times the estimate.
    bound_s = 10.0 * sailed.estimated_time_s + 60.0
    if observe is None:
        steering.advance(bound_s)
    else:
        observe(steering)
        sailed_s = 0.0
        while sailed_s < bound_s and not steering.finished:
            chunk_s = min(every_s, bound_s - sailed_s)
            steering.advance(chunk_s)
            sailed_s += chunk_s
            observe(steering)
    if not steering.finished:
        steering.stopped = 'it did not reach the end in ten times the estimated time'
    swept, sweepable, lowest = track_figures(np.array(steering.track), route.grid, route.start,
                                             lake_map)
    return SteeringReport(
        current=tuple(float(value) for value in current),
        finished=steering.stopped is None,
        stopped=steering.stopped,
        time_s=steering.time_s,
        max_cross_track_m=steering.max_cross_track_m,
        rms_cross_track_m=steering.rms_cross_track_m,
        lowest_clearance_m=lowest,
        swept_coverage=swept / sweepable if sweepable else 0.0,
        coverage=steering.progress(),
        repetition_rate=steering.repetition_rate(),
        pivots_it_cannot_make=len(steering.pivots_it_cannot_make),
        recovery_turns=steering.recovery_turns)


def track_figures(track, grid, start, lake_map):
    """
    Return (swept m2, sweepable m2, lowest clearance m) of a boat's track (N x 3, map frame).

    :param grid: the CoverageGrid whose navigable cells reachable from ``start`` (a coverage
        cell) are the sweepable water; the swept area is measured in its frame.
    :param lake_map: the LakeMap whose land the clearance is measured to: exact distances to
        its land squares, the map's edge and its shore.
    """
    from lake_coverage.sailing import LandClearance, swept_area, sweepable_water
    grid_origin = grid.lake_map.origin
    on_grid = np.column_stack([map_to_grid(track[:, :2], grid_origin),
                               track[:, 2] - grid_origin[2]])
    water = sweepable_water(grid.navigable, start, grid.boat.tool_width_m)
    swept, _ = swept_area(on_grid, grid.boat.tool_width_m, water)
    land = LandClearance(lake_map.water, lake_map.resolution, lake_map.shore)
    lowest = land.lowest_distance(map_to_grid(track[:, :2], lake_map.origin),
                                  grid.boat.clearance_m + lake_map.resolution)
    return swept, float(water.area), lowest

"""
A simulated boat sailing a path over a lake map and counting the cells it enters.

The boat moves along the path's polyline at a constant speed.  Each segment is rasterised into
the cells it crosses (``geometry.line_cells``); the boat enters a cell when it passes that
cell's point on the segment, and every entry is one visit.  On a path of cell centres this gives
exactly the route's visits, so the boat's repetition rate equals the planner's.
"""

import math

from lake_coverage.arrays import ragged_ranges
from lake_coverage.geometry import (
    cell_centres, distances_to_segments, feet_on_segments, grid_to_map, map_to_grid,
    on_water, points_to_cells, travel_headings)
from lake_coverage.preparation import reachable_from
from lake_coverage.route import distinct_values, repetition_rate
from lake_coverage.search import astar
import numpy as np


#: Points of a path looked at for land, per map cell of its length.
LAND_SAMPLES_PER_CELL = 10
#: A new path retraces the boat's way while it is within this many cells of it: the planner
#: starts a rest at the centre of the cell nearest the boat, within half a diagonal of it.
RETRACE_CELLS = math.sqrt(0.5)
#: How far apart, in cells, a new path's start is compared with the boat's way.
RETRACE_SPACING_CELLS = 0.25
#: Samples of a new path's start measured against the way at once (``retracing_start``).
_RETRACE_SAMPLES_AT_ONCE = 64
#: A boat with no straight leg to a new path's first pose sails there round the land by a way
#: through the cells at most this many times as long as the straight line and the join
#: distance together (``way_round``) ...
WAY_ROUND_LIMIT = 2.0
#: ... searched among this many map cells at most (a search in Python, about 0.1 s for these:
#: the boat node's callback waits for it).
WAY_ROUND_MAX_CELLS = 40_000


def retracing_start(points, way, reach_m, spacing_m, within_m):
    """
    Return the start of the polyline ``points`` that retraces the polyline ``way``.

    ``points`` is sampled every ``spacing_m`` from its first point, and at ``reach_m`` (or its
    end, if nearer); the samples up to the first one further than ``within_m`` from ``way``
    are returned: (K x 2 points, the K indices of the pieces of ``points`` they lie on, the K
    metres along ``points``).  K is 0 when ``points`` starts off the way, or has no length.
    Any one frame, metres.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    way = np.asarray(way, dtype=np.float64).reshape(-1, 2)
    empty = np.zeros((0, 2)), np.zeros(0, dtype=np.int64), np.zeros(0)
    if len(points) < 2 or len(way) < 2:
        return empty
    lengths = np.hypot(*np.diff(points, axis=0).T)
    begins = np.concatenate([[0.0], np.cumsum(lengths)])
    reach = min(reach_m, begins[-1])
    along = np.append(np.arange(0.0, reach, spacing_m), reach)
    pieces = np.clip(np.searchsorted(begins, along, side='right') - 1, 0, len(lengths) - 1)
    fraction = np.divide(along - begins[pieces], lengths[pieces], out=np.zeros(len(along)),
                         where=lengths[pieces] > 0)
    samples = points[pieces] + fraction[:, None] * (points[pieces + 1] - points[pieces])
    # A few samples at a time, up to the first off the way: a rest retraces metres of a reach
    # that can be kilometres (10 km of way took 1.2 s with every sample measured).
    retracing = len(samples)
    for first in range(0, len(samples), _RETRACE_SAMPLES_AT_ONCE):
        off_way = distances_to_segments(samples[first:first + _RETRACE_SAMPLES_AT_ONCE],
                                        way[:-1], way[1:])
        departs = np.flatnonzero(off_way > within_m)
        if len(departs):
            retracing = first + int(departs[0])
            break
    return samples[:retracing], pieces[:retracing], along[:retracing]


def last_piece_near(point, way, within_m):
    """
    Return (index, foot) of the last piece of the polyline ``way`` within ``within_m`` of a point.

    ``foot`` is the point of that piece nearest ``point``; None when no piece is that near (or
    ``way`` has no piece).  Any one frame, metres.
    """
    way = np.asarray(way, dtype=np.float64).reshape(-1, 2)
    if len(way) < 2:
        return None
    feet, distances = feet_on_segments(point, way[:-1], way[1:])
    near = np.flatnonzero(distances <= within_m)
    if len(near) == 0:
        return None
    return int(near[-1]), feet[near[-1]]


def retraced_behind(points, way, join_within_m, resolution):
    """
    Return the start of a new path ``points`` that retraces the way a boat came, or None.

    ``way`` (N x 2) is the way the boat came on its current path, ending at the boat.  When
    ``points`` starts within ``join_within_m`` of it (``last_piece_near``: piece ``index``,
    ``foot``), d metres back from the boat along it, the start of ``points`` within
    ``RETRACE_CELLS`` cells of ``resolution`` of the way from that piece on, and within its
    first d + ``join_within_m`` metres, is sampled every ``RETRACE_SPACING_CELLS`` cells
    (``retracing_start``): (index, foot, samples, their pieces of ``points``, metres along).
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    way = np.asarray(way, dtype=np.float64).reshape(-1, 2)
    near = last_piece_near(points[0], way, join_within_m) if len(points) > 1 else None
    if near is None:
        return None
    index, foot = near
    behind_m = float(np.hypot(*np.diff(way[index:], axis=0).T).sum()) - \
        math.hypot(*(foot - way[index]))
    samples, pieces, along = retracing_start(
        points, way[index:], behind_m + join_within_m, RETRACE_SPACING_CELLS * resolution,
        RETRACE_CELLS * resolution)
    return index, foot, samples, pieces, along


def jump_reason(first, boat, way, join_within_m, kind, kept='the boat'):
    """
    Return why a boat at ``boat`` (x, y) was put on a new path's ``first`` point, for the log.

    ``way`` (N x 2) is the way it came on its current path, ending at the boat, and ``kind``
    the ways it tried, such as 'a straight leg'.  A first point within ``join_within_m`` of the
    boat, or of its way, had no way there that kept ``kept`` off land; one further from both is
    too far for a rest.  Map metres.
    """
    gap = math.dist(first, boat)
    if gap <= join_within_m:
        return f'no way there keeps {kept} off land ({kind})'
    way = np.asarray(way, dtype=np.float64).reshape(-1, 2)
    off_way = feet_on_segments(first, way[:-1], way[1:])[1].min() if len(way) > 1 else gap
    if off_way <= join_within_m:
        return (f'it starts {off_way:.2f} m from the way the boat came, and no way back there '
                f'keeps {kept} off land ({kind})')
    return (f'it starts {gap:.2f} m from the boat and {off_way:.2f} m from the way it came, '
            f'further than a rest does ({join_within_m:.2f} m)')


def first_land_along(points, lake_map):
    """
    Return how far along a polyline (N x 2 map metres) it first is in land of ``lake_map``.

    The path is looked at every tenth of a cell (``LAND_SAMPLES_PER_CELL``), corners of land
    cells included, so the answer is at most a tenth of a cell past where it enters land.
    0.0 when it starts on land, ``math.inf`` when it never enters land.  Off the map is land.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    lengths = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 else np.zeros(0)
    cumulative = np.concatenate([[0.0], np.cumsum(lengths)])
    spacing = lake_map.resolution / LAND_SAMPLES_PER_CELL
    pieces = np.maximum(1, np.ceil(lengths / spacing).astype(np.int64))
    segment, along_piece = ragged_ranges(pieces)
    fraction = along_piece / pieces[segment]
    samples = np.concatenate([points[segment] + fraction[:, None] *
                              (points[segment + 1] - points[segment]), points[-1:]])
    along = np.concatenate([cumulative[segment] + fraction * lengths[segment],
                            cumulative[-1:]])
    hits = np.flatnonzero(~on_water(samples, lake_map))
    return float(along[hits[0]]) if len(hits) else math.inf


def counted_entries(points, cells):
    """
    Return the cells a boat counts along a polyline, as ``BoatSimulation`` counts them.

    ``points`` is (N, 2) metres and ``cells`` (N, 2) the cell of each.  Each segment is
    rasterised into the cells it crosses (``geometry.line_cells``, its first cell left out: the
    cell the segment before ended in); the boat enters a cell at that cell's point on the
    segment.  Returns (cumulative, (along, x, y)): the metres along the polyline at each of its
    N points, and for every entry in order how far along it is and its cell.  All segments at
    once.
    """
    segment_lengths = np.hypot(*np.diff(points, axis=0).T) if len(points) > 1 \
        else np.zeros(0)
    cumulative = np.concatenate([[0.0], np.cumsum(segment_lengths)])
    steps = np.diff(cells, axis=0)
    counts = np.abs(steps).max(axis=1) if len(steps) else np.zeros(0, dtype=np.int64)
    segment, step = ragged_ranges(counts)
    step += 1
    fraction = step / counts[segment] if len(segment) else np.zeros(0)
    entry_x = np.rint(cells[segment, 0] + fraction * steps[segment, 0]).astype(np.int64)
    entry_y = np.rint(cells[segment, 1] + fraction * steps[segment, 1]).astype(np.int64)
    entry_along = cumulative[segment] + fraction * segment_lengths[segment]
    return cumulative, (entry_along, entry_x, entry_y)


def counted_land_along(points, counting_map, land_map):
    """
    Return how far along a polyline (N x 2 map metres) a sliding boat first meets land.

    That is where the polyline itself first is in land of ``land_map`` (``first_land_along``),
    or, if sooner, where the boat counting on ``counting_map``'s cells enters a cell whose
    centre is land of ``land_map`` (``counted_entries``).  The cells it counts are those of
    the step line between the cells of each two points: some the polyline only passes,
    within half a cell, so a boat that stopped only before the polyline's land could still
    count a cell of land it passed close by.  ``math.inf`` when it meets none; 0.0 when it
    starts on land.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    real = first_land_along(points, land_map)
    if len(points) < 2 or real == 0.0:
        return real
    _, (along, xs, ys) = counted_entries(points, points_to_cells(points, counting_map))
    centres = cell_centres(np.column_stack([xs, ys]), counting_map)
    hits = np.flatnonzero(~on_water(centres, land_map))
    return min(real, float(along[hits[0]])) if len(hits) else real


def way_round(here, there, land_map, passable, clear, limit_m):
    """
    Return the corners (K x 2 map metres) of a way round land from ``here`` to ``there``, or None.

    A shortest way through the cells of ``land_map`` that ``passable(low, high)`` marks (bool
    [y, x] over the cells (x, y) from ``low`` to ``high``, excluded), by 4 neighbours: a step
    between two of their centres must keep whatever ``clear`` asks.  It leaves ``here`` for the
    nearest such centre among its cell's and its neighbours' that ``clear(here, centre)``, and
    reaches ``there`` the same way, and it is pulled tight into the fewest straight legs that
    are ``clear``: from each corner, on to the furthest point of the way a clear leg reaches.
    The corners run from ``here`` to ``there``.  The cells searched are those a way at most
    ``limit_m`` long could pass through: None when they are more than ``WAY_ROUND_MAX_CELLS``,
    when the way is longer than ``limit_m``, or when there is none.
    """
    here, there = np.asarray(here, dtype=np.float64), np.asarray(there, dtype=np.float64)
    resolution, (height, width) = land_map.resolution, land_map.occupancy.shape
    ends = map_to_grid(np.array([here, there]), land_map.origin) / resolution
    cells = np.clip(np.floor(ends).astype(int), 0, (width - 1, height - 1))
    # A way at most limit_m long stays in the ellipse with the two ends as foci, whose half
    # minor axis is the most it reaches out of their box.
    gap = math.dist(here, there)
    reach_m = math.sqrt(max(limit_m ** 2 - gap ** 2, 0.0)) / 2.0
    margin = int(math.ceil(reach_m / resolution)) + 1
    low = np.maximum(cells.min(axis=0) - margin, 0)
    high = np.minimum(cells.max(axis=0) + margin + 1, (width, height))
    if np.prod(high - low) > WAY_ROUND_MAX_CELLS:
        return None
    navigable = passable(low, high)

    def centre(cell):
        return grid_to_map((np.asarray(cell, dtype=np.float64) + low + 0.5) * resolution,
                           land_map.origin)[0]

    ends_cells = []
    for point, (column, row) in zip((here, there), cells - low):
        # The end's own cell first, then its neighbours, nearest the point first.
        around = sorted(((column + dx, row + dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                         if 0 <= column + dx < navigable.shape[1]
                         and 0 <= row + dy < navigable.shape[0]
                         and navigable[row + dy, column + dx]),
                        key=lambda cell: math.dist(centre(cell), point))
        reached = next((cell for cell in around if clear(point, centre(cell))), None)
        if reached is None:
            return None
        ends_cells.append(reached)
    cells_path = astar(navigable, ends_cells[0], ends_cells[1])
    if cells_path is None:
        return None
    points = [here] + [centre(cell) for cell in cells_path] + [there]
    corners, at = [here], 0
    while at < len(points) - 1:
        to = at + 1
        while to + 1 < len(points) and clear(points[at], points[to + 1]):
            to += 1
        corners.append(points[to])
        at = to
    corners = np.array(corners)
    if np.hypot(*np.diff(corners, axis=0).T).sum() > limit_m:
        return None
    return corners


class VisitCounts:
    """
    Visit counts on a grid and the figures read from them: progress and repetition rate.

    Shared by the boats that count visits (``BoatSimulation`` and ``steering.SteeringBoat``).
    The running counts are kept as cells are entered, so that a node's timer tick never sums
    the whole grid.
    """

    def __init__(self, shape, sweepable=None):
        self.visit_counts = np.zeros(shape, dtype=np.int64)
        self.reachable = np.zeros(shape, dtype=bool)
        #: The water progress counts (bool [y, x]), or None for all the water: the cells of
        #: the real lake when the map shows water that is land in it.
        self.sweepable = sweepable
        self.visits = 0
        self._distinct_cells = 0
        self._reachable_cells = 0
        self._covered_reachable_cells = 0
        # The (water, cell) of the current path's start that progress was counted from.
        self._progress_from = None

    def _count_reachable(self, reachable):
        """Take the water reachable from a new path's start, which progress is a share of."""
        self._progress_from = None
        self.reachable = reachable
        self._reachable_cells = int(reachable.sum())
        self._covered_reachable_cells = int(((self.visit_counts > 0) & reachable).sum())

    def _count_reachable_from(self, water, cell):
        """
        Count progress on the water reachable from a path's first ``cell`` (x, y), and sweepable.

        ``water`` is bool [y, x] on the counting grid.  A first cell that is not sweepable (the
        boat set off beside a rock the map does not show) counts the sweepable cells of the
        water reachable from it.
        """
        x, y = cell
        if self.sweepable is None:
            reachable = reachable_from(water, (x, y))
        elif self.sweepable[y, x]:
            reachable = reachable_from(water & self.sweepable, (x, y))
        else:
            reachable = reachable_from(water, (x, y)) & self.sweepable
        self._count_reachable(reachable)
        self._progress_from = (water, cell)

    def set_sweepable(self, sweepable):
        """Count progress on ``sweepable`` water (bool [y, x], None: all) from now on."""
        self.sweepable = sweepable
        if self._progress_from is not None:
            self._count_reachable_from(*self._progress_from)

    def _enter(self, x, y):
        self.visit_counts[y, x] += 1
        self.visits += 1
        if self.visit_counts[y, x] == 1:
            self._distinct_cells += 1
            self._covered_reachable_cells += int(self.reachable[y, x])

    def _enter_all(self, xs, ys):
        """Enter the cells (xs[i], ys[i]) in turn: ``_enter`` for many cells at once."""
        if len(xs) < 8:
            for x, y in zip(xs.tolist(), ys.tolist()):
                self._enter(x, y)
            return
        width = self.visit_counts.shape[1]
        flat = ys * width + xs
        cells = distinct_values(flat)
        counts = self.visit_counts.reshape(-1)
        new = cells[counts[cells] == 0]
        np.add.at(counts, flat, 1)
        self.visits += len(flat)
        self._distinct_cells += len(new)
        self._covered_reachable_cells += int(self.reachable.reshape(-1)[new].sum())

    def progress(self):
        """Return the covered fraction (0..1) of the water reachable from the path's start."""
        if self._reachable_cells == 0:
            return 0.0
        return self._covered_reachable_cells / self._reachable_cells

    def repetition_rate(self):
        """Return (visits beyond the first) / (distinct cells visited), as the core defines it."""
        return repetition_rate(self.visits, self._distinct_cells)

    def visited_cells(self):
        """Return int array (M, 2) of the (x, y) cells visited so far."""
        ys, xs = np.nonzero(self.visit_counts)
        return np.column_stack([xs, ys])


class BoatSimulation(VisitCounts):
    """
    The boat's state on one map: visit counts, distance and time sailed, and the current path.

    Visit counts persist across paths (they are what the boat really did); a new path starts
    from its first pose, or from where the boat is when ``start_path`` may join it.
    ``sweepable`` (bool [y, x], or None for all the water) is the water progress counts: the
    cells of the real lake when the map shows water that is land in it.
    """

    def __init__(self, lake_map, sweepable=None):
        super().__init__(lake_map.occupancy.shape, sweepable)
        self.lake_map = lake_map
        self.distance_m = 0.0
        self.time_s = 0.0
        self._points = np.zeros((0, 2))
        # The path as it was given, without the leg that joined it to the boat.
        self._given = self._points
        self._first_cell = None
        self._headings = np.zeros(0)
        self._cumulative = np.zeros(1)
        # (how far along the path, x, y) of every cell the path enters, in order.
        self._entries = (np.zeros(0), np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64))
        self._next_entry = 0
        self._along = 0.0
        self._current_cell = None
        self.finished = True
        #: How far the boat was put to start its newest path, metres: a boat on a path already
        #: that could not join this one (0 when it joined it, or for its first path).
        self.jump_m = 0.0
        #: How far along its newest path it joined it, metres (0: at its first point).
        self.joined_along_m = 0.0
        #: Whether it joined its newest path behind the boat, on the way it came
        #: (``_join_behind``); the sliding boat joins a path further along it only there.
        self.joined_behind = False
        #: The length of the leg it joined its newest path by, metres, or None: it started on
        #: the first point.  ``leg_retraced``: the leg runs back along the way it came;
        #: ``leg_round_land``: it is a way round the land (``_way_round``).
        self.leg_m, self.leg_retraced, self.leg_round_land = None, False, False
        self.jump_reason = ''

    def start_path(self, points, join_within_m=0.0, land_map=None):
        """
        Begin sailing ``points`` (N x 2, map-frame metres).

        The boat sails on from its first point; or, when it is on a path already, no further
        than ``join_within_m`` from that point and on a straight leg over the water, from where
        it is along that leg (a planner starts a new path at a cell near the boat, not at it).
        The leg must also keep off the land of ``land_map`` (a LakeMap, the real lake's), to a
        tenth of its cell, and count no cell whose centre is its land (``counted_land_along``).

        A path that starts further away, but within ``join_within_m`` of the way the boat came
        on its current path, began where the boat was: a rest planned while it sailed on.  The
        boat joins it where it passes nearest (``_join_behind``), and ``joined_along_m`` says
        how far along it that is (0 otherwise); where the path leaves the boat's way behind it
        (a rest planned anew from where the boat was), the boat sails back to its first point
        (straight, or else back along its way), on the same conditions as a leg to a path near
        it.  ``joined_behind`` says it joined either way.  Where no such leg is clear, the boat
        sails round the land to the first point (``_way_round``; ``leg_round_land``).
        Otherwise it is put on the first point, and ``jump_m`` says how far that was.

        :raises ValueError: when the path is empty, not finite, or leaves the map or its water.
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        here = self.pose()
        gap = 0.0
        if here is not None and len(points) and np.isfinite(points[0]).all():
            gap = math.hypot(points[0, 0] - here[0], points[0, 1] - here[1])
            legs = [(np.array([here[:2], points[0]]), 1, 0.0)] if gap <= join_within_m else \
                self._join_behind(points, join_within_m)
            for leg, after, along_m in legs if gap > 0.0 else ():
                if (land_map is None or len(leg) == 1 or math.isinf(
                        counted_land_along(leg, self.lake_map, land_map))) and \
                        self._joined_by(leg, points, after, along_m, gap > join_within_m):
                    return
            if gap > 0.0 and (legs or gap <= join_within_m):
                # Last, round the land: a rest near the boat, or near the way it came.
                way = self._way_round(points[0], land_map,
                                      WAY_ROUND_LIMIT * (gap + join_within_m))
                if way is not None and self._joined_by(way, points, 1, 0.0,
                                                       gap > join_within_m, round_land=True):
                    return
        reason = '' if gap == 0.0 else jump_reason(
            points[0], here[:2], self._way_came(), join_within_m,
            'a straight leg, or a way round the land' if gap <= join_within_m else
            'a straight leg, back along the way it came, or a way round the land')
        self._start(points)
        self._given = points
        self.jump_m, self.joined_along_m, self.joined_behind = gap, 0.0, False
        self.leg_m, self.leg_retraced, self.leg_round_land = None, False, False
        #: Why it was put on the first point ('' when it was not): ``jump_reason``.
        self.jump_reason = reason

    def _joined_by(self, leg, points, after, along_m, behind, round_land=False):
        """
        Start sailing ``leg`` (K x 2 metres, from the boat) and then ``points`` from ``after``.

        Returns whether it could: False when the two cross a cell that is not water.
        ``along_m`` is how far along ``points`` that joins it, ``behind`` whether it was
        joined as a rest that began on the way the boat came, and ``round_land`` whether the
        leg is a way round the land.
        """
        try:
            self._start(np.vstack([leg, points[after:]]))
        except ValueError:
            return False  # The leg crosses land: the next, or the path's first point.
        self._given = points
        self.jump_m, self.joined_along_m, self.joined_behind = 0.0, along_m, behind
        self.leg_m = float(np.hypot(*np.diff(leg, axis=0).T).sum())
        self.leg_retraced = len(leg) > 2 and not round_land
        self.leg_round_land = round_land
        return True

    def _way_came(self):
        """Return the way the boat came on its current path: N x 2 metres, ending at the boat."""
        index = int(np.searchsorted(self._cumulative, self._along, side='right'))
        return np.vstack([self._points[:index], self.pose()[:2]])

    def _join_behind(self, points, join_within_m):
        """
        Return the ways to join ``points`` behind the boat: [(leg, index of the next, along)].

        When ``points`` starts within ``join_within_m`` of the way the boat came on its current
        path, d metres back, it may retrace that way: a rest planned from where the boat was.
        The boat joins it at the point of that retracing start (within ``RETRACE_CELLS`` of
        its way, and of the path's first d + ``join_within_m`` metres) nearest the boat, when
        that point is within ``join_within_m``; it leaves out the path before, which it sailed.
        Otherwise (a rest planned anew from where the boat was leaves its way at once) the boat
        sails back to the path's first point (metres along: 0): by a straight leg, or else back
        along the way it came and from there to the point.  The list is empty when the path
        does not start near the boat's way.
        """
        sailed = self._way_came()
        retraced = retraced_behind(points, sailed, join_within_m, self.lake_map.resolution)
        if retraced is None:
            return []
        last, foot_behind, samples, pieces, along = retraced
        here = sailed[-1]
        gaps = np.hypot(*(samples - here).T)
        best = int(np.argmin(gaps)) if len(samples) else None
        if best is None or gaps[best] > join_within_m:
            # It began on the way the boat came, and leaves it behind the boat.
            back = np.vstack([sailed[:last:-1], foot_behind, points[0]])
            kept = np.concatenate([[True], np.hypot(*np.diff(back, axis=0).T) > 1e-9])
            return [(np.array([here, points[0]]), 1, 0.0), (back[kept], 1, 0.0)]
        foot, after = samples[best], int(pieces[best]) + 1
        if math.hypot(*(foot - points[after])) <= 1e-9:
            foot, after = points[after], after + 1
        leg = np.array([here] if gaps[best] <= 1e-9 else [here, foot])
        return [(leg, after, float(along[best]))]

    def _way_round(self, there, land_map, limit_m):
        """
        Return a way (K x 2 metres) from the boat round land to ``there``, or None.

        ``way_round`` through the cells of ``land_map`` (the real lake's; or, without one,
        this boat's map) that are water, by legs that keep off the land of both and count no
        cell of it (``counted_land_along``): the boat sails to the first point of a rest that
        no straight leg reaches, rather than be put there.
        """
        land = self.lake_map if land_map is None else land_map
        maps = (land,) if land is self.lake_map else (land, self.lake_map)

        def passable(low, high):
            return land.water[low[1]:high[1], low[0]:high[0]]

        def clear(*points):
            return all(math.isinf(counted_land_along(points, self.lake_map, each))
                       for each in maps)

        way = way_round(self.pose()[:2], there, land, passable, clear, limit_m)
        # Its steps from centre to centre were not asked: on the real lake's grid they keep
        # to two water cells, but the cells this boat counts may be another grid's.
        return way if way is not None and clear(*way) else None

    def _start(self, points):
        if len(points) == 0:
            raise ValueError('the path has no poses')
        if not np.isfinite(points).all():
            raise ValueError('the path has poses that are not finite numbers')
        cells = points_to_cells(points, self.lake_map)
        height, width = self.visit_counts.shape
        outside = (cells[:, 0] < 0) | (cells[:, 0] >= width) | (cells[:, 1] < 0) | \
            (cells[:, 1] >= height)
        if outside.any():
            index = int(np.flatnonzero(outside)[0])
            raise ValueError(f'pose {index} at ({points[index, 0]:.2f}, {points[index, 1]:.2f}) m '
                             f'is outside the map')
        water = self.lake_map.water
        cumulative, (entry_along, entry_x, entry_y) = counted_entries(points, cells)
        if not water[cells[0, 1], cells[0, 0]]:
            raise ValueError(f'the path starts on cell ({cells[0, 0]}, {cells[0, 1]}), '
                             f'which is not water')
        on_land = np.flatnonzero(~water[entry_y, entry_x])
        if len(on_land):
            raise ValueError(f'the path crosses cell ({entry_x[on_land[0]]}, '
                             f'{entry_y[on_land[0]]}), which is not water')
        self._points = points
        self._headings = travel_headings(points)
        self._cumulative = cumulative
        self._entries = (entry_along, entry_x, entry_y)
        self._next_entry = 0
        self._along = 0.0
        self.finished = False
        self._first_cell = (int(cells[0, 0]), int(cells[0, 1]))
        self._count_reachable_from(self.lake_map.water, self._first_cell)
        if self._first_cell != self._current_cell:
            self._enter(*self._first_cell)

    @property
    def along_m(self):
        """Return how far along the current path the boat is, metres."""
        return self._along

    @property
    def path_points(self):
        """Return float (N, 2): the current path, map metres."""
        return self._points

    def is_current_path(self, points):
        """Tell whether ``points`` (N x 2 metres) is the path being sailed now."""
        points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        return len(self._points) > 0 and np.array_equal(points, self._given)

    def _enter(self, x, y):
        super()._enter(x, y)
        self._current_cell = (x, y)

    def _enter_all(self, xs, ys):
        super()._enter_all(xs, ys)
        if len(xs):
            self._current_cell = (int(xs[-1]), int(ys[-1]))

    def advance(self, seconds, speed_mps):
        """Sail for ``seconds`` of boat time at ``speed_mps``; return True when the path ends."""
        if self.finished:
            return True
        total = self._cumulative[-1]
        step = min(seconds * speed_mps, total - self._along)
        self._along += step
        self.distance_m += step
        self.time_s += step / speed_mps if speed_mps > 0 else 0.0
        along, xs, ys = self._entries
        reached = int(np.searchsorted(along, self._along + 1e-9, side='right'))
        if reached > self._next_entry:
            self._enter_all(xs[self._next_entry:reached], ys[self._next_entry:reached])
            self._next_entry = reached
        if self._along >= total - 1e-9:
            self.finished = True
        return self.finished

    def pose(self):
        """Return (x, y, yaw): where the boat is on its path, metres and radians."""
        if len(self._points) == 0:
            return None
        index = int(np.searchsorted(self._cumulative, self._along, side='right')) - 1
        index = min(max(index, 0), len(self._points) - 1)
        if index >= len(self._points) - 1:
            x, y = self._points[-1]
            return float(x), float(y), float(self._headings[-1])
        segment = self._cumulative[index + 1] - self._cumulative[index]
        fraction = (self._along - self._cumulative[index]) / segment if segment > 0 else 0.0
        x, y = self._points[index] + fraction * (self._points[index + 1] - self._points[index])
        return float(x), float(y), float(self._headings[index])

    def summary(self):
        """Return one line: coverage, repetition rate, distance and time sailed."""
        return (f'coverage {self.progress():.1%} of {self._reachable_cells} reachable water '
                f'cells of {self.lake_map.resolution:g} m, repetition rate '
                f'{self.repetition_rate():.1%}, sailed {self.distance_m:.1f} m in '
                f'{self.time_s:.1f} s of boat time')

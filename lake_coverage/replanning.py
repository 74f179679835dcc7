"""
Sailing a lake the map does not fully show: sense, replan what is left, sail on.

``plan_remainder`` plans a route from where the boat is over the cells it has not yet swept:
the nearest unswept body of water (by a shortest transit over the navigable water), covered by
the chosen planner as a lake of its own, then the next nearest from where that ends, until
none is left.

``repair_route`` mends a route round cells that are no longer navigable: it keeps every cell
that still is and can still be reached, in order, and joins them by shortest transits where
they no longer touch.

``sail_with_replanning`` is the loop of ``lake-coverage sail``, with no ROS: plan on the map, sail
the route cell by cell on the coverage grid, look with the boat's ``LakeSensing`` at every cell,
and when what was seen makes the rest of the route unsafe or frees water, merge it into the known
map and replan the remainder: an obstacle on the route is sailed round (``remainder_route``: the
route's unswept cells mended by ``repair_route``, leaving out what it seals off, or planned anew
when that is shorter), and new water, or an obstacle that takes the boat's own cell, gets the
remainder planned again (``plan_remainder``). When the route ends, any unswept water the boat knows
it can reach is planned too. The boat never steps into a coverage cell that is not navigable in the
truth: when it would (an obstacle its sensor could not see), it stops, feels it with a contact
sensor of the boat's clearance, and sails round it the same way. Visits are counted on the coverage
grid of the first plan; grids of later plans are laid the same way (same lane angle and origin).
"""

from dataclasses import dataclass, field
import math
import time
from typing import NamedTuple

from lake_coverage.boat_model import estimated_time_s
from lake_coverage.coverage_grid import build_coverage_grid
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import (cell_centre, cell_centres, feet_on_segments, map_to_grid,
                                    points_to_cells, travel_headings)
from lake_coverage.lanes import aligned_map, aligned_start
from lake_coverage.planners import get_planner
from lake_coverage.preparation import prepare_problem, reachable_from
from lake_coverage.route import route_length_cells
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import LandClearance, sail_route, smooth_route
from lake_coverage.search import shortest_path, step_is_allowed, steps_for, WaterGraph
from lake_coverage.sensing import known_map, LakeSensing, Sensor
import numpy as np

#: A sail that needs more replans than this is stopped: something keeps blocking it.
MAX_REPLANS = 10000

#: A mended route longer than this share above the unswept cells it must still visit (the
#: least length, in cells, of any route that visits them) is compared with a fresh plan.
FRESH_PLAN_SLACK = 0.10

#: Why a sail replans when an obstacle is in its way: seen on the route ahead, or felt at a stop.
ON_THE_ROUTE = 'obstacle on the route'
STOPPED = 'stopped before an unseen obstacle'


def plan_remainder(navigable, targets, start, planner_name, connectivity, should_stop=None,
                   lanes_along_x=False, lane_worth=None):
    """
    Return int (N, 2) cells from ``start``, over ``navigable``, visiting every target it can.

    ``targets`` (bool [y, x]) not reachable from ``start`` are left out; the route's first
    cell is ``start``.  ``lanes_along_x`` and ``lane_worth`` are the first plan's
    (``sailed_plan.SailedPlan``).
    """
    planner = get_planner(planner_name)
    navigable = np.asarray(navigable, dtype=bool)
    remaining = np.asarray(targets, dtype=bool) & reachable_from(navigable, start)
    remaining[start[1], start[0]] = False
    pieces = [np.array([start], dtype=np.int64)]
    current = tuple(start)
    graph = None
    while remaining.any():
        if graph is None:
            graph = WaterGraph(navigable, connectivity)
        transit = graph.nearest_path(current, remaining)
        if transit is None:
            break
        transit = np.array(transit[1:], dtype=np.int64)
        remaining[transit[:, 1], transit[:, 0]] = False
        pieces.append(transit)
        current = (int(transit[-1, 0]), int(transit[-1, 1]))
        body = remaining.copy()
        body[current[1], current[0]] = True
        body = reachable_from(body, current)
        cells = np.asarray(planner.plan(prepare_problem(body, current, connectivity,
                                                        should_stop, lanes_along_x,
                                                        lane_worth)),
                           dtype=np.int64)
        remaining[cells[:, 1], cells[:, 0]] = False
        pieces.append(cells[1:])
        current = (int(cells[-1, 0]), int(cells[-1, 1]))
    return np.concatenate(pieces)


def repair_route(cells, navigable, connectivity):
    """
    Return ``cells`` (int (N, 2)) mended for a grid where some of them are no longer navigable.

    Cells that are not navigable now are dropped, and so are those sealed off (that the first
    cell can no longer reach); wherever two kept cells that follow each other are no longer one
    allowed step apart, the shortest transit between them is put in.  Every other cell keeps
    its place in the order, so the route still sweeps all it can reach.  Returns None when the
    first cell is not navigable: then the remainder must be planned again.
    """
    cells = np.asarray(cells, dtype=np.int64)
    kept = cells[navigable[cells[:, 1], cells[:, 0]]]
    if not len(kept) or tuple(kept[0]) != tuple(cells[0]):
        return None
    kept = _without_repeats(kept)
    good = _allowed_steps(kept, navigable, connectivity)
    if good.all():
        return kept
    # What is sealed off cannot be sailed: the route goes without it, and every transit left
    # joins two cells of one body of water.
    reachable = reachable_from(navigable, tuple(kept[0]))
    if not reachable[kept[:, 1], kept[:, 0]].all():
        kept = _without_repeats(kept[reachable[kept[:, 1], kept[:, 0]]])
        good = _allowed_steps(kept, navigable, connectivity)
    pieces, begin = [], 0
    for gap in np.flatnonzero(~good).tolist():
        pieces.append(kept[begin:gap + 1])
        here, there = tuple(kept[gap].tolist()), tuple(kept[gap + 1].tolist())
        transit = _through_one_cell(navigable, here, there, connectivity) or \
            shortest_path(navigable, here, there, connectivity)
        pieces.append(np.array(transit[1:-1], dtype=np.int64).reshape(-1, 2))
        begin = gap + 1
    pieces.append(kept[begin:])
    return np.concatenate(pieces)


def _through_one_cell(navigable, here, there, connectivity):
    """
    Return a shortest transit of two steps from ``here`` to ``there``, or None.

    Most gaps a mended route has to join are two cells apart, and one cell between them is
    found without a search.  The transit is a list of cells, both ends in; None when the
    cells are not two apart or no two allowed steps join them.  Two steps are a shortest
    transit: any longer one is at least 3 cells, and a two-step transit is at most 2 sqrt(2);
    with a straight middle step tried first, a straight gap takes 2 where it can.
    """
    (x, y), (goal_x, goal_y) = here, there
    if max(abs(goal_x - x), abs(goal_y - y)) != 2:
        return None
    for dx, dy in steps_for(connectivity):
        middle_x, middle_y = x + dx, y + dy
        step_x, step_y = goal_x - middle_x, goal_y - middle_y
        if max(abs(step_x), abs(step_y)) != 1 or (connectivity == 4 and step_x and step_y):
            continue
        if step_is_allowed(navigable, x, y, dx, dy) and \
                step_is_allowed(navigable, middle_x, middle_y, step_x, step_y):
            return [here, (middle_x, middle_y), there]
    return None


def _without_repeats(cells):
    """Return ``cells`` with each run of one cell once: a cell dropped between two visits."""
    return cells[np.concatenate([[True], (np.diff(cells, axis=0) != 0).any(axis=1)])]


def _allowed_steps(cells, navigable, connectivity):
    """Return bool (N - 1,): whether each step of navigable ``cells`` is one allowed move."""
    steps = np.diff(cells, axis=0)
    adjacent = (np.abs(steps).max(axis=1) == 1) if len(steps) else np.zeros(0, dtype=bool)
    if connectivity == 4:
        adjacent &= np.abs(steps).sum(axis=1) == 1
    diagonal = adjacent & (steps[:, 0] != 0) & (steps[:, 1] != 0)
    # A diagonal step needs one of the two cells beside it to be water (no corner slips).
    x, y = cells[:-1, 0], cells[:-1, 1]
    beside = navigable[y, x + steps[:, 0]] | navigable[y + steps[:, 1], x]
    return adjacent & (~diagonal | beside)


def remainder_route(rest, navigable, counts, planner_name, connectivity,
                    slack=FRESH_PLAN_SLACK, reachable=None, lanes_along_x=False,
                    lane_worth=None):
    """
    Return (cells, how): a route on from ``rest[0]`` when land was found on the rest of a route.

    ``rest`` (int (N, 2)) is the route still ahead, from the boat's cell.  Its unswept cells
    (``counts`` == 0), in their order, are mended round what is no longer navigable
    (``repair_route``): ``how`` is ``'detour'``.  When that route is more than ``slack`` longer
    than the unswept water it must still visit, or the boat's own cell is no longer navigable,
    the unswept water is also planned anew (``plan_remainder``) and the shorter route is
    taken: ``how`` is then ``'planned anew'`` if that one won.

    :param reachable: bool [y, x], the navigable water reachable from ``rest[0]``, when the
        caller has it already; None to work it out.
    """
    rest = np.asarray(rest, dtype=np.int64).reshape(-1, 2)
    ahead = rest[1:]
    mended = repair_route(np.concatenate([rest[:1], ahead[counts[ahead[:, 1], ahead[:, 0]] == 0]]),
                          navigable, connectivity)
    start = (int(rest[0, 0]), int(rest[0, 1]))
    targets = navigable & (counts == 0)
    if mended is not None:
        if reachable is None:
            reachable = reachable_from(navigable, start)
        needed = int((targets & reachable).sum())
        if route_length_cells(mended) <= (1.0 + slack) * needed:
            return mended, 'detour'
    fresh = plan_remainder(navigable, targets, start, planner_name, connectivity,
                           lanes_along_x=lanes_along_x, lane_worth=lane_worth)
    if mended is not None and route_length_cells(mended) <= route_length_cells(fresh):
        return mended, 'detour'
    return fresh, 'planned anew'


@dataclass
class Replan:
    """
    One replan of a sail.

    :ivar time_s: boat time when it was asked for (distance sailed / speed), seconds.
    :ivar latency_s: wall time from the observation to the new route: known map, grid, plan.
    :ivar reason: what asked for it.
    :ivar cells: cells of the new route.
    """

    time_s: float
    latency_s: float
    reason: str
    cells: int

    def as_dict(self):
        """Return the replan as plain JSON types."""
        return {'time_s': round(self.time_s, 3), 'latency_s': round(self.latency_s, 4),
                'reason': self.reason, 'cells': self.cells}


@dataclass
class SailResult:
    """
    What a sail did.

    :ivar track: float (N, 3): the boat's (x, y, yaw), map metres and radians, in order.
    :ivar visit_counts: int [y, x] on ``grid`` (the first plan's coverage grid).
    :ivar truth_reachable: bool [y, x] on ``grid``: coverage cells navigable in the truth and
        reachable there from the start.
    :ivar unreachable: bool [y, x] on ``grid``: cells navigable as the boat knew the lake at
        the end, unvisited, that it could not reach from where it ended (sealed off).
    :ivar stops: times the boat stopped before an obstacle its sensor had not seen.
    :ivar truth_entries: cells of the track not navigable in the truth's coverage grid (land,
        or within the clearance of land), counted from the track.
    :ivar sensing: what the boat saw (``sensing.observations``: the grid of every look).
    """

    track: np.ndarray
    replans: list
    visit_counts: np.ndarray
    grid: object
    truth_reachable: np.ndarray
    unreachable: np.ndarray
    sensing: LakeSensing
    truth_map: object
    length_m: float
    estimated_time_s: float
    stops: int
    truth_entries: int
    first_route_cells: int = 0
    planning: dict = field(default_factory=dict)

    @property
    def coverage(self):
        """Return the share of the truth's reachable coverage cells visited."""
        reachable = int(self.truth_reachable.sum())
        visited = int((self.truth_reachable & (self.visit_counts > 0)).sum())
        return visited / reachable if reachable else 1.0

    @property
    def repetition_rate(self):
        """Return visits beyond the first / distinct cells visited, on the coverage grid."""
        distinct = int((self.visit_counts > 0).sum())
        return float((self.visit_counts.sum() - distinct) / distinct) if distinct else 0.0

    def report(self):
        """Return the figures of the sail as plain JSON types."""
        tool = self.grid.boat.tool_width_m
        latencies = [replan.latency_s for replan in self.replans]
        obstacles_found, water_found = self.sensing.found()
        return {
            'coverage': round(self.coverage, 6),
            'repetition_rate': round(self.repetition_rate, 6),
            'length_m': round(self.length_m, 3),
            'estimated_time_s': round(self.estimated_time_s, 3),
            'replans': len(self.replans),
            'median_replan_latency_s': round(float(np.median(latencies)), 4)
            if latencies else None,
            'stops_at_unseen_obstacles': self.stops,
            'truth_land_entries': self.truth_entries,
            'obstacle_cells_found': int(obstacles_found.sum()),
            'water_cells_found': int(water_found.sum()),
            'unreachable_cells': int(self.unreachable.sum()),
            'unreachable_m2': round(float(self.unreachable.sum()) * tool * tool, 3),
        }


class _Sail:
    """
    The state of one sail; see ``sail_with_replanning``.

    :ivar grid: the first plan's coverage grid, where the boat is and visits are counted.
    :ivar yaw: the boat's heading, radians in the map frame.
    """

    def __init__(self, sensing, boat, angle, shift, grid):
        self.sensing, self.boat = sensing, boat
        self.angle, self.shift = angle, shift
        self.grid = grid
        self.yaw = 0.0
        self.replans = []
        self.stops = 0
        self.length_m = 0.0

    def aligned(self, lake_map):
        return aligned_map(lake_map, self.angle, self.shift)

    def known_grid(self):
        return build_coverage_grid(self.aligned(self.sensing.known_map()), self.boat)

    def sense(self, cell, sensor=None):
        """Look from a coverage cell (with ``sensor``, else the boat's own); tell if it changed."""
        x, y = cell_centre(cell[0], cell[1], self.grid.lake_map)
        return self.sensing.sense(x, y, self.yaw, sensor)


def sail_with_replanning(lake_map, truth, sensor_range_m, planner_name='cell_boustrophedon',
                         start=None, connectivity=None, boat=None, model=None,
                         lane_angle_deg=None, sensor_fov_deg=360.0, speed_mps=None):
    """
    Sail ``lake_map`` whose real lake is ``truth``, sensing and replanning; return SailResult.

    :param start: (x, y) map cell, or None for the planner's default start on the map.
    :param lane_angle_deg: degrees, or None for auto on the map, as ``plan`` chooses it
        (``sailed_plan.plan_and_sail``; then kept for every replan).
    :raises PlanningInputError: for a truth on another grid, a start on the truth's land, a
        sensor range that is not positive, and whatever ``plan_coverage`` refuses.
    """
    sensing = LakeSensing(lake_map, truth, sensor_range_m, sensor_fov_deg)
    planner = get_planner(planner_name)
    connectivity = planner.default_connectivity if connectivity is None else connectivity
    start = tuple(start) if start else None
    began = time.perf_counter()
    # The angle and the first route are those the planner node and plan keep.
    first = plan_and_sail(lake_map, lane_angle_deg, planner_name,
                          lambda grid_map: aligned_start(lake_map, grid_map, start),
                          connectivity, boat, model, measure=False)
    first_plan_s = time.perf_counter() - began
    angle, shift, route = first.angle_deg, first.shift_cells, first.route
    grid = route.grid
    sail = _Sail(sensing, boat, angle, shift, grid)
    truth_grid = build_coverage_grid(sail.aligned(truth), boat)
    start_cell = tuple(int(v) for v in route.cells[0])
    if not truth_grid.navigable[start_cell[1], start_cell[0]]:
        raise PlanningInputError(
            f'the start, coverage cell {start_cell}, is on land or within the clearance of land '
            'in the truth map: the boat cannot set off there')
    truth_reachable = reachable_from(truth_grid.navigable, start_cell)
    contact = Sensor(truth, grid.boat.clearance_m + grid.boat.tool_width_m, 360.0)
    speed = speed_mps or (model.speed_mps if model is not None else 1.5)
    counts = np.zeros(grid.navigable.shape, dtype=np.int64)
    counts[start_cell[1], start_cell[0]] = 1
    path = route.cells.astype(np.int64)
    navigable = grid.navigable
    index = 0
    track_cells = [start_cell]
    sail.yaw = float(travel_headings(cell_centres(path[:2], grid.lake_map))[0]) \
        if len(path) > 1 else 0.0

    def replan(reason, changed_at, known=None):
        nonlocal path, index, navigable
        known = known or sail.known_grid()
        navigable = known.navigable
        current = tuple(int(v) for v in path[index])
        if reason in (ON_THE_ROUTE, STOPPED):
            # The rest of the route round what was found, or a fresh plan when that is shorter.
            path, how = remainder_route(path[index:], navigable, counts, planner_name,
                                        connectivity, lanes_along_x=first.along_lanes,
                                        lane_worth=first.lane_worth)
            reason = f'{reason}: {how}'
        else:
            targets = navigable & (counts == 0)
            path = plan_remainder(navigable, targets, current, planner_name, connectivity,
                                  lanes_along_x=first.along_lanes, lane_worth=first.lane_worth)
        index = 0
        sail.replans.append(Replan(sail.length_m / speed, time.perf_counter() - changed_at,
                                   reason, len(path)))
        if len(sail.replans) > MAX_REPLANS:
            raise PlanningInputError(f'the sail needed more than {MAX_REPLANS} replans; '
                                     'stopped')

    sail.sense(start_cell)
    while True:
        current = tuple(int(v) for v in path[index])
        if index + 1 >= len(path):
            # The route is done: sail on while unswept water is known and reachable.
            changed_at = time.perf_counter()
            known = sail.known_grid()
            left = known.navigable & (counts == 0) & reachable_from(known.navigable, current)
            if not left.any():
                break
            replan('unswept water left', changed_at)
            if len(path) < 2:
                break
            continue
        nxt = tuple(int(v) for v in path[index + 1])
        dx, dy = nxt[0] - current[0], nxt[1] - current[1]
        if not (truth_grid.navigable[nxt[1], nxt[0]] and
                step_is_allowed(truth_grid.navigable, current[0], current[1], dx, dy)):
            # An obstacle the sensor did not see: stop short, feel it, replan.
            sail.stops += 1
            changed_at = time.perf_counter()
            sail.sense(current, contact)
            replan(STOPPED, changed_at)
            continue
        (x0, y0), (x1, y1) = (cell_centre(*current, grid.lake_map),
                              cell_centre(*nxt, grid.lake_map))
        sail.length_m += math.hypot(x1 - x0, y1 - y0)
        sail.yaw = math.atan2(y1 - y0, x1 - x0)
        index += 1
        counts[nxt[1], nxt[0]] += 1
        track_cells.append(nxt)
        changed_at = time.perf_counter()
        if sail.sense(nxt):
            known = sail.known_grid()
            rest = path[index:]
            blocked = not known.navigable[rest[:, 1], rest[:, 0]].all()
            freed = (known.navigable & ~navigable & (counts == 0)).any()
            if freed:
                replan('new water found', changed_at, known)
            elif blocked:
                replan(ON_THE_ROUTE, changed_at, known)
            else:
                navigable = known.navigable
    final = sail.known_grid()
    end = track_cells[-1]
    # Water the boat knows it can sweep but cannot reach from where it ended: sealed off.
    unreachable = final.navigable & ~reachable_from(final.navigable, end) & (counts == 0)
    track_array = np.array(track_cells)
    entries = int((~truth_grid.navigable[track_array[:, 1], track_array[:, 0]]).sum())
    track_points = cell_centres(track_array, grid.lake_map)
    headings = travel_headings(track_points) if len(track_points) > 1 else np.zeros(1)
    track = np.column_stack([track_points, headings])
    resolved_model = model.resolved(grid.boat.tool_width_m) if model is not None else None
    return SailResult(
        track=track, replans=sail.replans, visit_counts=counts, grid=grid,
        truth_reachable=truth_reachable, unreachable=unreachable,
        sensing=sensing, truth_map=truth, length_m=sail.length_m,
        estimated_time_s=estimated_time_s(track, resolved_model) if resolved_model else
        sail.length_m / speed,
        stops=sail.stops, truth_entries=entries, first_route_cells=len(route.cells),
        planning={'first_plan_s': round(first_plan_s, 4), 'lane_angle_deg': angle})


@dataclass
class Remainder:
    """
    A route for the water not yet swept, from where the boat is (``remainder_for_observation``).

    :ivar cells: int (N, 2) coverage cells from the boat's cell; None when the observation
        changes nothing the boat still has to sail and no plan was made.
    :ivar reason: why the remainder was planned, or why not.
    :ivar unreachable: bool [y, x] over the coverage grid: water known to be sweepable that
        the boat cannot reach from where it is.
    :ivar grid: the coverage grid of the lake as it is now known, which ``cells`` lie on.
    :ivar known_lanes_map: the lake as now known, on the lanes' grid: what a path keeps clear of.
    :ivar visited: bool [y, x] over ``grid``: the cells the boat had visited (its visit counts).
    """

    cells: object
    reason: str
    unreachable: np.ndarray
    start: tuple
    grid: object = None
    known_lanes_map: object = None
    visited: object = None

    def sailed(self, model, shore_pass=False):
        """
        Return the ``sailing.SailedPath`` of the remainder's cells for a boat of ``model``.

        The same sailing stage as a whole route's: turns within the radius, and the clearance
        from the land as now known along the whole path.  With ``shore_pass`` it sails right
        round every shore the boat has not met yet (``visited``; ``sailing.sail_route``).
        """
        return sail_route(self._cell_route(), self.known_lanes_map, model, shore_pass,
                          self.visited)

    def smoothed(self, model, shore_pass=False):
        """Return ``sailed``'s path made but not measured (``sailing.smooth_route``)."""
        return smooth_route(self._cell_route(), self.known_lanes_map, model, shore_pass,
                            self.visited)

    def _cell_route(self):
        # The time floor of the remainder is that of the cells it sweeps.
        tool_width = self.grid.boat.tool_width_m
        sweep = _Sweep(len(np.unique(self.cells, axis=0)) * tool_width ** 2)
        return _CellRoute(self.cells, self.grid, self.start, sweep)


class _Sweep(NamedTuple):
    """What ``sailing.sail_route`` reads of a route's sweep: the area it is to sweep, m2."""

    sweepable_m2: float


class _CellRoute(NamedTuple):
    """What ``sailing.sail_route`` reads of a route: its cells, grid, start and sweep."""

    cells: np.ndarray
    grid: object
    start: tuple
    sweep: _Sweep


#: How far from the boat's own cell a replan may start, in coverage cells: a boat stopped on
#: a cell's edge, or in a cell that the clearance of what it just found takes away.
START_SEARCH_CELLS = 2


def _boat_cell(navigable, grid_map, boat_xy):
    """
    Return the navigable coverage cell nearest the boat, within ``START_SEARCH_CELLS``.

    :raises PlanningInputError: when no cell that near is navigable.
    """
    point = np.array([boat_xy], dtype=np.float64)
    (x, y), = points_to_cells(point, grid_map)
    height, width = navigable.shape
    offsets = np.arange(-START_SEARCH_CELLS, START_SEARCH_CELLS + 1)
    dx, dy = (a.ravel() for a in np.meshgrid(offsets, offsets))
    xs, ys = x + dx, y + dy
    inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
    xs, ys = xs[inside], ys[inside]
    keep = navigable[ys, xs]
    xs, ys = xs[keep], ys[keep]
    if not len(xs):
        raise PlanningInputError(
            f'the boat, at ({boat_xy[0]:.1f}, {boat_xy[1]:.1f}) m in coverage cell ({x}, {y}), '
            f'has no navigable cell within {START_SEARCH_CELLS} cells as the lake is now known')
    centres = cell_centres(np.column_stack([xs, ys]), grid_map)
    nearest = int(np.argmin(np.hypot(*(centres - point).T)))
    return int(xs[nearest]), int(ys[nearest])


def path_ahead(points, boat_xy, tool_width_m):
    """
    Return the part of the polyline ``points`` (N, 2) from where the boat is on.

    The boat is on the piece nearest it, or on an earlier piece that is within half a tool
    width of as near: between two lanes a tool width apart it is taken to be on the earlier,
    so that more of the path is checked rather than less.  The part begins at the boat's foot
    on that piece.  All in one frame, metres.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(points) < 2:
        return points
    feet, distances = feet_on_segments(boat_xy, points[:-1], points[1:])
    on = int(np.flatnonzero(distances <= distances.min() + 0.5 * tool_width_m)[0])
    return np.vstack([feet[on:on + 1], points[on + 1:]])


def path_ahead_nears_land(points, boat_xy, lanes_map, boat):
    """
    Tell whether the path ahead of the boat comes closer to ``lanes_map``'s land than allowed.

    :param points: (N, 2) the path being sailed, map-frame metres.
    :param boat_xy: the boat's map-frame position, metres (``path_ahead``).
    :param lanes_map: the lake as known, on the lanes' grid the path was planned on.
    :param boat: the BoatGeometry (in metres) whose clearance the path keeps.
    """
    ahead = map_to_grid(path_ahead(points, boat_xy, boat.tool_width_m), lanes_map.origin)
    land = LandClearance(lanes_map.water, lanes_map.resolution, lanes_map.shore)
    return not land.clear(ahead, boat.clearance_m)


def remainder_for_observation(lake_map, observed, lane_angle_deg, lane_shift, boat, route_cells,
                              visit_counts, boat_xy, planner_name, connectivity, always=False,
                              lanes_along_x=False, path_points=None, lane_worth=None):
    """
    Plan the unswept water again when what the boat saw changes what is left to sail.

    Land on the route, or within the clearance of the path ahead of the boat
    (``path_ahead_nears_land``), is sailed round (``remainder_route`` of the route's unswept
    cells, from the boat's cell); new water, a restart (``always``) or visit counts not yet
    heard get the unswept water planned anew (``plan_remainder``).

    :param lake_map: the map the route was planned on; ``observed`` lies on its grid.
    :param lane_angle_deg, lane_shift: the lanes' grid of that plan (``lanes.align_lanes``).
    :param lanes_along_x: that plan's ``SailedPlan.along_lanes``: the remainder is swept the
        same way.
    :param lane_worth: that plan's ``SailedPlan.lane_worth``: the remainder's lanes are priced
        the same way.
    :param route_cells: int (N, 2): the coverage cells of the route being sailed.
    :param visit_counts: int [y, x] on the coverage grid, or None when none came yet.
    :param boat_xy: the boat's map-frame position, metres; the remainder starts at the
        navigable coverage cell nearest it (``START_SEARCH_CELLS``).
    :param always: plan even when the observation changes nothing left to sail.
    :param path_points: (N, 2) map-frame metres: the path being sailed, when it is a path that
        keeps the clearance along its whole length (``path_mode`` sailed); None for a path
        through cell centres, whose clearance holds at the centres only.
    :raises PlanningInputError: when no cell near the boat is navigable as the lake is known.
    """
    known_lanes_map = aligned_map(known_map(lake_map, observed), lane_angle_deg, lane_shift)
    grid = build_coverage_grid(known_lanes_map, boat)
    navigable = grid.navigable
    counts = visit_counts if visit_counts is not None and \
        visit_counts.shape == navigable.shape else np.zeros(navigable.shape, dtype=np.int64)
    start = _boat_cell(navigable, grid.lake_map, boat_xy)
    reachable = reachable_from(navigable, start)
    unreachable = navigable & (counts == 0) & ~reachable
    route_cells = np.asarray(route_cells, dtype=np.int64).reshape(-1, 2)
    unswept = counts[route_cells[:, 1], route_cells[:, 0]] == 0
    blocked = bool((unswept & ~navigable[route_cells[:, 1], route_cells[:, 0]]).any())
    on_route = np.zeros(navigable.shape, dtype=bool)
    on_route[route_cells[:, 1], route_cells[:, 0]] = True
    freed = bool((navigable & reachable & (counts == 0) & ~on_route).any())
    # Land seen beside the route, not on its cells, can still be too near the path's curves:
    # a boat sailing on would stop before it, and no later observation would show it anew.
    # Checked only when nothing else replans.
    near_path = not (blocked or freed or always) and path_points is not None and \
        path_ahead_nears_land(path_points, boat_xy, known_lanes_map, grid.boat)
    if not (blocked or near_path or freed or always):
        return Remainder(None, 'nothing left to sail is changed', unreachable, start, grid,
                         known_lanes_map, counts > 0)
    land = 'land on the route' if blocked else 'land near the path' if near_path else None
    if land and not freed and not always and counts is visit_counts:
        # As the sail loop does: the route's unswept cells in their order from the boat, round
        # what was found, or a fresh plan when that is shorter.
        cells, how = remainder_route(np.concatenate([[start], route_cells[unswept]]),
                                     navigable, counts, planner_name, connectivity,
                                     reachable=reachable, lanes_along_x=lanes_along_x,
                                     lane_worth=lane_worth)
        return Remainder(cells, f'{land}: {how}', unreachable, start, grid, known_lanes_map,
                         counts > 0)
    cells = plan_remainder(navigable, navigable & (counts == 0), start, planner_name,
                           connectivity, lanes_along_x=lanes_along_x, lane_worth=lane_worth)
    reason = land or ('new water' if freed else 'what is left')
    return Remainder(cells, reason, unreachable, start, grid, known_lanes_map, counts > 0)

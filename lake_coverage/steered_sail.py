"""
The sail loop with a sailed path and the kinematic boat: ``lake-coverage sail --steer``.

What the planner (``path_mode: sailed``) and the boat (``steer: true``, ``truth_map_yaml``) nodes
do together, with no ROS: plan on the map and sail the route's path (``sailing``), and let the
kinematic boat (``steering.SteeringBoat``) follow it on the truth, its hull kept off the truth's
land.  Every ``LOOK_EVERY_S`` of boat time the boat looks with its ``LakeSensing``; when it sees
something new, the rest is replanned as the planner node replans it
(``replanning.remainder_for_observation``, with the path's points, so land seen near the path
ahead replans too), sailed (``Remainder.smoothed``) and joined from where the boat is
(``SteeringBoat.start_path``).  A boat that stops before land asks for the rest again, from where
it stopped.

The loop differs from the nodes in its clock: planning takes no boat time (the boat waits for
each plan, where the node's boat sails on), and looks come at a fixed boat-time interval, where
the node's come at a wall-clock rate.  So a run is the same every time.  ``replan_lag_s`` lets
the boat sail on for a fixed boat time while each rest is planned, as the node's does (at 60
times real time a tenth of a second of planning is 6 s of sailing).

When the path is done the sail ends, as the boat node's does: the tool's footprint decides what
is swept, and a cell whose centre it passed beside is not sailed for again.
"""

from dataclasses import dataclass, field
import math
import time

from lake_coverage.boat_model import BoatModel, estimated_time_s
from lake_coverage.coverage_grid import build_coverage_grid
from lake_coverage.errors import LakeCoverageError, PlanningInputError
from lake_coverage.lanes import aligned_map, aligned_start
from lake_coverage.planners import get_planner
from lake_coverage.preparation import reachable_from
from lake_coverage.replanning import MAX_REPLANS, remainder_for_observation, Replan
from lake_coverage.replanning import START_SEARCH_CELLS
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sailing import smooth_route
from lake_coverage.sensing import LakeSensing
from lake_coverage.steering import checked_current, SteeringBoat, track_figures
import numpy as np

#: Boat seconds between two looks of the sensor (the boat node looks at every tick).
LOOK_EVERY_S = 0.5
#: The sail gives up after this many times the first path's estimated time, plus a minute.
TIME_LIMIT_ESTIMATES = 10.0


#: How a boat took a rest (``SteeringBoat.start_path``), as ``join_kind`` names it.
JOIN_KINDS = ('first_pose', 'on_the_way_it_came', 'round_land', 'further_along', 'put_on')


def join_kind(boat):
    """
    Return how a SteeringBoat just given a rest took it: one of ``JOIN_KINDS``.

    ``first_pose``: by a way to it; ``on_the_way_it_came``: at a point of the rest on the way
    the boat came, which leaves out only path it sailed, or back along that way to the first
    pose; ``round_land``: by a way round land to the first pose (straight legs, or for a boat
    that cannot pivot arcs of its radius and straights); ``further_along``:
    at a point further along, which leaves out path it did not sail; ``put_on``: it was put on
    the first pose (``jump_m``).
    """
    if boat.jump_m > 0.0:
        return 'put_on'
    if boat.leg_round_land:
        return 'round_land'
    if boat.joined_behind:
        return 'on_the_way_it_came'
    return 'further_along' if boat.joined_along_m > 0.0 else 'first_pose'


def no_joins():
    """Return the ``SteeredSailResult.joins`` of a sail with no rests."""
    return {**dict.fromkeys(JOIN_KINDS, 0), 'further_along_m': 0.0}


@dataclass
class SteeredSailResult:
    """
    What a steered sail did, measured on the boat's real track.

    :ivar track: float (N, 3): the boat's (x, y, yaw), map metres and radians, in order.
    :ivar replans: ``replanning.Replan`` of each path after the first.
    :ivar stops: why the boat stopped, each time it did (before land, a current too strong).
    :ivar jumps_m: how far the boat was put, each time a rest began too far from it to join, or
        with no clear way there (``SteeringBoat.start_path``): the track is not continuous there.
    :ivar ended: why the sail ended: the path done, a stop with no rest to sail, the time limit.
    :ivar time_s: boat time sailed, seconds.
    :ivar estimated_time_s: the first path's estimated time (``boat_model``), seconds.
    :ivar length_m: the track's length over the ground.
    :ivar max_cross_track_m, rms_cross_track_m: the boat's distance from the path it followed.
    :ivar lowest_clearance_m: the track's least distance to the truth's land (exact, to the land
        squares and the map's edge).
    :ivar half_hull_m: what that distance must be at least.
    :ivar sweepable_m2: the truth's sweepable water reachable from the start (its navigable
        coverage cells on the lanes' grid), and ``swept_m2`` what the tool swept of it.
    :ivar coverage, repetition_rate: of the truth's reachable coverage cells, visits counted
        from the tool's footprint.
    :ivar obstacle_cells_found, water_cells_found: map cells seen to differ from the map.
    :ivar pivots_it_cannot_make: the paths' pivots the boat turned on the spot at though its
        model cannot pivot.
    :ivar recovery_turns: its turns on the spot off the paths' pivots, where no step toward or
        along the path kept its hull off land.
    :ivar visit_counts: int [y, x] on ``grid`` (the first plan's coverage grid), from the
        tool's footprint; ``sensing`` what the boat saw, ``truth_map`` the real lake (for
        ``render.draw_sail``, as of a ``replanning.SailResult``).
    :ivar planning: the first plan's lane angle and route, as ``sail`` reports them.
    :ivar joins: how the boat took the rests (``join_kind``), ``JOIN_KINDS`` to their counts,
        and ``further_along_m``: the path it left out, not sailed, in all.
    """

    track: np.ndarray
    replans: list
    stops: list
    jumps_m: list
    ended: str
    time_s: float
    estimated_time_s: float
    length_m: float
    max_cross_track_m: float
    rms_cross_track_m: float
    lowest_clearance_m: float
    half_hull_m: float
    sweepable_m2: float
    swept_m2: float
    coverage: float
    repetition_rate: float
    obstacle_cells_found: int
    water_cells_found: int
    visit_counts: np.ndarray
    grid: object
    sensing: object
    truth_map: object
    pivots_it_cannot_make: int = 0
    recovery_turns: int = 0
    planning: dict = field(default_factory=dict)
    joins: dict = field(default_factory=no_joins)

    @property
    def swept_coverage(self):
        """Return the share of the truth's sweepable water the tool swept along the track."""
        return self.swept_m2 / self.sweepable_m2 if self.sweepable_m2 else 0.0

    def report(self):
        """Return the figures of the sail as plain JSON types (no track)."""
        latencies = [replan.latency_s for replan in self.replans]
        return {
            'ended': self.ended,
            'stops': list(self.stops),
            'jumps_m': [round(jump, 3) for jump in self.jumps_m],
            'time_s': round(self.time_s, 3),
            'estimated_time_s': round(self.estimated_time_s, 3),
            'length_m': round(self.length_m, 3),
            'max_cross_track_m': round(self.max_cross_track_m, 4),
            'rms_cross_track_m': round(self.rms_cross_track_m, 4),
            'lowest_clearance_m': round(self.lowest_clearance_m, 4),
            'half_hull_m': self.half_hull_m,
            'swept_coverage': round(self.swept_coverage, 6),
            'sweepable_m2': round(self.sweepable_m2, 3),
            'swept_m2': round(self.swept_m2, 3),
            'coverage': round(self.coverage, 6),
            'repetition_rate': round(self.repetition_rate, 6),
            'replans': len(self.replans),
            'median_replan_latency_s': round(float(np.median(latencies)), 4)
            if latencies else None,
            'obstacle_cells_found': self.obstacle_cells_found,
            'water_cells_found': self.water_cells_found,
            'pivots_it_cannot_make': self.pivots_it_cannot_make,
            'recovery_turns': self.recovery_turns,
            'joins': {kind: round(value, 3) if kind == 'further_along_m' else value
                      for kind, value in self.joins.items()},
        }


def steer_with_replanning(lake_map, truth, sensor_range_m, planner_name='cell_boustrophedon',
                          start=None, connectivity=None, boat=None, model=None,
                          lane_angle_deg=None, sensor_fov_deg=360.0, current=(0.0, 0.0),
                          shore_pass=False, observer=None, replan_lag_s=0.0):
    """
    Sail ``lake_map``, whose real lake is ``truth``, with the kinematic boat; see the module.

    :param start: (x, y) map cell, or None for the planner's default start on the map.
    :param boat: the BoatGeometry; its hull is kept off the truth's land.
    :param model: the BoatModel the paths are made for and the boat steers with; None: the
        default boat model.
    :param lane_angle_deg: degrees, or None for auto on the map (then kept for every replan).
    :param current: (cx, cy) m/s over the ground.
    :param observer: None, or what watches the sail as it goes (a recording,
        ``run_bags.SteeredSailRecording``): ``observer.begin(boat, poses, estimate_s)`` when
        the boat takes the first path (``estimate_s`` its estimated time),
        ``observer.path(boat, poses, sensing)`` when it takes a rest, ``observer.sailed(boat)``
        on the first path's first pose and after every ``LOOK_EVERY_S`` of boat time, and
        ``observer.end(boat, sensing)`` once the sail has ended.  ``boat`` is the
        SteeringBoat, ``sensing`` the LakeSensing.  The sail is the same with or without it.
    :param replan_lag_s: boat seconds the boat sails on between asking for a rest and taking
        it (0: it waits for each plan).
    :raises PlanningInputError: for a truth on another grid, a start on the truth's land or
        within its clearance, a bad sensor or current, a lag that is not a finite number of
        seconds of at least 0, and whatever planning refuses.
    """
    current = checked_current(current)
    given_lag = replan_lag_s
    try:
        replan_lag_s = float(replan_lag_s)
    except (TypeError, ValueError):
        replan_lag_s = math.nan
    if not (math.isfinite(replan_lag_s) and replan_lag_s >= 0.0):
        raise PlanningInputError(f'replan_lag_s must be a finite number of seconds of at least '
                                 f'0, got {given_lag!r}')
    model = BoatModel() if model is None else model
    sensing = LakeSensing(lake_map, truth, sensor_range_m, sensor_fov_deg)
    first = plan_and_sail(lake_map, lane_angle_deg, planner_name,
                          lambda grid_map: aligned_start(lake_map, grid_map, start),
                          connectivity, boat, model, measure=False, shore_pass=shore_pass)
    route = first.route
    grid = route.grid
    truth_grid = build_coverage_grid(aligned_map(truth, first.angle_deg, first.shift_cells),
                                     grid.boat)
    start_cell = tuple(int(v) for v in route.cells[0])
    if not truth_grid.navigable[start_cell[1], start_cell[0]]:
        raise PlanningInputError(
            f'the start, coverage cell {start_cell}, is on land or within the clearance of land '
            'in the truth map: the boat cannot set off there')
    smoothed = smooth_route(route, first.lanes_map, model, shore_pass)
    # Its progress counts the real lake's cells it can reach, as the boat node's with a truth
    # does (given the planner's hull and margin).
    steering = SteeringBoat(grid.lake_map, truth, smoothed.model, grid.boat.tool_width_m,
                            grid.boat.hull_width_m, current, sweepable=truth_grid.navigable)
    steering.start_path(smoothed.poses)
    estimate = estimated_time_s(smoothed.local, smoothed.model)
    if observer is not None:
        observer.begin(steering, smoothed.poses, estimate)
        observer.sailed(steering)
    limit_s = TIME_LIMIT_ESTIMATES * estimate + 60.0
    connectivity = get_planner(planner_name).default_connectivity if connectivity is None \
        else connectivity
    # As the boat node joins the planner's rests: within its search for the start cell.
    join_within_m = (START_SEARCH_CELLS + 1) * math.sqrt(2.0) * grid.lake_map.resolution
    route_cells, path_points = route.cells, smoothed.poses[:, :2]
    replans, stops, sailed, jumps = [], [], [], []
    joins = no_joins()
    ended, last_stop = None, None
    sensing.sense(*steering.pose())
    while ended is None:
        steering.advance(LOOK_EVERY_S)
        if observer is not None:
            observer.sailed(steering)
        seen = sensing.sense(*steering.pose())
        stopped = steering.stopped
        if stopped is not None:
            stops.append(stopped)
            here = steering.pose()[:2]
            if last_stop is not None and math.dist(here, last_stop) < 1e-6:
                # The rest planned from the last stop stopped it again where it was.
                ended = f'it stopped twice at ({here[0]:.1f}, {here[1]:.1f}): {stopped}'
                break
            last_stop = here
        if steering.time_s > limit_s:
            ended = f'it did not finish in {TIME_LIMIT_ESTIMATES:g} times the estimated time'
            break
        if not (seen or stopped):
            if steering.finished:
                ended = 'the path is done'
            continue
        asked_at = time.perf_counter()
        try:
            remainder = remainder_for_observation(
                lake_map, sensing.observations.grid, first.angle_deg, first.shift_cells,
                grid.boat, route_cells, steering.visit_counts, steering.pose()[:2],
                planner_name, connectivity, always=stopped is not None,
                lanes_along_x=first.along_lanes, path_points=path_points,
                lane_worth=first.lane_worth)
            rest = remainder.smoothed(smoothed.model, shore_pass) \
                if remainder.cells is not None else None
        except LakeCoverageError as error:
            # As the planner node: the boat keeps the path it has.
            remainder, rest = None, None
            reason = f'cannot replan the rest: {error}'
        if rest is not None and replan_lag_s > 0.0:
            # As the node's boat, it sailed on while the rest was planned.
            steering.advance(replan_lag_s)
            if observer is not None:
                observer.sailed(steering)
        if rest is not None:
            try:
                track = list(steering.track)
                steering.start_path(rest.poses, join_within_m)
            except ValueError as error:
                # As the boat node: it keeps the path it has, and sails on if it can.
                if stopped is not None:
                    ended = f'it stopped ({stopped}) and could not take the rest: {error}'
                    break
                continue
            # A new path starts a new track: keep the one sailed so far.
            sailed.extend(track)
            if observer is not None:
                observer.path(steering, rest.poses, sensing)
            if steering.jump_m > 0:
                # Not joined (too far, or no clear way): the boat was put on the first pose.
                jumps.append(steering.jump_m)
            kind = join_kind(steering)
            joins[kind] += 1
            if kind == 'further_along':
                joins['further_along_m'] += steering.joined_along_m
            route_cells, path_points = remainder.cells, rest.poses[:, :2]
            replans.append(Replan(steering.time_s, time.perf_counter() - asked_at,
                                  remainder.reason, len(remainder.cells)))
            if len(replans) > MAX_REPLANS:
                ended = f'it needed more than {MAX_REPLANS} replans'
        elif stopped is not None:
            ended = f'it stopped ({stopped}) and ' + (
                reason if remainder is None else f'no rest was planned ({remainder.reason})')
        elif steering.finished:
            ended = 'the path is done'
    track = np.array(sailed + steering.track)
    if observer is not None:
        observer.end(steering, sensing)
    return _measured(steering, track, truth, truth_grid, start_cell, sensing, replans, stops,
                     jumps, ended, estimate, first, joins)


def _measured(steering, track, truth, truth_grid, start_cell, sensing, replans, stops, jumps,
              ended, estimate, first, joins):
    """Return the SteeredSailResult of a finished sail, measured on the boat's ``track``."""
    swept, sweepable, lowest = track_figures(track, truth_grid, start_cell, truth)
    reachable = reachable_from(truth_grid.navigable, start_cell)
    counts = steering.visit_counts
    visited = reachable & (counts > 0)
    obstacles_found, water_found = sensing.found()
    return SteeredSailResult(
        track=track, replans=replans, stops=stops, jumps_m=jumps, ended=ended,
        time_s=steering.time_s,
        estimated_time_s=estimate, length_m=steering.distance_m,
        max_cross_track_m=float(steering.max_cross_track_m),
        rms_cross_track_m=float(steering.rms_cross_track_m),
        lowest_clearance_m=lowest, half_hull_m=steering.half_hull_m, sweepable_m2=sweepable,
        swept_m2=swept,
        coverage=int(visited.sum()) / int(reachable.sum()) if reachable.any() else 1.0,
        repetition_rate=steering.repetition_rate(),
        obstacle_cells_found=int(obstacles_found.sum()),
        water_cells_found=int(water_found.sum()),
        visit_counts=counts.copy(), grid=first.route.grid, sensing=sensing, truth_map=truth,
        pivots_it_cannot_make=len(steering.pivots_it_cannot_make),
        recovery_turns=steering.recovery_turns,
        planning={'lane_angle_deg': first.angle_deg, 'first_route_cells': len(first.route.cells)},
        joins=joins)

"""
From a map to a sailed path: the lanes' angle, the route on their grid, the path sailed.

``plan_and_sail`` runs the stages ``lanes.align_lanes`` (or a fixed angle),
``planning.plan_coverage`` and ``sailing.sail_route`` in turn.  With the lane angle ``auto``
the estimate of ``lanes.choose_angle`` picks an angle from the lanes alone, before any route
exists.  On some lakes its angle sails slower than lanes along x (``bench --lane-angle auto``
found 3 of 10 turned lakes slower, by up to 7.4 %).  So when the estimate turns the lanes, the
lake is planned and sailed along x too, and the path of the least estimated time per square
metre swept is kept: the estimate's own measure, now of the sailed paths.  Where the estimate's
angle sweeps more water its path may take longer and still be kept.

The planner may sweep across the estimate's lanes (``cell_boustrophedon`` weighs revisits, and
lanes only a little).  So when ``auto``'s route runs across the lanes' grid, the lake is also
planned along the estimate's lanes (``planning.plan_coverage`` with ``lanes_along_x``), and the
faster path per square metre swept is kept, the same way.

With ``auto`` the planner prices each lane it sails by the boat's time (the problem's
``lane_worth``: ``boat_model.lane_worth_cells``, a come-about in cells sailed), so that it
chooses among its tours for the least time, not by its own constant (``cell_boustrophedon``'s
``LANE_WORTH``).  That price is an estimate too, so for a planner that prices lanes
(``prices_lanes``) each of the ways above is also planned by the planner's own constant, and
kept the same way where its route differs.  A way whose route was planned already on the same
grid is not sailed again.  A fixed angle is planned by the planner's own constant:
``--lane-angle 0`` is today's route.

Comparing plans the lake up to six times: three ways, at two prices of a lane.  It runs where
the first plan has at most ``COMPARED_MAX_CELLS`` reachable cells.  On larger lakes, so that
planning stays within its time, the estimate's way is planned with lanes priced by the boat's
time, and where the estimate turned the lanes it is compared with today's way alone: lanes
along x at the planner's own price, one plan more.  So ``auto`` never keeps a turned angle
whose path sails slower per square metre than today's route's.  Along x on such a lake the
boat's price is not checked against the planner's (on the benchmark's six lakes over the limit
it lost on none).
"""

from dataclasses import dataclass, field
from functools import cached_property
import math
import time

from lake_coverage.boat_model import BoatModel, estimated_time_s, lane_worth_cells
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import NoSweepableWater, PlanningInputError
from lake_coverage.lanes import align_lanes, aligned_map, AREA_KEPT, axis_sweepable_m2, \
    is_quarter_turn, route_lanes
from lake_coverage.planners import get_planner
from lake_coverage.planning import plan_coverage
from lake_coverage.sailing import sail_route, smooth_route
import numpy as np

#: Lanes along x are planned as well only when the estimate's angle planned at most this many
#: reachable cells: on the benchmark, planning and smoothing lakes of 300,000 to 530,000 cells
#: took 0.7 to 1.5 s.
COMPARED_MAX_CELLS = 500_000
#: Today's way, issue 11's baseline (``--lane-angle 0``), as ``Candidate.key``: (angle,
#: along_lanes, lane_worth): lanes along x or y as the planner lays them, at its own price.
TODAYS_WAY = (0.0, False, None)


@dataclass
class Candidate:
    """
    One lane angle planned, and its path made.

    :ivar angle_deg: the lanes' angle from the map x axis, degrees.
    :ivar estimated_time_s: the estimated time of its sailed path, or None when refused.
    :ivar swept_m2: the area its route's cells sweep (``route.sweep.swept_m2``), or None.
    :ivar refused: why the angle could not be planned (a PlanningInputError's text), or None.
    :ivar seconds: wall time of planning it and making its path.
    :ivar along_lanes: planned along the grid's lanes (``lanes_along_x``), not the way the
        planner chose.
    :ivar lane_worth: the revisits each lane was priced at (``CoverageProblem.lane_worth``);
        None for the planner's own constant.
    """

    angle_deg: float
    estimated_time_s: object = None
    swept_m2: object = None
    refused: object = None
    seconds: float = 0.0
    along_lanes: bool = False
    lane_worth: object = None

    @property
    def key(self):
        """Return (angle, along_lanes, lane_worth): what tells one way planned from another."""
        return self.angle_deg, self.along_lanes, self.lane_worth

    @property
    def label(self):
        """Return how the candidate is named in the report: its angle, and how it was planned."""
        return (f'{self.angle_deg:g} deg' + (" along the estimate's lanes" if self.along_lanes
                                             else '')
                + (" at the planner's lane price" if self.lane_worth is None else ''))


@dataclass
class SailedPlan:
    """
    The kept plan, and every angle tried for it.

    :ivar lanes_map: the LakeMap on the lanes' grid (the map itself at angle 0).
    :ivar angle_deg: the lanes' angle kept, degrees.
    :ivar chosen: the ``lanes.AngleEstimate`` of ``auto`` (also when lanes along x were kept
        instead), or None for a fixed angle.
    :ivar route: the ``route.CoverageRoute`` on ``lanes_map``.
    :ivar sailed: the ``sailing.SailedPath`` of ``route``, or None when not measured.
    :ivar candidates: the angles planned, the kept one included, in the order tried.
    :ivar aligning_s: wall seconds of ``lanes.align_lanes``: the estimate (with ``auto``) and
        the map resampled on the lanes' grid.
    :ivar along_lanes: the route was planned along the grid's lanes (``Candidate.along_lanes``).
    :ivar lane_worth: the price of a lane the route was planned with (``Candidate.lane_worth``):
        a replan of its rest plans the same way.
    :ivar same_route_s: wall seconds of the ways planned whose route was one planned before on
        the same grid (each is neither smoothed nor a candidate).
    :ivar axis_sweepable_m2: for a fixed angle off the map's axes, the water lanes along x
        could sweep (``lanes.axis_sweepable_m2``), to compare the turned grid's with; else
        None.
    :ivar over_compare_limit: the estimate's route had more than ``COMPARED_MAX_CELLS``
        reachable cells and turned lanes, so it was compared with today's way alone.
    """

    lanes_map: object
    angle_deg: float
    chosen: object
    route: object
    sailed: object
    candidates: list = field(default_factory=list)
    aligning_s: float = 0.0
    along_lanes: bool = False
    axis_sweepable_m2: object = None
    lane_worth: object = None
    same_route_s: float = 0.0
    over_compare_limit: bool = False

    @property
    def key(self):
        """Return the kept way's ``Candidate.key``: (angle, along_lanes, lane_worth)."""
        return self.angle_deg, self.along_lanes, self.lane_worth

    @property
    def lane_grid_sweepable_m2(self):
        """Return the water, m2, of the lanes' coverage grid's navigable cells, every piece."""
        return self.route.grid.areas.navigable_m2

    def describe_lost_water(self, along_x='--lane-angle 0', auto='--lane-angle auto'):
        """
        Return a warning when a fixed turned angle's grid loses water lanes along x keep, or ''.

        ``auto`` keeps a turned angle only when its grid holds ``lanes.AREA_KEPT`` of an axis
        angle's water.  A fixed angle is planned as asked, but a coverage figure counted on a
        grid that lost most of the lake would mislead without this line.

        :param along_x: how the caller's user asks for lanes along x; ``auto``, for auto.
        """
        axis, held = self.axis_sweepable_m2, self.lane_grid_sweepable_m2
        if axis is None or held >= AREA_KEPT * axis:
            return ''
        return (f"at {self.angle_deg:g} deg the lanes' grid has {held:,.1f} m2 of sweepable "
                f'water (whole tool cells that keep the clearance), {held / axis:.0%} of the '
                f'{axis:,.1f} m2 that lanes along x have ({along_x}); coverage is counted on '
                f'that grid only, and {auto} turns the lanes only where their grid keeps '
                f'{AREA_KEPT:.0%}')

    @property
    def angle_time_s(self):
        """Return the wall seconds spent on the lanes' angle: aligning, and comparing."""
        return self.aligning_s + self.comparison_s

    @property
    def shift_cells(self):
        """Return the lanes' grid shift across the lanes (``lanes.aligned_map``)."""
        return self.chosen.shift_cells if self.chosen is not None and \
            self.angle_deg == self.chosen.angle_deg else 0

    @property
    def comparison_s(self):
        """
        Return the wall seconds that comparing ways added: 0 when one way was planned.

        That is the plans and paths of the ways not kept, and the plans that gave a route
        planned before (``same_route_s``).
        """
        return self.same_route_s + sum(c.seconds for c in self.candidates if c.key != self.key)

    @cached_property
    def route_lanes(self):
        """Return ``lanes.route_lanes`` of the route: (its lanes' grid axis, their runs)."""
        return route_lanes(self.route.cells)

    @property
    def route_lane_angle_deg(self):
        """
        Return the angle (degrees from the map's x axis, in [0, 180)) the route's lanes run at.

        ``angle_deg`` is that of the lanes' grid; the planner may sweep across it
        (``lanes.route_lanes``).
        """
        return (self.angle_deg + self.route_lanes[0]) % 180.0

    def describe_route_lanes(self):
        """Return a line on the route's lanes when they run across the grid's, or ''."""
        axis, runs = self.route_lanes
        if not axis:
            return ''
        return (f"the route's lanes run across the lanes' grid, at "
                f'{self.route_lane_angle_deg:g} deg ({runs:,} runs along it): the planner '
                'chose that way by its own cost, not by the estimate')

    def angle_reason(self, fixed):
        """Return why the lanes run at ``angle_deg``: ``fixed`` for an angle that was set."""
        chosen = self.chosen
        if chosen is None:
            return fixed
        if self.angle_deg != chosen.angle_deg:
            refused = any(c.angle_deg == chosen.angle_deg and c.refused is not None
                          for c in self.candidates)
            return (f'auto: the estimate chose {chosen.angle_deg:g} deg, '
                    + ('which was refused; lanes along x' if refused else
                       'but lanes along x sail in less time per m2 swept'))
        return (f'auto: {chosen.lanes} lanes, the least estimated time per m2 swept '
                f'(lake_coverage.lanes.choose_angle, {self.aligning_s:.2f} s)')

    def describe_choice(self):
        """Return a line on how the angle was kept, or '' when it was not compared."""
        if len(self.candidates) < 2:
            if self.same_route_s > 0.0:
                return (f'the other ways planned came to this route '
                        f'({self.same_route_s:.2f} s)')
            if self.chosen is None or (self.angle_deg == 0.0 and not self.route_lanes[0]
                                       and not get_planner(self.route.planner).prices_lanes):
                return ''
            return (f'no other way was planned to compare: '
                    f'{self.route.metrics.reachable_water_cells:,} reachable cells, over the '
                    f'{COMPARED_MAX_CELLS:,} that comparing is kept to '
                    '(lake_coverage.sailed_plan.COMPARED_MAX_CELLS)')
        tried = ', '.join(
            f'{c.label} ' + (f'{c.estimated_time_s:,.1f} s' if c.refused is None
                             else f'refused: {c.refused}')
            for c in self.candidates)
        kept = next(c for c in self.candidates if c.key == self.key)
        if self.over_compare_limit:
            listed = (f"the estimate's angle with today's way alone, lanes along x at the "
                      f"planner's lane price, as the "
                      f'{self.route.metrics.reachable_water_cells:,} reachable cells are over '
                      f'the {COMPARED_MAX_CELLS:,} that comparing every way is kept to')
        else:
            compared = []
            if any(c.along_lanes for c in self.candidates):
                compared.append("the planner's own route with one along the estimate's lanes")
            if any(c.angle_deg != self.chosen.angle_deg for c in self.candidates):
                compared.append("the estimate's angle with lanes along x")
            if any(c.lane_worth is None for c in self.candidates):
                compared.append("the boat's time per lane with the planner's lane price")
            listed = ', '.join(compared[:-1]) + ' and ' + compared[-1] if len(compared) > 1 \
                else compared[0]
        return (f'compared {listed} ({tried}); kept {kept.label}; comparing '
                f'took {self.comparison_s:.2f} s')


def plan_and_sail(lake_map, lane_angle_deg, planner_name, start_for, connectivity=None,
                  boat=None, model=None, should_stop=None, refuse_isolated_start=False,
                  measure=True, shore_pass=False):
    """
    Return the SailedPlan of a map: lanes, route and sailed path.

    The ways tried (the module's docstring) are compared by their unmeasured paths
    (``sailing.smooth_route``): the estimated time of the path over the area its route's cells
    sweep (``route.sweep.swept_m2``).  Only the kept path is measured
    (``SmoothedPath.measured``).

    :param lane_angle_deg: degrees, or None for ``auto`` (the module's docstring).
    :param start_for: callable from the lanes' LakeMap to the start cell on it (or None for
        the default start); it may raise PlanningInputError.
    :param model: a ``boat_model.BoatModel``; its estimate decides between angles.
    :param shore_pass: sail the path with the shore pass (``sailing.sail_route``), each angle
        compared with its own.
    :param measure: False leaves ``sailed`` None, for a caller that needs only the route: one
        angle is then only planned.  Every way is compared only while the estimate's route
        has at most ``COMPARED_MAX_CELLS`` reachable cells (the module's docstring).
    :raises PlanningInputError: as ``plan_coverage`` does; with ``auto``, that of the
        estimate's angle when lanes along x are refused as well.
    :raises PlanningCancelled: when ``should_stop`` returns True.
    """
    model = model or BoatModel()

    def planned(grid_map, along_lanes=False, lane_worth=None):
        return plan_coverage(grid_map, planner_name, start_for(grid_map), connectivity,
                             should_stop=should_stop, boat=boat,
                             refuse_isolated_start=refuse_isolated_start,
                             lanes_along_x=along_lanes, lane_worth=lane_worth)

    began = time.perf_counter()
    lanes_map, angle, chosen = align_lanes(lake_map, lane_angle_deg, boat, model, should_stop)
    # A fixed angle off the axes is measured against lanes along x, for the warning.
    axis_m2 = axis_sweepable_m2(lake_map, boat) if lane_angle_deg is not None and \
        not is_quarter_turn(angle) else None
    aligning_s = time.perf_counter() - began

    def alone(route, began, lane_worth=None):
        # The one way planned: its path is made only to be measured.
        sailed = sail_route(route, lanes_map, model, shore_pass) if measure else None
        return SailedPlan(lanes_map, angle, chosen, route, sailed, [Candidate(
            angle, sailed.estimated_time_s if measure else None, route.sweep.swept_m2,
            seconds=time.perf_counter() - began, lane_worth=lane_worth)], aligning_s,
            axis_sweepable_m2=axis_m2, lane_worth=lane_worth)
    if chosen is None:
        began = time.perf_counter()
        try:
            route = planned(lanes_map)
        except PlanningInputError as error:
            if not axis_m2:
                raise
            # What lanes along x have is said where the turned grid has no sweepable water.
            along_x = f'; lanes along x (a lane angle of 0) have {axis_m2:,.1f} m2 of sweepable ' \
                'water' if isinstance(error, NoSweepableWater) else ''
            raise type(error)(f'{error}, on the grid turned to the lane angle of {angle:g} '
                              f'deg{along_x}') from error
        return alone(route, began)
    tool_width_m = (boat or BoatGeometry()).resolved(lake_map.resolution).tool_width_m
    worth = lane_worth_cells(model.resolved(tool_width_m), tool_width_m)
    prices_lanes = get_planner(planner_name).prices_lanes
    candidates, paths, routes = [], {}, {}
    refusal, along_queued, same_route_s, over_limit = None, False, 0.0, False
    # The estimate's angle the planner's way; along its lanes too if that way runs across
    # them; and lanes along x (the planner's way) if the estimate turned them.  Each with lanes
    # priced by the boat's time and, for a planner that prices them, by its own constant.
    tries = [(angle, False, worth)] + ([(0.0, False, worth)] if angle != 0.0 else [])
    while tries:
        angle_deg, along_lanes, lane_worth = tries.pop(0)
        began = time.perf_counter()
        grid_map = lanes_map if angle_deg == angle else aligned_map(lake_map, 0.0)
        try:
            route = planned(grid_map, along_lanes, lane_worth)
            first = not candidates and not routes
            if first and route.metrics.reachable_water_cells > COMPARED_MAX_CELLS:
                if angle == 0.0:
                    return alone(route, began, worth)
                # A turned estimate is checked against today's way alone: lanes along x at
                # the planner's own price.  So auto never keeps a turned angle that sails
                # slower than today's route, for one more plan.
                over_limit = True
                tries[:] = [TODAYS_WAY if prices_lanes else (*TODAYS_WAY[:2], worth)]
            else:
                after = [(angle_deg, along_lanes, None)] \
                    if prices_lanes and lane_worth is not None else []
                if angle_deg == angle and not along_lanes and not along_queued and \
                        route_lanes(route.cells)[0]:
                    along_queued = True
                    after.append((angle, True, worth))
                tries[:0] = after
                if first and not tries:
                    # One way only: its path is made only to be measured.
                    return alone(route, began, worth)
            if any(np.array_equal(route.cells, earlier.cells)
                   for earlier in routes.get(angle_deg, ())):
                # Another way came to a route planned already on this grid: nothing to compare.
                same_route_s += time.perf_counter() - began
                continue
            routes.setdefault(angle_deg, []).append(route)
            path = smooth_route(route, grid_map, model, shore_pass)
        except PlanningInputError as error:
            refusal = refusal or error
            candidates.append(Candidate(angle_deg, refused=str(error),
                                        seconds=time.perf_counter() - began,
                                        along_lanes=along_lanes, lane_worth=lane_worth))
            continue
        candidates.append(Candidate(angle_deg, estimated_time_s(path.poses, path.model),
                                    route.sweep.swept_m2, seconds=time.perf_counter() - began,
                                    along_lanes=along_lanes, lane_worth=lane_worth))
        paths[candidates[-1].key] = (grid_map, path)
    kept = min((c for c in candidates if c.refused is None), key=_seconds_per_m2, default=None)
    if kept is None:
        raise refusal
    grid_map, path = paths[kept.key]
    return SailedPlan(grid_map, kept.angle_deg, chosen, path.route,
                      path.measured() if measure else None, candidates, aligning_s,
                      kept.along_lanes, lane_worth=kept.lane_worth, same_route_s=same_route_s,
                      over_compare_limit=over_limit)


def _seconds_per_m2(candidate):
    """Return a candidate's estimated seconds per square metre swept (inf for none)."""
    return candidate.estimated_time_s / candidate.swept_m2 if candidate.swept_m2 > 0 else \
        math.inf

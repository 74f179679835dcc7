"""
planner: plans a coverage route for every map on ``/map`` and publishes it on ``/coverage_path``.

The start comes from the ``start_x`` / ``start_y`` parameters (map-frame metres; NaN, the
default, means the core's default start) or from ``/initialpose`` (RViz's "2D Pose Estimate"),
which sets those parameters.  The route runs over the coverage grid of the boat's widths
(``tool_width_m``, ``hull_width_m``, ``safety_margin_m``), which is published on
``/coverage_grid`` before each path.  Every route is also sailed by the boat model
(``speed_mps``, ``turn_radius_m``, ``yaw_rate_dps``, and ``current_mps``, the current its turns
must allow for; ``lake_coverage.sailing``) and its time and clearance logged.
``path_mode: sailed`` (the default) publishes that curve, which keeps the clearance along its
whole length; ``waypoints`` and ``cells`` publish the route's cell centres, the seed paper's
route, which keep it only at the centres.  ``shore_pass: true`` sails it right round every
shore too (``lake_coverage.shore_pass``), and ``can_pivot: false`` turns it on curves cut short
of a corner where the boat would otherwise pivot.  Bad input is logged and the last good path stays
published.

When ``/map_geo_reference`` (from map_server) places the map on the Earth, the plan keeps the
clearance from the surveyed shoreline too, and two more latched topics follow each path:
``/datum`` (sensor_msgs/NavSatFix: the latitude and longitude of the map frame's origin) and
``/coverage_path_geo`` (std_msgs/String: the sailed path as GeoJSON in longitude and latitude,
with the CRS, the datum, the figures and the mission's waypoint count in its properties).

While the boat sails, the planner listens to what it has seen (``/coverage/observed_map``), its
visit counts and its pose (``/boat/pose``).  When an observation puts land on the part of the
path not yet sailed (on its cells, or with path_mode sailed within the clearance of the path
ahead of the boat), or shows water the map did not have, it plans the water not yet swept
again from the boat's cell (``replanning.remainder_for_observation``) and publishes that path;
``/coverage_grid`` stays as it was, so that the boat's visit counts carry on.  Water the boat
can no longer reach is published on ``/coverage/unreachable_water`` (nav_msgs/GridCells) and
logged in cells and m2.
"""

import json
import math
import threading
import time
from typing import NamedTuple

from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped
from lake_coverage.boat_model import BoatModel, DEFAULT_SPEED_MPS, DEFAULT_YAW_RATE_DPS
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import LakeCoverageError, PlanningCancelled, PlanningInputError
from lake_coverage.geo import NO_GEO_REFERENCE, parse_geo_message
from lake_coverage.geometry import points_to_cells
from lake_coverage.maps import UNKNOWN
from lake_coverage.messages import (
    lake_map_to_occupancy_grid, navsat_fix, occupancy_grid_to_lake_map, PATH_MODES,
    poses_to_path, route_to_path, visited_grid_cells)
from lake_coverage.missions import build_mission, geojson_document, route_properties
from lake_coverage.nodes.common import (
    boat_model, describe, exit_with, LakeCoverageNode, LATCHED_QOS, run_node,
    turn_radius_refused)
from lake_coverage.planners import DEFAULT_PLANNER, get_planner, PLANNERS
from lake_coverage.replanning import remainder_for_observation
from lake_coverage.sailed_plan import plan_and_sail
from lake_coverage.sensing import check_same_grid
from nav_msgs.msg import GridCells, OccupancyGrid, Path
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.parameter import Parameter
from sensor_msgs.msg import NavSatFix
from std_msgs.msg import String

#: How long a restarted planner waits for a sailing boat's latched state before its first path.
#: A late-joining reader that misses the first exchange gets a latched message at the writer's
#: next heartbeat, every 3 s on Fast DDS; this spans three.  A boat that has not sailed sends
#: its zero counts at once, so only a lost exchange on a busy machine makes it wait long.
BOAT_STATE_WAIT_S = 10.0
#: How long it waits, within that, to discover a boat at all: a busy machine takes a moment.
BOAT_DISCOVERY_WAIT_S = 1.5
#: How long an early observation waits, once the boat's pose is in, for the visit counts of a
#: boat that publishes them; ours sends them in the tick after its pose.
COUNTS_WAIT_S = 5.0
#: How long a new /map waits for its /map_geo_reference while a node publishes that topic.
#: map_server sends the reference just before the map, but topics are not ordered across each
#: other; planned without the reference, the path would not keep clear of the surveyed shoreline,
#: and a boat would set off on it.
GEO_WAIT_S = 2.0
PLAN_PARAMETERS = ('planner', 'connectivity', 'start_x', 'start_y', 'path_mode', 'tool_width_m',
                   'hull_width_m', 'safety_margin_m', 'speed_mps', 'turn_radius_m',
                   'yaw_rate_dps', 'current_mps', 'lane_angle_deg', 'shore_pass', 'can_pivot')


def start_cell(lake_map, start_x, start_y):
    """
    Return the grid cell of a start given in map-frame metres, or None for the default start.

    :raises PlanningInputError: when the start is outside the map or on land.
    """
    if not check_start_pair(start_x, start_y):
        return None
    (x, y), = points_to_cells([[start_x, start_y]], lake_map).tolist()
    where = f'start ({start_x:.2f}, {start_y:.2f}) m, cell ({x}, {y}),'
    if not (0 <= x < lake_map.width and 0 <= y < lake_map.height):
        raise PlanningInputError(f'{where} is outside the map ({lake_map.width} x '
                                 f'{lake_map.height} cells)')
    if not lake_map.water[y, x]:
        raise PlanningInputError(f'{where} is not water (it is land or unknown)')
    return x, y


def check_start_pair(start_x, start_y):
    """
    Tell whether a start is given (both numbers), or not (both NaN).

    :raises PlanningInputError: when only one of them is given.
    """
    if math.isnan(start_x) != math.isnan(start_y):
        raise PlanningInputError('set both start_x and start_y, or neither (NaN)')
    return not math.isnan(start_x)


def boat_geometry(tool_width_m, hull_width_m, safety_margin_m):
    """Return the BoatGeometry of the node's parameters, where a width of 0 means the map's."""
    return BoatGeometry(tool_width_m or None, hull_width_m or None, safety_margin_m)


class Planner(LakeCoverageNode):
    """
    Replan on every new map and every parameter change; keep the last good path.

    Plans run on a worker thread, so the node answers parameter requests while it plans.  A
    new map or parameter abandons the plan in progress: the newest input always wins.
    """

    NODE_NAME = 'planner'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        self.declare_parameter('planner', DEFAULT_PLANNER, describe(
            'coverage planner to use', additional_constraints='one of: '
            + ', '.join(sorted(PLANNERS))))
        self.declare_parameter('connectivity', 0, describe(
            "neighbours per step: 4 or 8; 0 means the planner's own default",
            integer_range=[IntegerRange(from_value=0, to_value=8, step=4)]))
        self.declare_parameter('start_x', math.nan, describe(
            'start x in the map frame, metres; NaN: the top-left cell of the largest water body'))
        self.declare_parameter('start_y', math.nan, describe(
            'start y in the map frame, metres; NaN: the top-left cell of the largest water body'))
        self.declare_parameter('path_mode', 'sailed', describe(
            'sailed: the curve the boat model sails, turns within turn_radius_m, the clearance '
            'kept along the whole path; waypoints: only the route points where the heading '
            'changes (straight 8-connected lines between them give back every cell; the '
            'clearance is kept at cell centres only); cells: one pose per route cell',
            additional_constraints='one of: ' + ', '.join(PATH_MODES)))
        widths = [FloatingPointRange(from_value=0.0, to_value=1.0e6)]
        self.declare_parameter('tool_width_m', 0.0, describe(
            "width the boat sweeps, metres: the lane spacing and the coverage grid's cell; 0: "
            "the map's resolution", floating_point_range=widths))
        self.declare_parameter('hull_width_m', 0.0, describe(
            "the boat's hull width, metres; land is inflated by half of it plus "
            "safety_margin_m; 0: the map's resolution", floating_point_range=widths))
        self.declare_parameter('safety_margin_m', 0.0, describe(
            'clearance from land and islands beyond half the hull width, metres',
            floating_point_range=widths))
        self.declare_parameter('speed_mps', DEFAULT_SPEED_MPS, describe(
            'cruise speed of the boat model, m/s', floating_point_range=[
                FloatingPointRange(from_value=0.01, to_value=1000.0)]))
        self.declare_parameter('turn_radius_m', math.nan, describe(
            'minimum turning radius, metres; 0: the boat pivots; NaN: half the tool width'))
        self.declare_parameter('yaw_rate_dps', DEFAULT_YAW_RATE_DPS, describe(
            'highest turn rate of the boat model, degrees per second', floating_point_range=[
                FloatingPointRange(from_value=0.1, to_value=3600.0)]))
        self.declare_parameter('current_mps', 0.0, describe(
            'the strongest steady current the sailed path must be held in, m/s, below '
            'speed_mps: its turns are as wide as the boat holds in it at its speed, yaw rate '
            'and radius (lake_coverage.boat_model); 0: still water', floating_point_range=[
                FloatingPointRange(from_value=0.0, to_value=1000.0)]))
        self.declare_parameter('lane_angle_deg', math.nan, describe(
            'angle of the lanes from the map x axis, degrees (0 and 90: along x and y); NaN: '
            "auto, the angle of the least estimated time. It turns the lanes' grid: the "
            'planner may sweep along either of its axes, and the lane angle log line says '
            'when it does'))
        self.declare_parameter('shore_pass', False, describe(
            'the sailed path (path_mode sailed, the logged figures, /coverage_path_geo) also '
            'goes right round every shore, one cell off land, where the route first meets it, '
            'pivoting on its convex corners unless can_pivot is false; a replanned rest of the '
            'path goes round the shores the boat has not met yet'))
        self.declare_parameter('can_pivot', True, describe(
            'the boat may turn on the spot: where no curve fits, where a Dubins turn takes '
            'longer, and on lane ends whose outer corner a fillet would leave unswept; false: '
            'the sailed path cuts such lane ends short on a curve, and pivots only where no '
            'curve fits at all'))
        self.add_on_set_parameters_callback(self._check_parameters)
        self.check_parameters_at_start(self._check_parameters)
        self.add_post_set_parameters_callback(self._parameters_set)
        self.lake_map = None
        self.geo = None
        # A reference heard that no /map has planned with yet: the next map's, sent before it.
        self._unclaimed_geo = False
        # While a new /map waits for its reference: the timer that gives up (GEO_WAIT_S).
        self._geo_timer = None
        self._geo_published = False
        self.frame_id = 'map'
        self.path_publisher = self.create_publisher(Path, 'coverage_path', LATCHED_QOS)
        self.grid_publisher = self.create_publisher(OccupancyGrid, 'coverage_grid', LATCHED_QOS)
        self.datum_publisher = self.create_publisher(NavSatFix, 'datum', LATCHED_QOS)
        self.geo_path_publisher = self.create_publisher(String, 'coverage_path_geo',
                                                        LATCHED_QOS)
        self.create_subscription(OccupancyGrid, 'map', self._on_map, LATCHED_QOS)
        self.geo_subscription = self.create_subscription(String, 'map_geo_reference',
                                                         self._on_geo, LATCHED_QOS)
        self.create_subscription(PoseWithCovarianceStamped, 'initialpose',
                                 self._on_initial_pose, 10)
        # What the boat saw and did, for replanning what is left of the path.
        self.sailing = None
        self._waited_for_boat = False
        self.observed = None
        # An observation heard before the boat's pose or visit counts, to replan when they come.
        self._observation_waiting = False
        # When that observation began to wait for visit counts (time.monotonic()), or None.
        self._counts_wait_began = None
        # The last observation replanned for without a new path, not to replan again.
        self._unanswered = None
        self.visit_counts = None
        self.boat_xy = None
        self.unreachable_publisher = self.create_publisher(
            GridCells, 'coverage/unreachable_water', LATCHED_QOS)
        self.create_subscription(OccupancyGrid, 'coverage/observed_map', self._on_observed,
                                 LATCHED_QOS)
        self.create_subscription(OccupancyGrid, 'coverage/visit_counts', self._on_visit_counts,
                                 LATCHED_QOS)
        self.create_subscription(PoseStamped, 'boat/pose', self._on_boat_pose, 10)
        self.create_subscription(PoseStamped, 'boat/stopped', self._on_boat_stopped, 10)
        # When the newest path was published (ROS time, ns), and the last stop answered.
        self._published_ns = None
        self._stop_answered = None
        self._said_clocks_differ = False
        self._wake = threading.Condition()
        self._cancel = threading.Event()
        self._pending = None
        self._stopping = False
        self._worker = threading.Thread(target=self._work, name='planning', daemon=True)
        self._worker.start()
        self.get_logger().info('waiting for a map on /map')

    def _check_parameters(self, parameters):
        for parameter in parameters:
            if parameter.name == 'planner' and parameter.value not in PLANNERS:
                reason = (f'unknown planner {parameter.value!r}; known planners: '
                          f'{", ".join(sorted(PLANNERS))}')
                return SetParametersResult(successful=False, reason=reason)
            if parameter.name == 'path_mode' and parameter.value not in PATH_MODES:
                return SetParametersResult(
                    successful=False, reason=f'path_mode must be one of '
                    f'{", ".join(PATH_MODES)}, got {parameter.value!r}')
            if parameter.name in ('start_x', 'start_y', 'lane_angle_deg') \
                    and math.isinf(parameter.value):
                return SetParametersResult(successful=False,
                                           reason=f'{parameter.name} must be finite or NaN')
            refused = turn_radius_refused(parameter)
            if refused is not None:
                return refused
        return SetParametersResult(successful=True)

    def _parameters_set(self, parameters):
        # A map waiting for its reference is planned with the parameters of when it comes.
        if self.lake_map is not None and self._geo_timer is None and any(
                p.name in PLAN_PARAMETERS for p in parameters):
            self._schedule()

    def _on_map(self, message):
        try:
            lake_map = occupancy_grid_to_lake_map(message)
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored map: {error}; keeping the last good path')
            return
        self.lake_map = lake_map
        self.frame_id = message.header.frame_id or 'map'
        self._stop_waiting_for_geo()
        if self._unclaimed_geo or (self.geo is not None and self.geo.matches(lake_map)) \
                or self.count_publishers(self.geo_subscription.topic_name) == 0:
            # Its reference came first, as map_server sends it, or no node sends one.
            self._unclaimed_geo = False
            self._schedule()
            return
        self.get_logger().info(f'got /map before its /map_geo_reference: waiting up to '
                               f'{GEO_WAIT_S:g} s for it, to plan with its shoreline')
        # On the steady clock: under use_sim_time, ROS time stands still until a /clock comes.
        self._geo_timer = self.create_timer(GEO_WAIT_S, self._geo_not_heard,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _on_geo(self, message):
        try:
            geo = parse_geo_message(message.data)
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored /map_geo_reference: {error}')
            return
        changed = geo != self.geo
        self.geo = geo
        if self._geo_timer is not None:
            # The map that came first was waiting for this reference (or for '{}': none).
            self._stop_waiting_for_geo()
            self._schedule()
        elif changed and self.lake_map is not None and geo is not None and geo.matches(
                self.lake_map):
            # The reference of the map planned came late, or anew: plan with its shoreline.
            self._schedule()
        else:
            # Sent before its map: the next /map plans with it at once.
            self._unclaimed_geo = True

    def _geo_not_heard(self):
        self._stop_waiting_for_geo()
        self.get_logger().warning(
            f'no /map_geo_reference came within {GEO_WAIT_S:g} s of /map, though a node '
            'publishes that topic: planning without it (one that comes later is planned with)')
        self._schedule()

    def _stop_waiting_for_geo(self):
        if self._geo_timer is not None:
            self.destroy_timer(self._geo_timer)
            self._geo_timer = None

    def _on_initial_pose(self, message):
        frame = message.header.frame_id
        if frame and frame != self.frame_id:
            self.get_logger().error(f'ignored /initialpose in frame {frame!r}: the map is in '
                                    f'{self.frame_id!r}')
            return
        position = message.pose.pose.position
        if not (math.isfinite(position.x) and math.isfinite(position.y)):
            self.get_logger().error('ignored /initialpose: its position is not finite')
            return
        self.get_logger().info(f'start from /initialpose: ({position.x:.2f}, '
                               f'{position.y:.2f}) m')
        self.set_parameters([
            self._parameter('start_x', float(position.x)),
            self._parameter('start_y', float(position.y))])

    def _on_visit_counts(self, message):
        try:
            counts = occupancy_grid_to_lake_map(message).occupancy
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored /coverage/visit_counts: {error}')
            return
        self.visit_counts = np.maximum(counts.astype(np.int64), 0)
        self._answer_an_early_observation()

    def _on_boat_pose(self, message):
        position = message.pose.position
        if math.isfinite(position.x) and math.isfinite(position.y):
            self.boat_xy = (float(position.x), float(position.y))
            self._answer_an_early_observation()

    def _answer_an_early_observation(self):
        """
        Replan for the newest observation once the boat's pose, and its visit counts, are in.

        Topics are not ordered across each other: the boat's first observation of a path can
        come before its first pose, and its pose before its visit counts (our boat publishes
        the pose first in each tick).  The rest is planned from the pose, and, while a boat
        publishes visit counts, from its counts too: without them every cell it swept would
        be planned again.  A boat whose counts do not come within ``COUNTS_WAIT_S`` of its pose
        (checked as its poses come) is answered without them, with a warning.
        """
        if not self._observation_waiting or self.boat_xy is None:
            return
        if self.visit_counts is None and self.count_publishers('coverage/visit_counts'):
            now = time.monotonic()
            if self._counts_wait_began is None:
                self._counts_wait_began = now
            if now - self._counts_wait_began < COUNTS_WAIT_S:
                return
            self.get_logger().warning(
                f"no /coverage/visit_counts came in {COUNTS_WAIT_S:g} s after the boat's pose, "
                'though a node publishes them: replanning the rest for /coverage/observed_map '
                'without them, so the water the boat swept is planned again')
        self._observation_waiting = False
        self._counts_wait_began = None
        self._ask_for_the_rest(*self.observed)

    def _on_the_boats_clock(self):
        """
        Tell whether the boat's stamps and this node's clock are of one time.

        Not when a node publishes /clock (a boat with publish_clock) and this one does not use
        sim time: boat time runs ahead at time_scale, or behind after a pause, so no stamp of
        the boat's can be compared with this node's.  Said once, with what to do.
        """
        if self.get_parameter('use_sim_time').value or self.count_publishers('/clock') == 0:
            return True
        if not self._said_clocks_differ:
            self._said_clocks_differ = True
            self.get_logger().warning(
                'a node publishes /clock (a boat with publish_clock), but this planner runs on '
                'the wall clock: it cannot tell a stop said before its newest path from one '
                'after, and answers every stop; start it with use_sim_time:=true')
        return False

    def _on_boat_stopped(self, message):
        """
        Plan the rest from where the kinematic boat stopped short of its path's end.

        It stops where its next step would bring its hull too near land; a rest from there
        is planned whether or not the observation changed (``always``), as ``lake-coverage
        sail --steer`` does.  A stop said before the newest path was published is left: that
        path reaches the boat after it.  A second stop where the last one answered was is not
        answered again, until the next plan of the whole lake: the same rest would stop it
        there again.
        """
        position = message.pose.position
        if self.sailing is None or not (math.isfinite(position.x) and
                                        math.isfinite(position.y)):
            return
        stamp = message.header.stamp
        if self._published_ns is not None and self._on_the_boats_clock() and \
                stamp.sec * 10**9 + stamp.nanosec < self._published_ns:
            return
        here = (float(position.x), float(position.y))
        if self._stop_answered is not None and math.dist(here, self._stop_answered) < 1e-6:
            return
        self._stop_answered = here
        self.get_logger().info(f'the boat stopped at ({here[0]:.1f}, {here[1]:.1f}) m, short '
                               "of its path's end: planning the rest from there")
        # With no observation yet, the boat has seen nothing the map does not show.
        observed = self.observed[0] if self.observed is not None else self.sailing.lake_map
        self._ask_for_the_rest(observed, time.perf_counter(), here, always=True)

    def _on_observed(self, message):
        received = time.perf_counter()
        try:
            observed = occupancy_grid_to_lake_map(message)
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored /coverage/observed_map: {error}')
            return
        self.observed = (observed, received)
        if self.sailing is None:
            return
        self._observation_waiting = True
        self._answer_an_early_observation()

    def _ask_for_the_rest(self, observed, received, boat_xy=None, always=False):
        """
        Hand the worker an observation to replan the rest for, unless a whole plan waits.

        From ``boat_xy``, or the boat's newest pose; ``always`` as ``RemainderRequest``'s.
        """
        try:
            check_same_grid(self.sailing.lake_map, observed, '/coverage/observed_map')
        except LakeCoverageError as error:
            if self._on_a_map_being_planned(observed):
                # Topics are not ordered across each other: a boat sees a new /map as soon as
                # it comes, before this node has planned it.  What it sees then it sees again
                # on the new path, and it stops before what it finds.
                self.get_logger().info('ignored /coverage/observed_map: it is of the newest /map, '
                                       'and the path out is of an earlier one')
            else:
                self.get_logger().error(f'ignored /coverage/observed_map: {error}')
            return
        with self._wake:
            if isinstance(self._pending, PlanRequest):
                # A new plan of the whole map is waiting: it comes first.
                return
            self._pending = RemainderRequest(
                observed.occupancy, self.visit_counts,
                self.boat_xy if boat_xy is None else boat_xy, received, always)
            self._wake.notify()

    def _on_a_map_being_planned(self, observed):
        """Tell whether ``observed`` is on the grid of a /map newer than the one sailed."""
        lake_map = self.lake_map
        if lake_map is None or self.sailing is None or lake_map is self.sailing.lake_map:
            return False
        try:
            check_same_grid(lake_map, observed)
        except LakeCoverageError:
            return False
        return True

    @staticmethod
    def _parameter(name, value):
        return Parameter(name, Parameter.Type.DOUBLE, value)

    def _schedule(self):
        """Hand the newest map and parameters to the worker, abandoning any older plan."""
        geo = self.geo if self.geo is not None and self.geo.matches(self.lake_map) else None
        request = PlanRequest(
            self.lake_map if geo is None else geo.attach_shore(self.lake_map), geo,
            self.frame_id, self.get_parameter('planner').value,
            self.get_parameter('connectivity').value or None,
            self.get_parameter('start_x').value, self.get_parameter('start_y').value,
            self.get_parameter('path_mode').value, boat_geometry(
                self.get_parameter('tool_width_m').value,
                self.get_parameter('hull_width_m').value,
                self.get_parameter('safety_margin_m').value), boat_model(
                self.get_parameter('speed_mps').value,
                self.get_parameter('turn_radius_m').value,
                self.get_parameter('yaw_rate_dps').value,
                self.get_parameter('current_mps').value,
                self.get_parameter('can_pivot').value),
            self.get_parameter('lane_angle_deg').value,
            self.get_parameter('shore_pass').value)
        with self._wake:
            self._pending = request
            self._cancel.set()
            self._wake.notify()

    def _work(self):
        """Plan the newest request, forever: one plan at a time, off the executor's thread."""
        while True:
            with self._wake:
                while self._pending is None and not self._stopping:
                    self._wake.wait()
                if self._stopping:
                    return
                request, self._pending = self._pending, None
                self._cancel.clear()
            try:
                if isinstance(request, RemainderRequest):
                    self._plan_remainder(request, always=request.always)
                else:
                    self._plan(request)
            except Exception as error:
                # A defect or an exhausted machine must not end the planning thread: the node
                # keeps its last good path and plans the next request.
                self.get_logger().error(
                    f'planning failed ({type(error).__name__}: {error}); keeping the last good '
                    'path; please report this')

    def _plan(self, request):
        lake_map = request.lake_map
        self.get_logger().info(f'planning {request.planner} on a {lake_map.width} x '
                               f'{lake_map.height} map')
        try:
            # A start half given is no map's fault: said before any map is planned.
            check_start_pair(request.start_x, request.start_y)
            angle = None if math.isnan(request.lane_angle_deg) else request.lane_angle_deg
            plan = plan_and_sail(
                request.lake_map, angle, request.planner,
                lambda grid_map: start_cell(grid_map, request.start_x, request.start_y),
                request.connectivity, request.boat, request.model, self._cancel.is_set,
                refuse_isolated_start=True, shore_pass=request.shore_pass)
            lanes_map, angle, route, sailed = plan.lanes_map, plan.angle_deg, plan.route, \
                plan.sailed
            stamp = self.get_clock().now().to_msg()
            grid = lake_map_to_occupancy_grid(route.grid.lake_map, request.frame_id, stamp)
            if request.path_mode == 'sailed':
                path = poses_to_path(sailed.poses, request.frame_id, stamp)
            else:
                path = route_to_path(route.cells, route.grid.lake_map, request.frame_id, stamp,
                                     request.path_mode)
            geo_path = None
            if request.geo is not None:
                reference = request.geo.reference
                mission = build_mission(sailed, lanes_map, reference)
                geo_path = json.dumps(geojson_document(mission, route_properties(
                    'coverage_path', route, sailed, request.model, reference, mission)))
        except PlanningCancelled:
            self.get_logger().info('abandoned a plan: a newer map or parameter arrived')
            return
        except LakeCoverageError as error:
            self.get_logger().error(f'cannot plan: {error}; keeping the last good path')
            return
        if self._cancel.is_set():
            self.get_logger().info('dropped a finished plan: a newer map or parameter arrived')
            return
        # The grid first: a boat that counts visits on it should have it before the path.
        self.grid_publisher.publish(grid)
        self.sailing = Sailing(request.lake_map, angle, plan.shift_cells,
                               request.boat, route.cells, route.grid.lake_map, request,
                               plan.along_lanes, _sailed_points(request.path_mode, sailed),
                               plan.lane_worth)
        # A plan of the whole lake: a stop where the last answered one was is news again.
        self._stop_answered = None
        if not self._resume():
            self._published_ns = self.get_clock().now().nanoseconds
            self.path_publisher.publish(path)
        self.unreachable_publisher.publish(visited_grid_cells(
            np.zeros((0, 2), dtype=np.int64), route.grid.lake_map, request.frame_id, stamp))
        if geo_path is None and self._geo_published:
            # The map is no longer placed on the Earth: say so on the latched topics rather
            # than leave the last map's datum and route there.
            self._geo_published = False
            self.datum_publisher.publish(navsat_fix(math.nan, math.nan, request.frame_id, stamp,
                                                    fixed=False))
            self.geo_path_publisher.publish(String(data=NO_GEO_REFERENCE))
            self.get_logger().info('this map has no geographic reference: /datum is NO_FIX and '
                                   '/coverage_path_geo is {}')
        if geo_path is not None:
            self._geo_published = True
            latitude, longitude = request.geo.reference.datum
            self.datum_publisher.publish(navsat_fix(latitude, longitude, request.frame_id, stamp))
            self.geo_path_publisher.publish(String(data=geo_path))
            shore = 'the surveyed shoreline' if request.lake_map.shore is not None else \
                'no surveyed shoreline: clearance from the map cells only'
            self.get_logger().info(
                f'published /datum ({latitude:.7f}, {longitude:.7f}) and /coverage_path_geo '
                f'({mission.mission_items} mission items, {request.geo.reference.crs}); {shore}')
            if not mission.corners_keep_clearance:
                self.get_logger().warning(
                    f'an autopilot that turns {mission.acceptance_radius_m:g} m before each '
                    f"waypoint (the mission's acceptance radius) cuts corners to "
                    f'{mission.corner_clearance_m:.3f} m from land, under the clearance of '
                    f'{mission.clearance_m:g} m; {mission.keeping_radius_m:g} m keeps it')
        metrics, sweep, boat = route.metrics, route.sweep, route.grid.boat
        coverage_map = route.grid.lake_map
        self.get_logger().info(
            f'planned {route.planner} ({route.connectivity}-connected) from cell '
            f'({route.start[0]}, {route.start[1]}) of a {coverage_map.width} x '
            f'{coverage_map.height} coverage grid of {coverage_map.resolution:g} m cells (tool '
            f'{boat.tool_width_m:g} m, hull {boat.hull_width_m:g} m, margin '
            f'{boat.safety_margin_m:g} m): {metrics.route_points} route points '
            f'({len(path.poses)} poses, path_mode {request.path_mode}), coverage '
            f'{metrics.coverage:.1%} of {metrics.reachable_water_cells} reachable water cells, '
            f'repetition rate {metrics.repetition_rate:.1%}, length {metrics.path_length_m:.1f} '
            f'm, {metrics.turns} turns, planning time {metrics.planning_time_s:.3f} s, '
            f'unreachable water {metrics.unreachable_water_cells} cells; swept '
            f'{sweep.swept_m2:.1f} of {sweep.sweepable_m2:.1f} m2 sweepable '
            f'({sweep.footprint_coverage:.1%}), unsweepable water '
            f'{sweep.areas.unsweepable_m2:.1f} of {sweep.areas.water_m2:.1f} m2 '
            f'({sweep.areas.clearance_m2:.1f} within the '
            f'clearance, {sweep.areas.footprint_m2:.1f} where no whole tool cell fits)')
        notes = [text for text in (plan.describe_choice(), plan.describe_route_lanes()) if text]
        reason = plan.angle_reason('as set in lane_angle_deg')
        self.get_logger().info(f'lane angle {angle:g} deg ({reason})'
                               + ''.join(f'; {text}' for text in notes))
        lost = plan.describe_lost_water('lane_angle_deg 0', 'lane_angle_deg NaN (auto)')
        if lost:
            self.get_logger().warning(lost)
        self.get_logger().info(
            'sailed path: estimated time {} s, {} x its floor of {} s; '.format(
                *sailed.time_figures())
            + f'length {sailed.length_m:.1f} m, turning {sailed.turning_deg:.0f} deg '
            f'({sailed.fillets} fillets, {sailed.dubins_turns} Dubins turns'
            + (f' ({sailed.cut_turns} cut short of a corner, can_pivot false)'
               if not sailed.model.can_pivot else '')
            + f', {sailed.pivots} pivots'
            + (f', {sailed.quicker_pivots} of them where a Dubins turn fits but takes longer'
               f' and {sailed.sweeping_pivots} where a fillet would leave the outer corner '
               'unswept' if sailed.model.can_pivot else '')
            + '); lowest '
            f'clearance {sailed.lowest_clearance_m:.3f} m of {sailed.clearance_m:g} m, '
            f'{sailed.too_close_m:.1f} m of path closer; swept coverage '
            f'{sailed.swept_coverage:.1%} (the tool reaches at most '
            f'{sailed.swept_coverage_bound:.1%}), {sailed.swept_twice_m2:.1f} m2 swept twice; '
            f'{sailed.turning_time_s:.1f} s turning slower than the speed allows; turns '
            f'no tighter than {sailed.model.path_turn_radius_m:.3g} m (current_mps '
            f'{sailed.model.current_mps:g})'
            + (f'; {sailed.shore_loops} shores sailed right round (shore_pass), pivoting on '
               f'{sailed.shore_corner_pivots} of their convex corners' if request.shore_pass
               else ''))
        unsailable, first = sailed.unsailable_pivots
        if unsailable:
            self.get_logger().warn(
                f'the sailed path pivots at {unsailable} corners where no curve fits, which a '
                f'boat that cannot pivot (can_pivot false) must turn some other way (reversing, '
                f'say) or leave out; the first at ({first[0]:.1f}, {first[1]:.1f}) m')

    def _resume(self):
        """
        Plan from the boat instead of from the start, when it has sailed and sensed already.

        A planner restarted while the boat sails with a truth map (it has published what it
        observed, and its visit counts) plans what is left, not the whole lake again.  Returns
        whether it did.
        """
        self._wait_for_a_sailing_boat()
        sailing, counts, observed = self.sailing, self.visit_counts, self.observed
        if counts is None or not counts.any():
            return False  # No boat, or one that has not sailed yet.
        if observed is None or self.boat_xy is None:
            missing = ' and '.join(name for name, value in (
                ('its pose', self.boat_xy), ('its observed map', observed)) if value is None)
            self.get_logger().info(
                f'a boat has sailed (its visit counts came), but {missing} has not come (the '
                f'first plan waits {BOAT_STATE_WAIT_S:g} s for it): planning the whole lake')
            return False
        if counts.shape != sailing.grid_map.occupancy.shape:
            self.get_logger().info(
                f"the boat's visit counts are on a {counts.shape[1]} x {counts.shape[0]} grid, "
                f'this plan on a {sailing.grid_map.width} x {sailing.grid_map.height} one: '
                'planning the whole lake')
            return False
        try:
            check_same_grid(sailing.lake_map, observed[0], '/coverage/observed_map')
        except LakeCoverageError as error:
            self.get_logger().info(f'not resuming from the boat: {error}; planning the whole '
                                   'lake')
            return False
        seen = observed[0].occupancy != UNKNOWN
        if not (observed[0].occupancy[seen] != sailing.lake_map.occupancy[seen]).any():
            # The boat found nothing the map does not show: its path is the map's own route.
            self.get_logger().info(f'the boat has sailed but found nothing /map does not show '
                                   f'({int(seen.sum())} cells seen): its path is this plan')
            return False
        self.get_logger().info('the boat has sailed and sensed already: planning what is '
                               'left from where it is')
        return self._plan_remainder(RemainderRequest(observed[0].occupancy, counts,
                                                     self.boat_xy, time.perf_counter()),
                                    always=True)

    def _wait_for_a_sailing_boat(self):
        """
        Before this node's first path, wait a moment for a boat that is already sailing.

        Its latched visit counts and observations, and its pose, take a moment to arrive after
        a restart; without them the planner would send a boat that has sailed half the lake
        back to the start.  Only the first plan waits: up to ``BOAT_DISCOVERY_WAIT_S`` for a
        boat to be discovered at all, then, while one is, up to ``BOAT_STATE_WAIT_S`` in all.
        A boat that has not sailed answers at once: it publishes zero counts on each new grid.
        """
        if self._waited_for_boat:
            return
        self._waited_for_boat = True
        began = time.monotonic()
        while self.count_publishers('coverage/visit_counts') == 0:
            if self._stopping:
                return
            if time.monotonic() - began > BOAT_DISCOVERY_WAIT_S:
                self.get_logger().info(
                    f'no boat publishes /coverage/visit_counts (waited '
                    f'{BOAT_DISCOVERY_WAIT_S:g} s): planning from the start')
                return
            time.sleep(0.05)
        deadline = began + BOAT_STATE_WAIT_S
        while time.monotonic() < deadline and not self._stopping and (
                self.visit_counts is None or self.visit_counts.any() and (
                    self.boat_xy is None or self.observed is None)):
            time.sleep(0.05)
        if self.visit_counts is None and not self._stopping:
            self.get_logger().info(
                f'a boat publishes /coverage/visit_counts but none came in '
                f'{BOAT_STATE_WAIT_S:g} s: planning the whole lake')

    def _plan_remainder(self, request, always=False):
        """
        Plan the unswept water again from the boat, when its observation asks for it.

        ``always`` plans it even when the observation changes nothing left to sail.  Returns
        whether a path was published.
        """
        sailing = self.sailing
        plan = sailing.request
        # A boat stopped before land says what it saw again every few seconds: the same
        # question on the same path gets the same answer, so it is answered once.
        # Compared in place, not copied: on a large lake the counts are hundreds of MB.  The
        # arrays are the messages' own, never changed after they came.
        if not always and self._unanswered is not None and \
                self._unanswered[0] is sailing and self._unanswered[2] == request.boat_xy and \
                np.array_equal(self._unanswered[1], request.observed) and \
                np.array_equal(self._unanswered[3], request.visit_counts):
            return False
        self._unanswered = (sailing, request.observed, request.boat_xy, request.visit_counts)
        try:
            remainder = remainder_for_observation(
                sailing.lake_map, request.observed, sailing.lane_angle_deg, sailing.lane_shift,
                sailing.boat, sailing.cells, request.visit_counts, request.boat_xy,
                plan.planner, plan.connectivity or get_planner(plan.planner).default_connectivity,
                always, sailing.lanes_along_x, sailing.path_points, sailing.lane_worth)
        except LakeCoverageError as error:
            self.get_logger().error(f'cannot replan the rest: {error}; keeping the path')
            return False
        if remainder.cells is None:
            return False
        self._unanswered = None
        grid_map = sailing.grid_map
        stamp = self.get_clock().now().to_msg()
        mode = plan.path_mode
        if mode == 'sailed':
            try:
                smoothed = remainder.smoothed(plan.model, plan.shore_pass)
            except LakeCoverageError as error:
                self.get_logger().error(f'cannot sail the rest: {error}; keeping the path')
                return False
            if plan.shore_pass:
                self.get_logger().info(
                    f'the rest sails right round {smoothed.shore_loops} shores (shore_pass): '
                    'those the boat has not met yet')
            path = poses_to_path(smoothed.poses, plan.frame_id, stamp)
            path_points = _sailed_points(mode, smoothed)
        else:
            path_points = None
            path = route_to_path(remainder.cells, grid_map, plan.frame_id, stamp, mode)
        if self._pending is not None and isinstance(self._pending, PlanRequest):
            return False
        self._published_ns = self.get_clock().now().nanoseconds
        self.path_publisher.publish(path)
        self.sailing = sailing._replace(cells=remainder.cells, path_points=path_points)
        unreachable_y, unreachable_x = np.nonzero(remainder.unreachable)
        self.unreachable_publisher.publish(visited_grid_cells(
            np.column_stack([unreachable_x, unreachable_y]), grid_map, plan.frame_id, stamp))
        area = len(unreachable_x) * grid_map.resolution ** 2
        self.get_logger().info(
            f'replanned the rest ({remainder.reason}) from cell {remainder.start} in '
            f'{time.perf_counter() - request.received:.3f} s: {len(remainder.cells)} route '
            f'cells ({len(path.poses)} poses, path_mode {mode}); unreachable water '
            f'{len(unreachable_x)} cells, {area:.1f} m2')
        return True

    def destroy_node(self):
        """Stop the worker (abandoning any plan in progress), then destroy the node."""
        with self._wake:
            self._stopping = True
            self._cancel.set()
            self._wake.notify()
        self._worker.join(timeout=10.0)
        super().destroy_node()


class PlanRequest(NamedTuple):
    """What one plan needs, taken from the node at the moment it was asked for."""

    lake_map: object
    geo: object
    frame_id: str
    planner: str
    connectivity: object
    start_x: float
    start_y: float
    path_mode: str
    boat: BoatGeometry
    model: BoatModel
    lane_angle_deg: float
    shore_pass: bool = False


class RemainderRequest(NamedTuple):
    """An observation to replan the rest of the path for, with the boat's state then."""

    observed: object
    visit_counts: object
    boat_xy: tuple
    received: float
    #: Plan the rest even when the observation changes nothing left to sail.
    always: bool = False


class Sailing(NamedTuple):
    """The plan being sailed: what a replan of its rest needs."""

    lake_map: object
    lane_angle_deg: float
    lane_shift: int
    boat: BoatGeometry
    cells: object
    grid_map: object
    request: PlanRequest
    #: The plan was made along the lanes' grid (``SailedPlan.along_lanes``): so is a replan.
    lanes_along_x: bool = False
    #: (N, 2) map-frame metres of the path published, when it keeps the clearance along its
    #: whole length (path_mode sailed); each observation checks the part ahead of the boat.
    path_points: object = None
    #: The price of a lane the plan was made with (``SailedPlan.lane_worth``): so is a replan's.
    lane_worth: object = None


def _sailed_points(path_mode, sailed):
    """Return the (N, 2) points of ``sailed``'s poses if they are the path published, else None."""
    return np.asarray(sailed.poses)[:, :2].copy() if path_mode == 'sailed' else None


def main(args=None):
    """Run the planner node."""
    exit_with(run_node(Planner, args))


if __name__ == '__main__':
    main()

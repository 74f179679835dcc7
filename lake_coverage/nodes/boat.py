"""
boat: a simulated boat that sails ``/coverage_path`` and reports what it covered.

It counts its visits on the grid the path was planned on: the planner's ``/coverage_grid``
(cells of the tool width) once one has arrived, else the water of ``/map``.  It publishes its
pose, the cells it visited, their visit counts, its progress and its repetition rate, and logs
one summary line when the path is done.  A new path replaces the old one at once (sailed from
its first pose); visit counts carry on, since they are what the boat really did.  They start
afresh only when the grid changes, and the current path is then sailed again on the new grid.

By default (``steer: true``) the boat is the kinematic boat of ``lake_coverage.steering``:
limited by ``speed_mps``, ``turn_radius_m`` and ``yaw_rate_dps``, in a steady current
(``current_x_mps``, ``current_y_mps``), keeping its hull (``hull_width_m``) off the land of
``/map``, counting visits from its tool's footprint.  It also publishes ``/boat/odom`` and its
cross-track error.  Steer the sailed path (the planner's ``path_mode: sailed``): its poses carry
the headings and pivots the boat follows.  With ``steer: false`` it is the seed paper's point
robot, which slides along the path at ``speed_mps`` and counts the cells the polyline enters:
with the planner's ``path_mode: waypoints`` its counts are the route's own.

With ``record_path``, the boat writes a rosbag2 directory in MCAP storage: every message it
publishes, and the latched map, grid and path topics it hears (``lake_coverage.nodes.recording``).
A directory that exists is refused at start-up; a recording that fails later (a full disk) is
reported once and the boat sails on.

When ``/map_geo_reference`` places ``/map`` on the Earth, the boat also reports its position as
a GPS would, on ``/boat/fix`` (sensor_msgs/NavSatFix), with every pose.

With ``publish_clock``, the boat is the simulation's clock, as Gazebo is: it publishes boat
time on ``/clock`` (rosgraph_msgs/Clock) every tick, from the wall-clock time it started, and
stamps every message it publishes (and records) with it.  Boat time runs at ``time_scale``
while the boat is not paused, at the pace the kinematic boat really sails when the machine
cannot keep up, and stops while it is paused.  Nodes started with ``use_sim_time:=true``
follow it.

With ``use_sim_time:=true`` the boat follows another node's ``/clock`` (a simulator's, or a
recording played with its clock): each tick sails the boat time that clock advanced, so its
track keeps pace with its stamps, and it holds while that clock stands still.  The clock sets
the pace there, so ``time_scale`` must be 1.
"""

import math
import time

from geometry_msgs.msg import PoseStamped
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import LakeCoverageError
from lake_coverage.geo import parse_geo_message
from lake_coverage.lanes import navigable_on_grid_of
from lake_coverage.maps import load_map
from lake_coverage.messages import (
    lake_map_to_occupancy_grid, navsat_fix, occupancy_grid_to_lake_map, odometry,
    path_to_points, path_to_poses, pose_stamped, visit_count_grid, visited_grid_cells)
from lake_coverage.nodes.common import (
    boat_model, describe, exit_with, LakeCoverageNode, LATCHED_QOS, run_node, StartupError,
    turn_radius_refused)
from lake_coverage.nodes.recording import NodeRecording
from lake_coverage.recording import RecordingError
from lake_coverage.replanning import START_SEARCH_CELLS
from lake_coverage.sailing import LandClearance
from lake_coverage.sensing import check_same_grid, LakeSensing, longest_sensor_range_m, \
    SensorRangeError
from lake_coverage.simulation import BoatSimulation, counted_land_along, first_land_along
from lake_coverage.steering import ARRIVED_M, legs_nearer_land, SteeringBoat
from nav_msgs.msg import GridCells, OccupancyGrid, Odometry, Path
import numpy as np
from rcl_interfaces.msg import FloatingPointRange, SetParametersResult
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import NavSatFix
from std_msgs.msg import Float32, String

#: While stopped before land, the boat publishes its observation again this often, wall
#: seconds: stopped, it senses nothing new, and a planner that missed it would never replan.
ASK_AGAIN_WHILE_BLOCKED_S = 2.0
#: The boat logs its figures each time its coverage passes another this share of the reachable
#: water: a user with no RViz or Foxglove sees it is under way, and how well.
PROGRESS_LOG_STEP = 0.1
#: The kinematic boat steps for at most this share of a tick's period, so that a time_scale
#: faster than the machine steps it leaves the node time to publish and to answer (a pause,
#: a new path, a signal); its clock then runs slower than time_scale asks, and it says so.
STEERING_SHARE_OF_TICK = 0.8
#: ... and says how fast it sails once it has kept behind for this many wall seconds.
BEHIND_SAID_AFTER_S = 5.0
#: While the boat sails, it publishes /coverage/visited_cells at most this often, wall
#: seconds: a GridCells of the demo lake's 33,707 cells takes some 80 ms to build and as long
#: to serialise, more than a tick at 10 Hz.  The latched visit counts go out every tick.
VISITED_CELLS_PERIOD_S = 1.0
#: Logged when the boat is paused before it has anything to sail.
PAUSED_BEFORE_SAILING = ('paused: the boat will hold where it is, and no boat time will pass, '
                         'until paused is false')


#: The kinematic boat's parameters it takes up at once, sailing on from where it is (the
#: hull and margin wait for the next grid: the cells progress counts are laid with them).
SAILING_PARAMETERS = frozenset(('speed_mps', 'turn_radius_m', 'yaw_rate_dps', 'can_pivot',
                                'current_x_mps', 'current_y_mps'))


def same_grid(first, second):
    """Tell whether two LakeMaps have the same water cells, size, resolution and origin."""
    return (first.occupancy.shape == second.occupancy.shape
            and first.resolution == second.resolution and first.origin == second.origin
            and np.array_equal(first.water, second.water))


class Boat(LakeCoverageNode):
    """Follow the latest coverage path at ``speed_mps`` and publish coverage as it goes."""

    NODE_NAME = 'boat'

    def __init__(self):
        super().__init__(self.NODE_NAME)
        self.declare_parameter('speed_mps', 1.5, describe(
            'boat speed over the water, m/s',
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=1000.0)]))
        self.declare_parameter('rate_hz', 10.0, describe(
            'simulation and publishing rate, Hz',
            floating_point_range=[FloatingPointRange(from_value=0.5, to_value=200.0)]))
        self.declare_parameter('time_scale', 1.0, describe(
            'boat seconds per wall-clock second (a faster-than-real-time simulation); 1 under '
            'use_sim_time, where the boat sails on /clock time',
            floating_point_range=[FloatingPointRange(from_value=0.01, to_value=100000.0)]))
        self.declare_parameter('paused', False, describe(
            'true: the boat holds where it is and no boat time passes (its pose and counts are '
            'still published); false: it sails on from there'))
        self.declare_parameter('steer', True, describe(
            'true: sail as the kinematic boat (turning radius, yaw rate, current); false: slide '
            "along the path as the seed paper's point robot; read at start-up", read_only=True))
        self.declare_parameter('turn_radius_m', math.nan, describe(
            'kinematic boat: minimum turning radius, metres; NaN: half the tool width'))
        self.declare_parameter('yaw_rate_dps', 30.0, describe(
            'kinematic boat: highest turn rate, degrees per second',
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=3600.0)]))
        self.declare_parameter('can_pivot', True, describe(
            'kinematic boat: whether it can turn on the spot; false: it joins a new path on a '
            "Dubins curve, and says so where the path's pivots make it turn on the spot"))
        self.declare_parameter('hull_width_m', 0.0, describe(
            "kinematic boat: hull width, metres, kept off land; 0: /map's resolution, as the "
            "planner's; taken up on the next grid",
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0e6)]))
        self.declare_parameter('safety_margin_m', 0.0, describe(
            "with truth_map_yaml: the planner's safety_margin_m, metres; with hull_width_m it "
            'says which cells of the real lake the planner can reach, which progress counts; '
            'taken up on the next grid',
            floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0e6)]))
        for axis in ('x', 'y'):
            self.declare_parameter(f'current_{axis}_mps', 0.0, describe(
                f'kinematic boat: steady current along the map {axis} axis, m/s',
                floating_point_range=[FloatingPointRange(from_value=-100.0, to_value=100.0)]))
        self.declare_parameter('truth_map_yaml', '', describe(
            'the real lake: a Nav2 map on the grid of /map with what /map does not show; the '
            'boat senses it and never enters its land; empty: /map itself; read at start-up',
            read_only=True))
        self.declare_parameter('sensor_range_m', math.nan, describe(
            "how far the sensor sees, metres; NaN: 10 of the map's cells; at most about 117 "
            'of them (a longer range is logged and cut to that); read at start-up',
            read_only=True))
        self.declare_parameter('sensor_fov_deg', 360.0, describe(
            'sensor field of view about the heading, degrees; read at start-up', read_only=True,
            floating_point_range=[FloatingPointRange(from_value=1.0, to_value=360.0)]))
        self.declare_parameter('observed_map_rate_hz', 2.0, describe(
            'how often /coverage/observed_map is published while the sensor finds something, Hz',
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=50.0)]))
        self.declare_parameter('blocked_timeout_s', 60.0, describe(
            'wall seconds to wait at a path blocked by land before reporting that no new path '
            'came', floating_point_range=[FloatingPointRange(from_value=0.0, to_value=1.0e6)]))
        self.declare_parameter('record_path', '', describe(
            'write a rosbag2 recording (MCAP) of the run into this new directory; empty: none; '
            'read at start-up', read_only=True))
        self.declare_parameter('publish_clock', False, describe(
            'publish boat time on /clock (rosgraph_msgs/Clock), from the wall-clock time the '
            'boat started, and stamp every message with it; nodes with use_sim_time follow it; '
            'read at start-up', read_only=True))
        self.add_on_set_parameters_callback(self._check_parameters)
        self.check_parameters_at_start(self._check_parameters)
        self.add_post_set_parameters_callback(self._parameters_set)
        self.steer = self.get_parameter('steer').value
        self.publishes_clock = self.get_parameter('publish_clock').value
        if self.publishes_clock and self.get_parameter('use_sim_time').value:
            # Its ticks would wait for the clock that only its ticks publish.
            raise StartupError('publish_clock: the boat is the clock; start it without '
                               'use_sim_time (the other nodes follow it with use_sim_time)')
        # Boat time, ns since the epoch, and when (time.monotonic()) it was last advanced.
        self._boat_clock_ns = time.time_ns()
        self._clock_ticked = time.monotonic()
        # (use_sim_time, ROS time ns) at the last tick: under use_sim_time a tick sails what
        # /clock advanced since (``_followed_clock_s``).
        self._clock_seen = None
        if self.get_parameter('use_sim_time').value:
            self.get_logger().info(
                'use_sim_time: the boat sails on /clock time, at the pace /clock sets, and holds '
                'while it stands still (none has come yet if it does not move)')
        self.simulation = None
        self.frame_id = 'map'
        # The newest good grid from each topic, as (LakeMap, frame id).
        self.grids = {'map': None, 'coverage_grid': None}
        # The path being sailed, or waiting for a grid: sailed again when the grid changes.
        self.path_message = None
        self.reported = True
        self.truth = None
        if self.get_parameter('truth_map_yaml').value:
            try:
                self.truth = load_map(self.get_parameter('truth_map_yaml').value)
            except LakeCoverageError as error:
                raise StartupError(f'cannot read truth_map_yaml: {error}') from None
        range_m = self.get_parameter('sensor_range_m').value
        if not (math.isnan(range_m) or 0.0 < range_m < math.inf):
            raise StartupError(f'sensor_range_m must be a positive number of metres, or NaN '
                               f"(10 of the map's cells), got {range_m}")
        self.sensing = None
        #: (counting grid, sensing, geo reference, whether /map_geo_reference was heard, what
        #: progress counts on it): _sweepable of the last grid.
        self._sweepable_of = None
        # A path that came before /map while a truth map is to be sensed beside it.
        self._held_path = None
        self._land_along = math.inf
        # /map's LandClearance, built once per map for the check of each path's legs, as
        # (LakeMap, LandClearance), or None.
        self._map_clearance = None
        self._blocked_since = None
        self._asked_at = None
        # When the kinematic boat last said where it stopped (time.monotonic()), or None.
        self._stop_said_at = None
        self._timeout_reported = False
        # Whether the kinematic boat said that it cannot keep to this time_scale, and since
        # when (time.monotonic(), boat seconds) it has not, or None.
        self._behind_said = False
        self._behind_since = None
        self._observed_dirty = False
        self.recording = None
        if self.get_parameter('record_path').value:
            try:
                self.recording = NodeRecording(self, self.get_parameter('record_path').value,
                                               self._now_ns)
            except RecordingError as error:
                raise StartupError(str(error)) from None
        # Every message the boat publishes is recorded as it is published.
        create_publisher = self.recording.publisher if self.recording else self.create_publisher
        self.pose_publisher = create_publisher(PoseStamped, 'boat/pose', 10)
        self.cells_publisher = create_publisher(GridCells, 'coverage/visited_cells', 1)
        self.counts_publisher = create_publisher(
            OccupancyGrid, 'coverage/visit_counts', LATCHED_QOS)
        self.progress_publisher = create_publisher(Float32, 'coverage/progress', 10)
        self.repetition_publisher = create_publisher(Float32, 'coverage/repetition_rate', 10)
        self.observed_publisher = create_publisher(OccupancyGrid, 'coverage/observed_map',
                                                   LATCHED_QOS)
        if self.steer:
            self.odom_publisher = create_publisher(Odometry, 'boat/odom', 10)
            self.cross_track_publisher = create_publisher(Float32, 'boat/cross_track_error', 10)
            # Where the kinematic boat stopped short of its path's end: a planner plans the rest
            # from there, as ``lake-coverage sail --steer`` does.
            self.stopped_publisher = create_publisher(PoseStamped, 'boat/stopped', 10)
        self.create_subscription(OccupancyGrid, 'map',
                                 lambda message: self._on_grid('map', message), LATCHED_QOS)
        self.create_subscription(OccupancyGrid, 'coverage_grid',
                                 lambda message: self._on_grid('coverage_grid', message),
                                 LATCHED_QOS)
        self.create_subscription(Path, 'coverage_path', self._on_path, LATCHED_QOS)
        self.geo = None
        # Whether /map_geo_reference has said anything yet ('{}' too): till then a grid laid
        # with its shoreline is not known to be another boat's.
        self._geo_heard = False
        # The coverage grid whose centres progress counts till the reference comes, or None.
        self._centres_counted_on = None
        self.fix_publisher = create_publisher(NavSatFix, 'boat/fix', 10)
        if self.publishes_clock:
            # Reliable: rclpy's clock subscription, best effort, takes it as well.
            self.clock_publisher = create_publisher(Clock, '/clock', 10)
        self.geo_subscription = self.create_subscription(String, 'map_geo_reference',
                                                         self._on_geo, LATCHED_QOS)
        self._last_tick = None
        # Since when (time.monotonic()) this grid's boat has sailed, and how often, and how
        # far in all, it was put on a new path's first pose: its summary's totals, not a path's.
        self._sailing_since_wall = None
        self._jumps = (0, 0.0)
        self._last_grid_pose = None
        self._counts_dirty = False
        # Whether the cells visited changed since they were last published, and when that was.
        self._cells_dirty = False
        self._cells_at = None
        self.timer = self.create_timer(1.0 / self.get_parameter('rate_hz').value, self._tick)
        self.observed_timer = self.create_timer(
            1.0 / self.get_parameter('observed_map_rate_hz').value, self._publish_observed)
        self.get_logger().info('waiting for /map and /coverage_path')
        if self.get_parameter('paused').value:
            self.get_logger().info(PAUSED_BEFORE_SAILING)

    def destroy_node(self):
        """Say how far the boat got, finish the recording, if any, then destroy the node."""
        if not self.reported:
            # A path is being sailed: ``reported`` is False from its start to its end.
            self.get_logger().info(f'stopped before the end of its path: '
                                   f'{self.simulation.summary()}')
        if self.recording is not None:
            self.recording.close()
        super().destroy_node()

    def _check_parameters(self, parameters):
        for parameter in parameters:
            refused = turn_radius_refused(parameter)
            if refused is not None:
                return refused
        # The kinematic boat's model as it would be with these values: one that can neither
        # pivot nor turn is no boat, and is refused here rather than on the next grid.
        given = {parameter.name: parameter.value for parameter in parameters}

        def value(name):
            return given[name] if name in given else self.get_parameter(name).value

        if value('use_sim_time') and value('time_scale') != 1.0:
            return SetParametersResult(successful=False, reason=(
                f'time_scale {value("time_scale"):g} under use_sim_time: the boat sails on '
                '/clock time, whose pace the clock sets; give time_scale 1 (to run faster, run '
                'the clock faster, or start the boat with publish_clock:=true instead)'))
        if value('steer'):
            try:
                boat_model(value('speed_mps'), value('turn_radius_m'), value('yaw_rate_dps'),
                           can_pivot=value('can_pivot')).resolved(1.0)
            except LakeCoverageError as error:
                return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _new_simulation(self, lake_map):
        """Return the boat for a grid: the kinematic one with ``steer``, else the sliding one."""
        if not self.steer:
            return BoatSimulation(lake_map, self._sweepable(lake_map))
        land = self.sensing.truth if self.sensing is not None else self.grids['map'][0]
        hull = self._hull_width_m()
        return SteeringBoat(lake_map, land, self._kinematic_model(lake_map), lake_map.resolution,
                            hull, self._current(), keep_track=False,
                            sweepable=self._sweepable(lake_map))

    def _kinematic_model(self, lake_map):
        """Return the kinematic boat's resolved BoatModel on a grid, from the parameters."""
        speed, radius, yaw_rate, can_pivot = (self.get_parameter(name).value for name in (
            'speed_mps', 'turn_radius_m', 'yaw_rate_dps', 'can_pivot'))
        return boat_model(speed, radius, yaw_rate, can_pivot=can_pivot).resolved(
            lake_map.resolution)

    def _current(self):
        """Return the current (cx, cy) m/s of the parameters."""
        return (self.get_parameter('current_x_mps').value,
                self.get_parameter('current_y_mps').value)

    def _sail_on_as_set(self):
        """Give the sailing kinematic boat the model and current just set, and say so."""
        simulation = self.simulation
        model = self._kinematic_model(simulation.lake_map)
        simulation.change_boat(model, self._current())
        pivot = 'it can pivot' if model.can_pivot else 'it cannot pivot'
        cx, cy = simulation.current
        self.get_logger().info(
            f'the kinematic boat sails on as set: {model.speed_mps:g} m/s, turning radius '
            f'{model.turn_radius_m:g} m, yaw rate {model.yaw_rate_dps:g} deg/s, {pivot}, '
            f'current ({cx:g}, {cy:g}) m/s')
        if self.path_message is not None:
            self._warn_of_tight_turns(path_to_poses(self.path_message))

    def _parameters_set(self, parameters):
        for parameter in parameters:
            if parameter.name == 'paused' and self.simulation is None:
                self.get_logger().info(PAUSED_BEFORE_SAILING if parameter.value else
                                       'resumed: the boat sails once it has a map and a path')
            elif parameter.name == 'paused':
                x, y, _ = self.simulation.pose() or (math.nan, math.nan, 0.0)
                state = 'paused: holding' if parameter.value else 'resumed: sailing on from'
                self.get_logger().info(f'{state} ({x:.1f}, {y:.1f}) after '
                                       f'{self.simulation.time_s:.1f} s of boat time')
        if any(parameter.name == 'time_scale' for parameter in parameters):
            self._behind_said = False
        if any(parameter.name in ('time_scale', 'paused') for parameter in parameters):
            # The rate it keeps is measured afresh: a pause's wall time sails no boat time.
            self._behind_since = None
        if isinstance(self.simulation, SteeringBoat) and \
                any(parameter.name in SAILING_PARAMETERS for parameter in parameters):
            self._sail_on_as_set()
        if any(parameter.name == 'rate_hz' for parameter in parameters):
            self.destroy_timer(self.timer)
            self.timer = self.create_timer(1.0 / self.get_parameter('rate_hz').value,
                                           self._tick)
        if any(parameter.name == 'observed_map_rate_hz' for parameter in parameters):
            self.destroy_timer(self.observed_timer)
            self.observed_timer = self.create_timer(
                1.0 / self.get_parameter('observed_map_rate_hz').value, self._publish_observed)

    def _on_grid(self, topic, message):
        try:
            lake_map = occupancy_grid_to_lake_map(message)
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored {topic}: {error}')
            return
        self.grids[topic] = (lake_map, message.header.frame_id or 'map')
        held = None
        if topic == 'map':
            self._watch(lake_map)
            held, self._held_path = self._held_path, None
        lake_map, frame_id = self.grids['coverage_grid'] or self.grids['map']
        if self.simulation is not None and same_grid(self.simulation.lake_map, lake_map) \
                and frame_id == self.frame_id:
            if held is not None:
                self._on_path(held)
            return
        if self.steer and self.grids['map'] is None:
            # The kinematic boat keeps its hull off /map's land (or the truth's), not off the
            # coverage grid's coarser cells: it waits for /map when the grid comes first.
            self.get_logger().info('got /coverage_grid before /map; waiting for /map to steer')
            return
        source = 'coverage_grid' if self.grids['coverage_grid'] else 'map'
        self.get_logger().info(
            f'counting visits on /{source}: {lake_map.width} x {lake_map.height} cells of '
            f'{lake_map.resolution:g} m' + ('; visit counts start afresh'
                                            if self.simulation is not None else ''))
        # The boat model was checked as its parameters were set (_check_parameters).
        afresh = self.simulation is not None
        # Where the boat was on the last grid, if it sailed there: a boat on a new grid starts
        # on its first path's first pose, and says how far that was from here.
        self._last_grid_pose = self.simulation.pose() \
            if afresh and self._sailing_since_wall is not None else None
        self.simulation = self._new_simulation(lake_map)
        self._sailing_since_wall = None
        self._jumps = (0, 0.0)
        self.frame_id = frame_id
        # Nothing to sail on the new grid until a path starts on it; but say at once that
        # nothing is counted on it yet: a planner waits for a running boat's counts before
        # its first path, and zeros tell it this boat has not sailed.
        self._last_tick = None
        self._publish_counts(self.simulation)
        if held is None and afresh and topic == 'coverage_grid' and \
                self.path_message is not None and \
                Time.from_msg(self.path_message.header.stamp).nanoseconds < \
                Time.from_msg(message.header.stamp).nanoseconds:
            # The planner publishes a grid and the path planned on it with one stamp (a rest
            # resumed from the boat later): an older path is of an older plan, which it
            # replaces at once.  Started, it would put the boat on its first pose and count
            # what it sailed of that plan on this grid.
            self.path_message = None
            self.get_logger().info('the last path is older than the new /coverage_grid: '
                                   'waiting for the path planned on it')
        if held is not None or self.path_message is not None:
            # A path of the last grid, or one that came before the first.
            self._on_path(held if held is not None else self.path_message,
                          again=afresh and held is None)

    def _watch(self, lake_map):
        """Sense the truth (or the map itself) beside a new /map; what was seen starts afresh."""
        truth = self.truth if self.truth is not None else lake_map
        range_m = self.get_parameter('sensor_range_m').value
        if math.isnan(range_m):
            range_m = 10.0 * lake_map.resolution
        fov_deg = self.get_parameter('sensor_fov_deg').value
        try:
            check_same_grid(lake_map, truth)
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored truth_map_yaml for this /map: {error}; sensing '
                                    '/map itself')
            truth = lake_map
        try:
            self.sensing = LakeSensing(lake_map, truth, range_m, fov_deg)
        except SensorRangeError as error:
            # The range is fine on a coarser map: this /map's cells make it too long.
            range_m = longest_sensor_range_m(lake_map.resolution)
            self.get_logger().error(f'sensor_range_m: {error}; sensing within {range_m:,.1f} m '
                                    'on this /map')
            self.sensing = LakeSensing(lake_map, truth, range_m, fov_deg)
        self._observed_dirty = True
        # The path being sailed may have come first: check it against this truth now.
        self._land_along = None
        if self.simulation is not None and \
                self.simulation.lake_map.occupancy.shape == lake_map.occupancy.shape:
            self.simulation.set_sweepable(self._sweepable(self.simulation.lake_map))
        if self.truth is not None and self.sensing.truth is self.truth:
            hidden = int((lake_map.water & ~self.truth.water).sum())
            self.get_logger().info(f'sensing the truth map within {range_m:g} m: {hidden} '
                                   "cells of the map's water are land in it")

    @property
    def _has_truth(self):
        """Tell whether the boat senses a truth map other than /map."""
        return self.sensing is not None and self.sensing.truth is not self.sensing.lake_map

    def _hull_width_m(self):
        """Return the hull width, metres: ``hull_width_m``, or 0 for /map's resolution."""
        return self.get_parameter('hull_width_m').value or self.grids['map'][0].resolution

    def _sweepable(self, grid_map):
        """
        Return the cells of the real lake progress counts on a counting grid, or None.

        None without a truth.  With one, on the planner's ``/coverage_grid``: the truth's
        navigable cells on the planner's lanes, for this boat's hull and margin and the
        shoreline of ``/map_geo_reference`` (``lanes.navigable_on_grid_of``); where the grid
        is not the one those make of /map, the cells whose centre is the truth's water, said
        once per grid (and, while a node publishes ``/map_geo_reference`` but nothing has come
        from it yet, said as counted till it comes: the planner may have laid the grid with
        its shoreline).  On /map: the cells whose centre is the truth's water.
        """
        if not self._has_truth:
            return None
        planned = self.grids['coverage_grid']
        if planned is None or planned[0] is not grid_map:
            # Counting on /map, before the planner's grid: its cells are the map's.
            return self.sensing.sweepable_on(grid_map)
        lake_map, truth = self.sensing.lake_map, self.sensing.truth
        geo = self.geo if self.geo is not None and self.geo.matches(lake_map) else None
        cached = self._sweepable_of
        if cached is not None and all(kept is now for kept, now in zip(
                cached, (grid_map, self.sensing, geo, self._geo_heard))):
            return cached[4]
        if geo is not None:
            # The planner keeps the clearance from the surveyed shoreline too: so must the
            # grids laid here to match its own.
            lake_map, truth = geo.attach_shore(lake_map), geo.attach_shore(truth)
        hull = self._hull_width_m()
        margin = self.get_parameter('safety_margin_m').value
        sweepable = navigable_on_grid_of(grid_map, lake_map, truth,
                                         BoatGeometry(grid_map.resolution, hull, margin))
        if sweepable is None and not self._geo_heard and \
                self.count_publishers(self.geo_subscription.topic_name) > 0:
            # The planner may have laid its grid with the shoreline yet to come here.
            sweepable = self.sensing.sweepable_on(grid_map)
            self._centres_counted_on = grid_map
            self.get_logger().info(
                'progress counts the cells of the real lake whose centre is water until '
                "/map_geo_reference comes: the coverage grid is not this boat's without it")
        elif sweepable is None:
            sweepable = self.sensing.sweepable_on(grid_map)
            self.get_logger().warning(
                f'progress counts the cells of the real lake whose centre is water, some of '
                f'which the planner cannot reach: the coverage grid is not the one a hull of '
                f'{hull:g} m and a safety margin of {margin:g} m make of /map; give the boat '
                "the planner's hull_width_m and safety_margin_m (a parameter file's /** "
                'section gives both nodes the same, as config/params.yaml does)')
        elif self._centres_counted_on is grid_map:
            # It counted the centres while the reference was on its way: say what it counts now.
            self.get_logger().info('progress counts the cells of the real lake the planner can '
                                   'reach, now that /map_geo_reference has come')
        if self._geo_heard:
            self._centres_counted_on = None
        self._sweepable_of = (grid_map, self.sensing, geo, self._geo_heard, sweepable)
        return sweepable

    def _publish_observed(self):
        if not self._observed_dirty or self.sensing is None:
            return
        self._observed_dirty = False
        self.observed_publisher.publish(lake_map_to_occupancy_grid(
            self.sensing.observed_map(), self.frame_id, self._stamp()))

    def _on_geo(self, message):
        # A grid counted while waiting for the reference is checked again now, even with none.
        first, self._geo_heard = not self._geo_heard, True
        try:
            self.geo = parse_geo_message(message.data)
        except LakeCoverageError as error:
            self.get_logger().error(f'ignored /map_geo_reference: {error}')
            if not first:
                return
        if self.simulation is not None and self._has_truth:
            # Its shoreline is part of what the planner's grid keeps clear of.
            self.simulation.set_sweepable(self._sweepable(self.simulation.lake_map))

    def _on_path(self, message, again=False):
        """
        Start sailing a path message, or refuse it with the reason and keep the current path.

        ``again``: the last grid's path, started afresh on a new grid (``_on_grid``).  There is
        no current path to keep then: one that does not fit the new grid is dropped, and the
        boat waits for the planner's path on it.
        """
        if self.simulation is None:
            self.path_message = message
            self.get_logger().info('got a path before the map; it will start when /map arrives')
            return

        def refuse(reason):
            if again:
                self.path_message = None
                self.get_logger().warning(f'the last path does not fit the new grid: {reason}; '
                                          'waiting for a path on it')
            else:
                self.get_logger().error(f'ignored path: {reason}; keeping the current path')
        frame = message.header.frame_id or self.frame_id
        if frame != self.frame_id:
            if again:
                refuse(f'it is in frame {frame!r}, and the map in {self.frame_id!r}')
            else:
                self.get_logger().error(f'ignored path in frame {frame!r}: the map is in '
                                        f'{self.frame_id!r}; keeping the current path')
            return
        points = path_to_points(message)
        if self.simulation.is_current_path(points):
            # A restarted planner republishes the same latched path: sail on.
            self.get_logger().info('got the path being sailed again; sailing on')
            return
        if self.truth is not None and self.sensing is None:
            # The truth is sensed beside /map: a path that comes first (after /coverage_grid)
            # waits for it, so that its start is checked against the real lake.
            self._held_path = message
            self.get_logger().info('got a path before /map; it starts when /map arrives, '
                                   'checked against the truth map')
            return
        if self._has_truth and first_land_along(points[:1], self.sensing.truth) == 0.0:
            refuse('its first pose is on land the map does not show')
            return
        try:
            # The planner starts the rest of a path at the navigable cell nearest the boat:
            # sail there from where the boat is rather than jump.
            join_within_m = (START_SEARCH_CELLS + 1) * math.sqrt(2.0) * \
                self.simulation.lake_map.resolution
            if isinstance(self.simulation, SteeringBoat):
                # The steered boat follows the headings and pivots of the poses.
                poses = path_to_poses(message)
                self.simulation.start_path(poses, join_within_m)
                self._warn_of_tight_turns(poses)
                self._warn_of_legs_near_land(poses)
            else:
                self.simulation.start_path(
                    points, join_within_m=join_within_m,
                    land_map=self.sensing.truth if self._has_truth else None)
        except ValueError as error:
            refuse(str(error))
            return
        self.path_message = message
        self.reported = False
        self._progress_logged = math.floor(self.simulation.progress() / PROGRESS_LOG_STEP)
        self._blocked_since = None
        self._asked_at = None
        self._stop_said_at = None
        self._timeout_reported = False
        self._land_along = None
        self._counts_dirty = True
        self._last_tick = time.monotonic()
        if self._sailing_since_wall is None:
            self._sailing_since_wall = self._last_tick
        joined = how_it_joined(self.simulation)
        held = '; paused: it holds where it is until paused is false' \
            if self.get_parameter('paused').value else ''
        self.get_logger().info(
            f'sailing a new path of {len(message.poses)} poses{joined}{held}')
        jump_m, reason = self.simulation.jump_m, self.simulation.jump_reason
        was, self._last_grid_pose = self._last_grid_pose, None
        if was is not None:
            # A new grid's simulation has not sailed: it starts on the first pose.
            here = self.simulation.pose()
            jump_m = math.hypot(here[0] - was[0], here[1] - was[1])
            reason = 'the first path on a new grid starts afresh on its first pose, as its ' \
                'visit counts do'
        if jump_m > (ARRIVED_M if was is not None else 0.0):
            self._jumps = (self._jumps[0] + 1, self._jumps[1] + jump_m)
            self.get_logger().warning(
                f'put the boat on the first pose of the new path, {jump_m:.2f} m from where it '
                f'was: {reason}')

    def _warn_of_legs_near_land(self, poses):
        """Say so when the path itself comes nearer /map's land than the hull keeps off it."""
        lake_map = self.grids['map'][0]
        if self._map_clearance is None or self._map_clearance[0] is not lake_map:
            self._map_clearance = (lake_map, LandClearance(lake_map.water, lake_map.resolution))
        half_hull_m = self.simulation.half_hull_m
        near = legs_nearer_land(poses, lake_map, self._map_clearance[1], half_hull_m)
        if len(near) == 0:
            return
        x, y = poses[near[0], :2]
        self.get_logger().warning(
            f'this path comes nearer the land of /map than half the hull ({half_hull_m:g} m) '
            f'on {len(near)} of its {max(len(poses) - 1, 1)} legs, the first from ({x:.1f}, '
            f'{y:.1f}) m: the boat will turn off the path there, or stop. A cell route '
            '(path_mode waypoints or cells) keeps the clearance at cell centres only: plan '
            "with path_mode sailed and this boat's hull_width_m, or sail it with steer false")

    def _warn_of_tight_turns(self, poses):
        """Say so when the path turns tighter than this boat holds in its current."""
        too_tight = self.simulation.turns_too_tight(poses)
        if too_tight is None:
            return
        tightest, holdable = too_tight
        model, (cx, cy) = self.simulation.model, self.simulation.current
        current = math.hypot(cx, cy)
        holds = (f'holds turns of {holdable:.2f} m or wider (turn_radius_m '
                 f'{model.turn_radius_m:g} m in a current of {current:g} m/s)'
                 if math.isfinite(holdable) else
                 f'holds no turn in a current of {current:g} m/s, as fast as it')
        self.get_logger().warning(
            f'this path turns as tight as {tightest:.2f} m, and this boat {holds}: it will run '
            'wide of those turns, and stop where its hull would touch land. Plan with '
            f'path_mode sailed, the same turn_radius_m and current_mps {current:g}')

    def _now_ns(self):
        """Return the time the boat stamps with, ns: boat time with publish_clock, else ROS's."""
        if self.publishes_clock:
            return self._boat_clock_ns
        return self.get_clock().now().nanoseconds

    def _stamp(self):
        """Return a header stamp of ``_now_ns``."""
        return Time(nanoseconds=self._now_ns()).to_msg()

    def _advance_clock(self, now, sailed_s):
        """
        With publish_clock, advance boat time and publish it on /clock.

        ``sailed_s``: the boat seconds the boat sailed this tick, or None where it did not
        sail (no path, done or stopped): then boat time runs at time_scale.  Paused, it stops.
        """
        if not self.publishes_clock:
            return
        elapsed, self._clock_ticked = now - self._clock_ticked, now
        if not self.get_parameter('paused').value:
            if sailed_s is None:
                sailed_s = elapsed * self.get_parameter('time_scale').value
            self._boat_clock_ns += int(round(sailed_s * 1e9))
        self.clock_publisher.publish(Clock(clock=self._stamp()))

    def _followed_clock_s(self):
        """
        Return the seconds ROS time advanced since the last tick under use_sim_time, else None.

        Boat time is then /clock's.  A clock that went back (a recording played in a loop), or
        that the node has only now switched to, gives 0 for that tick.
        """
        following = self.get_parameter('use_sim_time').value
        now_ns = self.get_clock().now().nanoseconds
        last, self._clock_seen = self._clock_seen, (following, now_ns)
        if not following:
            return None
        if last is None or not last[0] or now_ns < last[1]:
            return 0.0
        return (now_ns - last[1]) / 1e9

    def _tick(self):
        simulation = self.simulation
        now = time.monotonic()
        clock_s = self._followed_clock_s()
        if simulation is None or self._last_tick is None:
            self._advance_clock(now, None)
            return
        elapsed, self._last_tick = now - self._last_tick, now
        visits_before = simulation.visits
        sailed_s = None
        if not (simulation.finished or self.get_parameter('paused').value):
            seconds = sailed_s = elapsed * self.get_parameter('time_scale').value \
                if clock_s is None else clock_s
            if isinstance(simulation, SteeringBoat):
                unable_before = len(simulation.pivots_it_cannot_make)
                self._steer_for(simulation, seconds, now)
                # What the machine could not step is not boat time either.
                sailed_s = seconds - simulation.unsailed_s
                for x, y in simulation.pivots_it_cannot_make[unable_before:]:
                    self.get_logger().warning(
                        f'turned on the spot at ({x:.1f}, {y:.1f}), a pivot of the path where '
                        'no curve fits: a boat that cannot pivot (can_pivot false) must turn '
                        'there some other way (reversing, say)')
            else:
                speed = self.get_parameter('speed_mps').value
                simulation.advance(self._unblocked_seconds(simulation, seconds, speed, now),
                                   speed)
        self._advance_clock(now, sailed_s)
        if self.sensing is not None:
            self._observed_dirty |= self.sensing.sense(*simulation.pose())
        self._counts_dirty |= simulation.visits != visits_before
        self._publish(simulation)
        if isinstance(simulation, SteeringBoat) and simulation.stopped is not None:
            self._wait_stopped(simulation, now)
        if simulation.finished and not self.reported:
            self.reported = True
            count, metres = self._jumps
            jumps = f'; put on the first pose of {count} new path{"s" * (count != 1)}, ' \
                f'{metres:.1f} m in all, not sailed' if count else ''
            self.get_logger().info(f'path done: {simulation.summary()}{jumps} '
                                   f'({now - self._sailing_since_wall:.1f} s wall clock)')
        elif not simulation.finished and not self.reported:
            step = math.floor(simulation.progress() / PROGRESS_LOG_STEP)
            if step > self._progress_logged:
                self._progress_logged = step
                self.get_logger().info(f'under way: {simulation.summary()}')

    def _steer_for(self, simulation, seconds, now):
        """
        Sail the kinematic boat ``seconds`` of boat time, or what it sails by the tick's budget.

        A step of the kinematic boat is Python arithmetic (about 0.15 ms on our machines), so a
        time_scale of a few thousand asks more boat time per tick than a tick can step.  Asked
        it all, each tick took longer than the last and asked more: the boat went silent for
        minutes.  Here it steps for at most ``STEERING_SHARE_OF_TICK`` of the tick's period,
        and the rest of that boat time is not sailed.  Once it has fallen behind for
        ``BEHIND_SAID_AFTER_S``, it says how fast it sails, once per time_scale.
        """
        period_s = 1.0 / self.get_parameter('rate_hz').value
        simulation.advance(seconds, deadline=now + STEERING_SHARE_OF_TICK * period_s)
        if simulation.unsailed_s <= 0.0:
            self._behind_since = None
            return
        if self._behind_since is None:
            self._behind_since = (now, simulation.time_s)
        since_wall_s, since_boat_s = self._behind_since
        if self._behind_said or now - since_wall_s < BEHIND_SAID_AFTER_S:
            return
        self._behind_said = True
        boat_s_per_wall_s = (simulation.time_s - since_boat_s) / (now - since_wall_s)
        if self.get_parameter('use_sim_time').value:
            pace, lag = '/clock (use_sim_time) runs', 'it sails less time than the clock passes'
        else:
            pace = f'time_scale {self.get_parameter("time_scale").value:g} is'
            lag = 'its clock runs slower than asked'
        self.get_logger().warning(
            f'{pace} faster than this machine steps the kinematic boat: it sails about '
            f'{boat_s_per_wall_s:,.0f} boat seconds per wall-clock second (stepping '
            f'{STEERING_SHARE_OF_TICK:.0%} of each tick), so {lag}; every figure is of the '
            'boat time it sailed')

    def _wait_stopped(self, simulation, now):
        """
        Say where the stopped kinematic boat is, every ``ASK_AGAIN_WHILE_BLOCKED_S``.

        Again while it waits: a planner that missed it (restarting, say) answers then.  What it
        saw goes first, so that the rest is planned with it.  Once ``blocked_timeout_s`` has
        passed with no path it could take, it says so, once, as the sliding boat does.
        """
        if self._blocked_since is None:
            self._blocked_since = now
        elif self._waited_too_long(now):
            x, y, _ = simulation.pose()
            self.get_logger().error(
                f'no new path it could take came within blocked_timeout_s; still stopped at '
                f'({x:.1f}, {y:.1f}) m, keeping the visit counts')
        if self._stop_said_at is None or now - self._stop_said_at >= ASK_AGAIN_WHILE_BLOCKED_S:
            self._stop_said_at = now
            self._publish_observed()
            self.stopped_publisher.publish(pose_stamped(
                *simulation.pose(), self.frame_id, self._stamp()))

    def _waited_too_long(self, now):
        """Tell, once a stop, that ``blocked_timeout_s`` has passed since the boat stopped."""
        if self._timeout_reported or \
                now - self._blocked_since <= self.get_parameter('blocked_timeout_s').value:
            return False
        self._timeout_reported = True
        return True

    def _unblocked_seconds(self, simulation, seconds, speed, now):
        """
        Return how much of ``seconds`` the sliding boat may sail before the truth's land.

        It stops half a cell short of the first land the path enters, or of the first cell of
        land it would count (``simulation.counted_land_along``), says so once, and says again
        once ``blocked_timeout_s`` has passed with no new path.  While stopped it publishes its
        observation again every ``ASK_AGAIN_WHILE_BLOCKED_S``.
        """
        if self._land_along is None:
            # Where the path first runs into the truth's land, or counts a cell of it: once
            # per path and truth.
            self._land_along = counted_land_along(
                simulation.path_points, simulation.lake_map, self.sensing.truth) \
                if self._has_truth else math.inf
        if math.isinf(self._land_along):
            return seconds
        room = self._land_along - 0.5 * self.sensing.lake_map.resolution - simulation.along_m
        if seconds * speed <= room:
            return seconds
        if self._asked_at is None or now - self._asked_at >= ASK_AGAIN_WHILE_BLOCKED_S:
            # A boat stopped here senses nothing new: say what it saw again, in case the
            # planner missed it (a planner restarting, or one that had no pose of it yet).
            self._asked_at = now
            self._observed_dirty = True
        if self._blocked_since is None:
            self._blocked_since = now
            x, y, _ = simulation.pose()
            self.get_logger().warning(
                f'the path runs into land the map does not show, '
                f'{self._land_along - simulation.along_m:.1f} m ahead; stopped at '
                f'({x:.1f}, {y:.1f}) m, waiting for a new path (at most '
                f'{self.get_parameter("blocked_timeout_s").value:g} s)')
        elif self._waited_too_long(now):
            self.get_logger().error('no new path came within blocked_timeout_s; still '
                                    'stopped before the land, keeping the visit counts')
        return max(0.0, room) / speed

    def _publish(self, simulation):
        stamp = self._stamp()
        x, y, yaw = simulation.pose()
        self.pose_publisher.publish(pose_stamped(x, y, yaw, self.frame_id, stamp))
        geo, land = self.geo, self.grids['map']
        if geo is not None and land is not None and geo.matches(land[0]):
            (longitude, latitude), = geo.reference.to_lonlat([[x, y]])
            self.fix_publisher.publish(navsat_fix(latitude, longitude, 'base_link', stamp))
        self.progress_publisher.publish(Float32(data=simulation.progress()))
        self.repetition_publisher.publish(Float32(data=simulation.repetition_rate()))
        if isinstance(simulation, SteeringBoat):
            moving = not (simulation.finished or self.get_parameter('paused').value)
            self.odom_publisher.publish(odometry(
                x, y, yaw, simulation.velocity if moving else (0.0, 0.0),
                simulation.yaw_rate if moving else 0.0, self.frame_id, stamp))
            self.cross_track_publisher.publish(Float32(data=float(simulation.cross_track_m)))
        if self._counts_dirty:
            self._publish_counts(simulation)
        else:
            # Cells held back by their period, sent once it has passed.
            self._publish_cells(simulation)

    def _publish_counts(self, simulation):
        """
        Publish the visit counts, latched, and the cells visited, on the counting grid.

        The cells go out at most every ``VISITED_CELLS_PERIOD_S`` while the boat sails, and at
        once on a new grid and when its path is done or stopped.
        """
        self._counts_dirty = False
        stamp = self._stamp()
        lake_map = simulation.lake_map
        self.counts_publisher.publish(visit_count_grid(
            simulation.visit_counts, lake_map, self.frame_id, stamp))
        self._cells_dirty = True
        self._publish_cells(simulation)

    def _publish_cells(self, simulation):
        """Publish the cells visited, if any changed, when their period has passed."""
        now = time.monotonic()
        sailing = not (simulation.finished or self._last_tick is None)
        if not self._cells_dirty or (sailing and self._cells_at is not None
                                     and now - self._cells_at < VISITED_CELLS_PERIOD_S):
            return
        self._cells_dirty, self._cells_at = False, now
        self.cells_publisher.publish(visited_grid_cells(
            simulation.visited_cells(), simulation.lake_map, self.frame_id,
            self._stamp()))


def how_it_joined(boat):
    """
    Return how ``boat`` joined the path it was given last, for the log ('' if it did not).

    ``boat`` is a simulation.BoatSimulation or a steering.SteeringBoat just after its
    ``start_path``: its ``leg_m`` (the way it joined by, metres, or None), ``leg_curved``,
    ``leg_retraced``, ``leg_round_land``, ``joined_along_m`` and ``joined_behind``.
    """
    leg_m, along_m, behind = boat.leg_m, boat.joined_along_m, boat.joined_behind
    curved = getattr(boat, 'leg_curved', False)
    way = 'a curved way round the land' if curved and boat.leg_round_land else \
        'a Dubins curve' if curved else \
        'its last path backwards' if boat.leg_retraced else \
        'straight legs round the land' if boat.leg_round_land else \
        'a straight leg'
    joined = f', joined by {way} of {leg_m:.1f} m from where the boat is' if leg_m else ''
    if along_m > 0:
        why = 'it starts on the way the boat came, which it leaves out' if behind else \
            'no clear way reaches its first pose'
        return f'{joined}, {along_m:.1f} m along it ({why})' if joined else \
            f', joined {along_m:.1f} m along it: {why}'
    if behind:
        return f'{joined}, back to its first pose on the way the boat came'
    return joined


def main(args=None):
    """Run the boat node."""
    exit_with(run_node(Boat, args))


if __name__ == '__main__':
    main()

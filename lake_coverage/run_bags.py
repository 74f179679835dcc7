"""
Recordings of a run as rosbag2 directories: written by ``plan --bag``, read back by ``replay``.

A run is what the three nodes publish: the map, the coverage grid and the path, then the boat's
pose, progress, repetition rate and visit counts as it sails.  ``record_planned_run`` writes the
same topics for a run without nodes, from the route and a simulated boat (the sliding one),
``record_steered_run`` with the kinematic boat and its odometry; ``record_sail`` for a
``lake-coverage sail``, and ``SteeredSailRecording`` for a ``sail --steer`` as it
sails.  ``sailed_picture``
draws what a boat sailed from a run's last messages; ``make demo`` draws it live and
``replay_picture`` draws it from a recording, so that the two pictures are the same.

Messages are those of ``lake_coverage.messages``, serialized by rclpy: the bytes a node
publishes.  No ROS graph is needed.
"""

import time

from builtin_interfaces.msg import Time
from lake_coverage.geometry import points_to_cells
from lake_coverage.messages import (
    lake_map_to_occupancy_grid, message_class, message_type_name, occupancy_grid_to_lake_map,
    odometry, path_to_points, pose_stamped, poses_to_path, route_to_path, visit_count_grid)
from lake_coverage.recording import BagRecorder, read_bag, RecordingError
from lake_coverage.render import draw_route
from lake_coverage.simulation import BoatSimulation
import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float32

#: The topics a picture of the run is drawn from.
PICTURE_TOPICS = ('/map', '/coverage_grid', '/coverage_path', '/coverage/visit_counts',
                  '/coverage/progress', '/coverage/repetition_rate')
#: The latched topics of a run: a recording offers them to late subscribers on replay.
LATCHED_TOPICS = ('/map', '/coverage_grid', '/coverage_path', '/coverage/visit_counts',
                  '/coverage/observed_map')
#: The simulated boat's pose rate, Hz of boat time, and the most poses a recording holds.
POSE_RATE_HZ = 1.0
MAX_POSES = 20000
#: Visit-count snapshots in a recording, besides the last: each is a whole grid.
VISIT_COUNT_SNAPSHOTS = 100


def _stamp(time_ns):
    return Time(sec=time_ns // 1_000_000_000, nanosec=time_ns % 1_000_000_000)


def _message_writer(recorder):
    """Return write(topic, message, time_ns): a message serialized into ``recorder``."""
    def write(topic, message, time_ns):
        recorder.write(topic, message_type_name(type(message)), serialize_message(message),
                       time_ns, latched=topic in LATCHED_TOPICS)
    return write


def _begin_run(path, lake_map, grid_map, path_at, frame_id, on_failure):
    """
    Start a recording of a run with its ``/map``, ``/coverage_grid`` and ``/coverage_path``.

    :param path_at: ``path_at(stamp)``: the run's nav_msgs/Path, stamped.
    :returns: ``(recorder, write, start_ns, path_message)``: the BagRecorder, its
        ``_message_writer``, the run's start time (ns since the epoch) and the Path written.
    :raises RecordingError: when ``path`` exists.
    """
    recorder = BagRecorder(path, on_failure)
    start_ns = time.time_ns()
    write = _message_writer(recorder)
    stamp = _stamp(start_ns)
    write('/map', lake_map_to_occupancy_grid(lake_map, frame_id, stamp), start_ns)
    write('/coverage_grid', lake_map_to_occupancy_grid(grid_map, frame_id, stamp), start_ns)
    path_message = path_at(stamp)
    write('/coverage_path', path_message, start_ns)
    return recorder, write, start_ns, path_message


def record_planned_run(path, map_frame_map, route, speed_mps, frame_id='map', on_failure=None,
                       poses=None):
    """
    Write the run of a planned route to a new rosbag2 directory ``path``; return its counts.

    The path is published as the planner node does, and sailed by the sliding boat of
    ``lake_coverage.simulation`` at ``speed_mps`` from now on: its pose, progress and
    repetition rate every ``1 / POSE_RATE_HZ`` boat seconds (at most ``MAX_POSES`` poses), its
    visit counts ``VISIT_COUNT_SNAPSHOTS`` times and at the end.

    :param poses: float array (N, 3), map-frame x, y (metres) and yaw (radians): the sailed
        path, as the planner publishes it by default (``path_mode: sailed``); None publishes
        the route's waypoints (``path_mode: waypoints``).
    :raises RecordingError: when ``path`` exists.
    """
    grid_map = route.grid.lake_map

    def path_at(stamp):
        if poses is None:
            return route_to_path(route.cells, grid_map, frame_id, stamp, 'waypoints')
        return poses_to_path(np.asarray(poses), frame_id, stamp)

    recorder, write, start_ns, path_message = _begin_run(path, map_frame_map, grid_map, path_at,
                                                         frame_id, on_failure)
    boat = BoatSimulation(grid_map)
    points = path_to_points(path_message)
    boat.start_path(points)
    length = float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0
    duration = length / speed_mps
    step = max(1.0 / POSE_RATE_HZ, duration / MAX_POSES)
    snapshot_every = max(step, duration / VISIT_COUNT_SNAPSHOTS)
    boat_seconds, next_snapshot = 0.0, 0.0
    while True:
        time_ns = start_ns + int(round(boat_seconds * 1e9))
        stamp = _stamp(time_ns)
        write('/boat/pose', pose_stamped(*boat.pose(), frame_id, stamp), time_ns)
        write('/coverage/progress', Float32(data=boat.progress()), time_ns)
        write('/coverage/repetition_rate', Float32(data=boat.repetition_rate()), time_ns)
        if boat.finished or boat_seconds >= next_snapshot:
            next_snapshot += snapshot_every
            write('/coverage/visit_counts',
                  visit_count_grid(boat.visit_counts, grid_map, frame_id, stamp), time_ns)
        if boat.finished or not recorder.recording:
            break
        boat.advance(step, speed_mps)
        boat_seconds += step
    recorder.close()
    return recorder


class _BoatSamples:
    """
    The kinematic boat's messages in a recording, stamped with the run's start plus boat time.

    A sample is its ``/boat/pose``, ``/boat/odom``, ``/boat/cross_track_error``,
    ``/coverage/progress`` and ``/coverage/repetition_rate``, and its visit counts when
    ``snapshot_every_s`` of boat time has passed since the last (and once it is done).  The
    caller takes one every ``every_s``: one per ``1 / POSE_RATE_HZ`` boat seconds, or fewer on
    a run whose estimated time holds more than ``MAX_POSES / 2`` of them.
    """

    def __init__(self, write, start_ns, grid_map, frame_id, estimate_s):
        self.write, self.start_ns = write, start_ns
        self.grid_map, self.frame_id = grid_map, frame_id
        self.every_s = max(1.0 / POSE_RATE_HZ, 2.0 * estimate_s / MAX_POSES)
        self.snapshot_every_s = max(self.every_s, estimate_s / VISIT_COUNT_SNAPSHOTS)
        self._next_snapshot_s = 0.0
        #: The boat time of the last sample, seconds (None before the first).
        self.sampled_s = None

    def time_of(self, boat):
        """Return ``(time_ns, stamp)`` of the boat's present."""
        time_ns = self.start_ns + int(round(boat.time_s * 1e9))
        return time_ns, _stamp(time_ns)

    def sample(self, boat):
        """Write one sample of ``boat`` (a steering.SteeringBoat)."""
        write, frame_id = self.write, self.frame_id
        time_ns, stamp = self.time_of(boat)
        self.sampled_s = boat.time_s
        x, y, yaw = boat.pose()
        moving = not boat.finished
        write('/boat/pose', pose_stamped(x, y, yaw, frame_id, stamp), time_ns)
        write('/boat/odom', odometry(x, y, yaw, boat.velocity if moving else (0.0, 0.0),
                                     boat.yaw_rate if moving else 0.0, frame_id, stamp),
              time_ns)
        write('/boat/cross_track_error', Float32(data=float(boat.cross_track_m)), time_ns)
        write('/coverage/progress', Float32(data=boat.progress()), time_ns)
        write('/coverage/repetition_rate', Float32(data=boat.repetition_rate()), time_ns)
        if boat.finished or boat.time_s >= self._next_snapshot_s:
            self._next_snapshot_s = boat.time_s + self.snapshot_every_s
            self.counts(boat)

    def counts(self, boat):
        """Write the boat's visit counts."""
        time_ns, stamp = self.time_of(boat)
        self.write('/coverage/visit_counts', visit_count_grid(
            boat.visit_counts, self.grid_map, self.frame_id, stamp), time_ns)


def record_steered_run(path, map_frame_map, route, sailed, current=(0.0, 0.0), frame_id='map',
                       on_failure=None):
    """
    Steer a sailed path with the kinematic boat into a new rosbag2 directory; return its report.

    The run the nodes make by default (``path_mode: sailed``, ``steer: true``) without them:
    ``/map``, ``/coverage_grid`` and ``/coverage_path`` (the sailed path), then the boat of
    ``steering.steer`` as it sails: a sample (``_BoatSamples``) every ``1 / POSE_RATE_HZ``
    boat seconds, or less often on a path whose estimated time is more than
    ``MAX_POSES / 2`` of them; its visit counts ``VISIT_COUNT_SNAPSHOTS`` times over the
    estimated time; and a sample when it is done.

    :param map_frame_map: the LakeMap as loaded: the land the hull keeps clear of.
    :param sailed: the ``sailing.SailedPath`` of ``route``.
    :param current: (cx, cy), m/s over the ground.
    :returns: ``(recorder, report)``: the closed BagRecorder, and the ``SteeringReport`` of
        the run recorded, as ``steering.steer`` returns it.
    :raises RecordingError: when ``path`` exists.
    :raises PlanningInputError: for a current that is not two finite numbers (before
        anything is written).
    """
    from lake_coverage.steering import checked_current, steer
    current = checked_current(current)
    grid_map = route.grid.lake_map
    recorder, write, start_ns, _ = _begin_run(
        path, map_frame_map, grid_map, lambda stamp: poses_to_path(sailed.poses, frame_id, stamp),
        frame_id, on_failure)
    samples = _BoatSamples(write, start_ns, grid_map, frame_id, sailed.estimated_time_s)
    report = steer(route, map_frame_map, sailed, current, samples.sample, samples.every_s)
    recorder.close()
    return recorder, report


class SteeredSailRecording:
    """
    A ``lake-coverage sail --steer`` recorded into a new rosbag2 directory as it sails.

    The ``observer`` of ``steered_sail.steer_with_replanning``.

    What the nodes publish on such a run: ``/map`` (the map the boat was given),
    ``/coverage_grid``, and ``/coverage_path`` for the first path and each rest as the planner
    publishes it; the boat's samples (``_BoatSamples``: every ``1 / POSE_RATE_HZ`` boat
    seconds, or less often on a long sail); ``/boat/stopped`` where it stopped short of its
    path; and ``/coverage/observed_map`` with each rest (a rest follows something seen) and
    at the end, with the last sample and visit counts.  Call ``close`` after the sail.

    The directory is made when the boat takes its first path, so that a sail refused before
    it (a start on the truth's land, say) leaves nothing behind.

    :param sample_every_s: how often ``sailed`` is called, boat seconds (the loop's
        ``LOOK_EVERY_S``).
    """

    def __init__(self, path, lake_map, sample_every_s, frame_id='map', on_failure=None):
        self.directory, self.on_failure = path, on_failure
        self.lake_map, self.frame_id = lake_map, frame_id
        self._sample_every_s = sample_every_s
        self.recorder = self._write = None
        self._samples, self._calls, self._was_stopped = None, 0, None
        # A sample every this many calls of ``sailed``: set by ``begin``.
        self._sample_every_calls = None

    def begin(self, boat, poses, estimate_s):
        """
        Write the map, the counting grid and the first path, at the sail's start.

        :raises RecordingError: when the directory exists.
        """
        frame_id = self.frame_id
        self.recorder, self._write, start_ns, _ = _begin_run(
            self.directory, self.lake_map, boat.grid,
            lambda stamp: poses_to_path(poses, frame_id, stamp), frame_id, self.on_failure)
        self._samples = _BoatSamples(self._write, start_ns, boat.grid, frame_id, estimate_s)
        self._sample_every_calls = max(1, round(self._samples.every_s / self._sample_every_s))

    def path(self, boat, poses, sensing):
        """Write a rest the boat takes, and what it had seen that the rest was planned on."""
        time_ns, stamp = self._samples.time_of(boat)
        self._observed(sensing, stamp, time_ns)
        self._write('/coverage_path', poses_to_path(poses, self.frame_id, stamp), time_ns)

    def sailed(self, boat):
        """Write a sample of the boat, after a look's interval of boat time, when one is due."""
        if boat.stopped is not None and boat.stopped != self._was_stopped:
            time_ns, stamp = self._samples.time_of(boat)
            self._write('/boat/stopped', pose_stamped(*boat.pose(), self.frame_id, stamp),
                        time_ns)
        self._was_stopped = boat.stopped
        if self._calls % self._sample_every_calls == 0:
            self._samples.sample(boat)
        self._calls += 1

    def end(self, boat, sensing):
        """Write the last sample and visit counts, and what was seen, once the sail ends."""
        if self._samples.sampled_s != boat.time_s:
            self._samples.sample(boat)
        if not boat.finished:
            # Out of time: a sample of a boat not done writes no counts of its own.
            self._samples.counts(boat)
        time_ns, stamp = self._samples.time_of(boat)
        self._observed(sensing, stamp, time_ns)

    def close(self):
        """Finish the recording; return its BagRecorder (None if no path was taken)."""
        if self.recorder is not None:
            self.recorder.close()
        return self.recorder

    def _observed(self, sensing, stamp, time_ns):
        self._write('/coverage/observed_map', lake_map_to_occupancy_grid(
            sensing.observed_map(), self.frame_id, stamp), time_ns)


def last_messages(path, topics=PICTURE_TOPICS):
    """
    Return ``(latest, counts)``: a recording's last messages and its messages per topic.

    ``latest`` maps each of ``topics`` to its last message, decoded (rclpy types).

    :raises RecordingError: when ``path`` is not a finished rosbag2 recording.
    """
    latest_data, counts = {}, {}
    for topic, kind, data, _time_ns in read_bag(path):
        counts[topic] = counts.get(topic, 0) + 1
        if topic in topics:
            latest_data[topic] = (kind, data)
    latest = {}
    for topic, (kind, data) in latest_data.items():
        try:
            latest[topic] = deserialize_message(data, message_class(kind))
        except (ValueError, RuntimeError) as error:
            raise RecordingError(f'cannot decode the last {topic} ({kind}) of {path}: '
                                 f'{error}') from error
    return latest, counts


def sailed_picture(latest, png):
    """
    Draw what the boat sailed into ``png`` from a run's last messages; return the title.

    ``latest`` maps topics to their last messages (rclpy types): ``/map`` and
    ``/coverage_path`` are needed; ``/coverage_grid`` (the grid the boat counts on) replaces
    ``/map`` when present; ``/coverage/visit_counts``, ``/coverage/progress`` and
    ``/coverage/repetition_rate`` are drawn and named when present.

    :raises RecordingError: naming a missing topic.
    """
    for topic in ('/map', '/coverage_path'):
        if topic not in latest:
            raise RecordingError(f'no {topic} message: a picture of a run needs the map and '
                                 'the path')
    grid = occupancy_grid_to_lake_map(latest.get('/coverage_grid') or latest['/map'])
    points = path_to_points(latest['/coverage_path'])
    counts = None
    if '/coverage/visit_counts' in latest:
        counts_map = occupancy_grid_to_lake_map(latest['/coverage/visit_counts'])
        if counts_map.occupancy.shape == grid.occupancy.shape:
            counts = counts_map.occupancy.astype(np.int64).clip(min=0)
    length = float(np.hypot(*np.diff(points, axis=0).T).sum()) if len(points) > 1 else 0.0
    facts = []
    if '/coverage/progress' in latest:
        facts.append(f'coverage {latest["/coverage/progress"].data:.1%}')
    if '/coverage/repetition_rate' in latest:
        facts.append(f'repetition {latest["/coverage/repetition_rate"].data:.1%}')
    title = (f'what the boat sailed: {", ".join(facts) or "no visit counts"}\n'
             f'{length:.0f} m, {len(points)} poses')
    draw_route(grid, points_to_cells(points, grid), png, title, counts=counts)
    return title


def replay_picture(path, png):
    """
    Draw the picture of a recorded run into ``png``; return ``(title, counts)``.

    :raises RecordingError: when ``path`` is not a finished recording, or lacks the map or
        the path.
    """
    latest, counts = last_messages(path)
    try:
        return sailed_picture(latest, png), counts
    except RecordingError as error:
        raise RecordingError(f'{path}: {error}') from None


def record_sail(path, lake_map, result, speed_mps, frame_id='map', on_failure=None):
    """
    Write a ``lake-coverage sail`` as a new rosbag2 directory ``path``; return the recorder.

    ``/map`` (the map the boat was given), ``/coverage_grid`` and ``/coverage_path`` (the track
    the boat sailed, as the path: a sail has many routes), then the boat along its track, one
    pose per ``1 / POSE_RATE_HZ`` boat seconds (at most ``MAX_POSES``), and at the end its
    visit counts, progress, repetition rate and ``/coverage/observed_map``.  Boat time is
    distance over ``speed_mps``.

    :raises RecordingError: when ``path`` exists.
    """
    grid_map = result.grid.lake_map
    track = result.track
    recorder, write, start_ns, _ = _begin_run(
        path, lake_map, grid_map, lambda stamp: poses_to_path(track, frame_id, stamp), frame_id,
        on_failure)
    lengths = np.hypot(*np.diff(track[:, :2], axis=0).T) if len(track) > 1 else np.zeros(0)
    seconds = np.concatenate([[0.0], np.cumsum(lengths)]) / speed_mps
    step = max(1.0 / POSE_RATE_HZ, float(seconds[-1]) / MAX_POSES)
    picked = np.unique(np.searchsorted(seconds, np.arange(0.0, seconds[-1] + step, step)))
    picked = np.unique(np.append(picked[picked < len(track)], len(track) - 1))
    for index in picked.tolist():
        time_ns = start_ns + int(round(seconds[index] * 1e9))
        write('/boat/pose', pose_stamped(*track[index], frame_id, _stamp(time_ns)), time_ns)
    end_ns = start_ns + int(round(seconds[-1] * 1e9))
    stamp = _stamp(end_ns)
    write('/coverage/visit_counts', visit_count_grid(result.visit_counts, grid_map, frame_id,
                                                     stamp), end_ns)
    write('/coverage/progress', Float32(data=result.coverage), end_ns)
    write('/coverage/repetition_rate', Float32(data=result.repetition_rate), end_ns)
    write('/coverage/observed_map', lake_map_to_occupancy_grid(
        result.sensing.observed_map(), frame_id, stamp), end_ns)
    recorder.close()
    return recorder

"""The sail loop with sailed paths and the kinematic boat: lake_coverage.steered_sail."""

import json
import math
from pathlib import Path
import re
import subprocess
import sys

from conftest import example_count, record_reliability
from hypothesis import given, HealthCheck, settings, strategies as st
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import map_to_grid
from lake_coverage.maps import FREE, LakeMap, OCCUPIED, save_map
from lake_coverage.obstacles import add_obstacles
from lake_coverage.preparation import default_start
from lake_coverage.sailing import LandClearance
from lake_coverage.steered_sail import JOIN_KINDS, steer_with_replanning
from lake_coverage.synthetic import generate_lake
from mcap_ros2.reader import read_ros2_messages
import numpy as np
import pytest

COMMAND = Path(sys.executable).parent / 'lake-coverage'


def clearance_of(track, truth):
    """Return the exact least distance of a map-frame track's polyline to the truth's land."""
    land = LandClearance(truth.water, truth.resolution, truth.shore)
    local = map_to_grid(track[:, :2], truth.origin)
    return float(land.segment_distances(local[:-1], local[1:]).min())


def jumps_in(track, most_m):
    """Return the steps of a track longer than ``most_m``: where the boat was put, not sailed."""
    steps = np.hypot(*np.diff(track[:, :2], axis=0).T)
    return steps[steps > most_m]


def pond_with_a_rock():
    """Return a 30 m x 16 m pond, and its truth: with a 2 m x 2 m rock the map does not show."""
    occupancy = np.full((18, 32), OCCUPIED, dtype=np.int8)
    occupancy[1:17, 1:31] = FREE
    lake = LakeMap(occupancy, 1.0, (0.0, 0.0, 0.0))
    truth = LakeMap(occupancy.copy(), 1.0, (0.0, 0.0, 0.0))
    truth.occupancy[8:10, 14:16] = OCCUPIED
    return lake, truth


def test_a_rock_the_map_does_not_show_is_seen_sailed_round_and_never_touched():
    lake, truth = pond_with_a_rock()
    boat, model = BoatGeometry(2.0, 1.0, 0.5), BoatModel(turn_radius_m=1.0)
    result = steer_with_replanning(lake, truth, 4.0, boat=boat, model=model, lane_angle_deg=0.0)
    assert result.ended == 'the path is done' and result.stops == [] and result.jumps_m == []
    assert result.obstacle_cells_found == 4 and result.water_cells_found == 0
    assert len(result.replans) >= 1
    assert all(replan.reason.startswith('land') for replan in result.replans)
    # The hull (0.5 m each side) never touched the rock or the shore, measured exactly along
    # the whole track, and the track is one continuous line: no step is longer than one the
    # boat makes at cruise speed (a tenth of the tool width).
    assert result.lowest_clearance_m == pytest.approx(clearance_of(result.track, truth))
    assert result.lowest_clearance_m >= 0.5
    assert len(jumps_in(result.track, 0.2 + 1e-9)) == 0
    # Round the rock the tool still swept nearly all the pond (98.6 % when written), and its
    # footprint passed over every cell's centre.
    assert result.coverage == 1.0 and result.swept_coverage > 0.98
    assert result.swept_m2 <= result.sweepable_m2
    assert result.length_m == pytest.approx(
        float(np.hypot(*np.diff(result.track[:, :2], axis=0).T).sum()), rel=1e-9)
    assert result.time_s >= result.length_m / model.speed_mps


def test_without_the_rock_the_steered_sail_is_the_path_sailed_once():
    lake, _ = pond_with_a_rock()
    result = steer_with_replanning(lake, lake, 4.0, boat=BoatGeometry(2.0, 1.0, 0.5),
                                   model=BoatModel(turn_radius_m=1.0), lane_angle_deg=0.0)
    assert result.ended == 'the path is done' and result.replans == []
    assert result.obstacle_cells_found == 0 and result.coverage == 1.0
    # The default boat model (radius half the tool), with auto lanes.
    default = steer_with_replanning(lake, lake, 4.0, boat=BoatGeometry(2.0, 1.0, 0.5))
    assert default.ended == 'the path is done' and default.planning['lane_angle_deg'] == 0.0


def test_a_steered_sail_refuses_a_start_on_the_truths_land_and_a_bad_current():
    lake, truth = pond_with_a_rock()
    with pytest.raises(PlanningInputError, match='in the truth map: the boat cannot set off'):
        steer_with_replanning(lake, truth, 4.0, start=(14, 8), boat=BoatGeometry(2.0, 1.0, 0.5),
                              lane_angle_deg=0.0)
    with pytest.raises(PlanningInputError, match='the current must be two finite numbers'):
        steer_with_replanning(lake, truth, 4.0, current=(math.nan, 0.0), lane_angle_deg=0.0)
    for lag in (-1.0, math.inf, 'soon'):
        expected = re.escape(f'replan_lag_s must be a finite number of seconds of at least 0, '
                             f'got {lag!r}')
        with pytest.raises(PlanningInputError, match=expected):
            steer_with_replanning(lake, truth, 4.0, lane_angle_deg=0.0, replan_lag_s=lag)


def test_a_boat_that_sails_on_while_each_rest_is_planned_sails_to_every_rest():
    # As the boat node's at a high time_scale: each rest starts where the boat was 15 s
    # before.  It joins each on the way it came, or sails round land to its first pose;
    # before the way round it was put on 5 first poses here, 40.55 m in all, and its track
    # jumped (tools/join_lag.py --lag 15 --lakes 3 4).
    lake = generate_lake(60, 44, 3)
    truth, _ = add_obstacles(lake, 8, 3.0, 4, default_start(lake.water))
    result = steer_with_replanning(lake, truth, 10 * lake.resolution, replan_lag_s=15.0)
    assert result.ended == 'the path is done' and len(result.replans) >= 10
    assert result.jumps_m == [] and result.coverage == 1.0
    # The lag is sailed: rests begin behind the boat (with no lag it joins every one at its
    # first pose), and it reaches some round land; it leaves out no path it did not sail.
    joins = result.joins
    assert joins['on_the_way_it_came'] >= 1 and joins['round_land'] >= 1
    assert (joins['further_along'], joins['further_along_m'], joins['put_on']) == (0, 0.0, 0)
    assert sum(joins[kind] for kind in JOIN_KINDS) == len(result.replans)
    assert result.report()['joins'] == joins
    # One track, a step (a tenth of the tool) at a time, never nearer land than half the hull.
    assert np.hypot(*np.diff(result.track[:, :2], axis=0).T).max() <= 0.1 + 1e-9
    assert result.lowest_clearance_m >= result.half_hull_m - 1e-9


@settings(max_examples=example_count(6), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(24, 40), st.integers(24, 40), st.integers(0, 10 ** 6), st.integers(1, 6),
       st.sampled_from([(1.0, 1.0, 0.25), (2.0, 1.0, 0.5), (2.0, 2.0, 0.5)]),
       st.sampled_from([0.0, 0.5, 1.0]), st.booleans(), st.sampled_from([4.0, 8.0]))
def test_a_steered_sail_never_brings_the_hull_onto_the_truths_land(
        width, height, seed, count, widths, radius_tools, can_pivot, sensor_range):
    tool, hull, margin = widths
    lake = generate_lake(width, height, seed)
    truth, _ = add_obstacles(lake, count, 3.0, seed)
    model = BoatModel(turn_radius_m=radius_tools * tool, can_pivot=can_pivot or radius_tools == 0)
    record_reliability('random steered sails among unseen obstacles (hypothesis)', 1,
                       "the hull off the truth's land along the whole track, or refused with "
                       'a reason')
    try:
        result = steer_with_replanning(lake, truth, sensor_range, boat=BoatGeometry(
            tool, hull, margin), model=model, lane_angle_deg=0.0)
    except PlanningInputError as error:
        # An obstacle on the default start, or no water for this boat.
        assert 'cannot set off' in str(error) or 'water' in str(error), str(error)
        return
    # Whatever the sail met, the hull kept off the truth's land along the whole track.
    assert clearance_of(result.track, truth) >= hull / 2.0 - 1e-9
    # The track is continuous but where the boat was put on a rest it could not join.
    assert len(jumps_in(result.track, 0.1 * tool * 1.0 + 1e-6)) <= len(result.jumps_m)
    assert result.ended == 'the path is done' or result.ended.startswith('it stopped')
    assert 0.0 <= result.swept_m2 <= result.sweepable_m2 + 1e-6


def pond_sail_arguments(tmp_path):
    """Write the pond with a rock and its truth into ``tmp_path``; return a ``sail`` of them."""
    lake, truth = pond_with_a_rock()
    save_map(lake, tmp_path / 'lake.yaml')
    save_map(truth, tmp_path / 'truth.yaml')
    return lake, [str(COMMAND), 'sail', str(tmp_path / 'lake.yaml'), '--truth',
                  str(tmp_path / 'truth.yaml'), '--lane-angle', '0', '--tool-width', '2',
                  '--hull-width', '1', '--safety-margin', '0.5', '--turn-radius', '1',
                  '--sensor-range', '4']


def test_sail_steer_bag_records_the_sail_as_the_nodes_publish_it(tmp_path):
    lake, arguments = pond_sail_arguments(tmp_path)
    arguments.append('--steer')
    bag = tmp_path / 'bag'
    sailed = subprocess.run(arguments + ['--json', str(tmp_path / 'sail.json'), '--bag',
                                         str(bag)], capture_output=True, text=True, timeout=300)
    assert sailed.returncode == 0, sailed.stderr
    document = json.loads((tmp_path / 'sail.json').read_text())
    metrics = document['metrics']
    assert metrics['ended'] == 'the path is done' and metrics['replans'] >= 1
    messages = list(read_ros2_messages(str(bag / 'bag.mcap')))
    by_topic = {}
    for message in messages:
        by_topic.setdefault(message.channel.topic, []).append(message)
    assert f'recorded {len(messages)} messages on {len(by_topic)} topics to {bag}' in \
        sailed.stdout
    assert set(by_topic) == {'/map', '/coverage_grid', '/coverage_path', '/boat/pose',
                             '/boat/odom', '/boat/cross_track_error', '/coverage/progress',
                             '/coverage/repetition_rate', '/coverage/visit_counts',
                             '/coverage/observed_map'}
    # The first path and each rest, as the planner publishes them; what was seen with each
    # rest and at the end.
    assert len(by_topic['/coverage_path']) == metrics['replans'] + 1
    assert len(by_topic['/coverage/observed_map']) == metrics['replans'] + 1
    observed = np.array(by_topic['/coverage/observed_map'][-1].ros_msg.data).reshape(18, 32)
    assert ((observed == OCCUPIED) & lake.water).sum() == metrics['obstacle_cells_found'] == 4
    # The boat's samples: one a second of boat time, from the first pose to the track's end.
    samples = [by_topic[topic] for topic in ('/boat/pose', '/boat/odom',
                                             '/boat/cross_track_error', '/coverage/progress',
                                             '/coverage/repetition_rate')]
    assert len({len(sample) for sample in samples}) == 1
    stamps = np.array([m.log_time_ns for m in samples[0]]) / 1e9
    assert all(np.array_equal(stamps * 1e9, [m.log_time_ns for m in sample])
               for sample in samples)
    # Each a look's two half seconds apart, less the part of a step (0.133 s) owed to the next.
    gaps = np.diff(stamps[:-1])
    assert np.all((gaps > 1.0 - 0.14) & (gaps < 1.0 + 0.14)), gaps
    assert stamps[-1] - stamps[0] == pytest.approx(metrics['time_s'], abs=1e-3)
    track = np.array(document['track']['points'])
    first, last = samples[0][0].ros_msg.pose.position, samples[0][-1].ros_msg.pose.position
    assert (first.x, first.y) == pytest.approx(tuple(track[0, :2]))
    assert (last.x, last.y) == pytest.approx(tuple(track[-1, :2]))
    assert samples[4][-1].ros_msg.data == pytest.approx(metrics['repetition_rate'], abs=1e-6)
    # Progress counts the truth's cells the boat can reach, as the report's coverage does.
    assert samples[3][-1].ros_msg.data == pytest.approx(metrics['coverage'], abs=1e-6) == 1.0
    assert max(abs(m.ros_msg.data) for m in samples[2]) <= metrics['max_cross_track_m'] + 1e-4
    # The last visit counts are the sail's (-1 off the water of the counting grid).
    recorded = np.array(by_topic['/coverage/visit_counts'][-1].ros_msg.data)
    reported = np.array(document['visit_counts']['data'])
    water = recorded >= 0
    assert water.sum() > 50 and np.array_equal(recorded[water], reported[water])
    assert not reported[~water].any() and (recorded[~water] == -1).all()

    # A sail refused before the boat sets off leaves no recording behind.
    refused = subprocess.run(arguments + ['--start', '14', '8', '--bag', str(tmp_path / 'no')],
                             capture_output=True, text=True, timeout=120)
    assert refused.returncode == 2 and 'in the truth map' in refused.stderr, refused.stderr
    assert not (tmp_path / 'no').exists()


def test_sail_steer_on_the_command_line(tmp_path):
    _, arguments = pond_sail_arguments(tmp_path)
    sailed = subprocess.run(arguments + ['--steer', '--json', str(tmp_path / 'sail.json'),
                                         '--png', str(tmp_path / 'sail.png')],
                            capture_output=True, text=True, timeout=300)
    assert sailed.returncode == 0, sailed.stderr
    assert sailed.stdout.startswith('ended          the path is done\n')
    assert '(the hull needs 0.5 m)' in sailed.stdout
    assert '4 obstacle cells, 0 water cells where the map had land' in sailed.stdout
    document = json.loads((tmp_path / 'sail.json').read_text())
    assert document['steer'] is True and document['metrics']['ended'] == 'the path is done'
    points = np.array(document['track']['points'])
    assert points.shape[1] == 3 and len(document['replans']) == document['metrics']['replans']
    # A boat that waits for each plan takes each rest at its first pose, and says so.
    replans = document['metrics']['replans']
    assert document['metrics']['joins'] == {
        'first_pose': replans, 'on_the_way_it_came': 0, 'round_land': 0, 'further_along': 0,
        'put_on': 0, 'further_along_m': 0.0}
    assert f'\njoins          {replans} at their first pose\n' in sailed.stdout
    # The visit counts on the 2 m coverage grid: every cell covered, repeats as reported.
    counts = np.array(document['visit_counts']['data'])
    assert document['visit_counts']['cell_m'] == 2.0
    assert len(counts) == document['visit_counts']['width'] * document['visit_counts']['height']
    distinct = int((counts > 0).sum())
    assert (counts.sum() - distinct) / distinct == \
        pytest.approx(document['metrics']['repetition_rate'], abs=1e-6)
    assert (tmp_path / 'sail.png').stat().st_size > 10000
    # What the sail of the route's cells cannot do is refused, not dropped.
    refused = subprocess.run(arguments + ['--current', '0', '0.3'], capture_output=True,
                             text=True, timeout=120)
    assert refused.returncode == 2
    assert refused.stderr == 'lake-coverage: error: --current does nothing with sail: it ' \
        "sails the route's cells, not a sailed path (add --steer)\n"
    refused = subprocess.run(arguments + ['--replan-lag', '6'], capture_output=True,
                             text=True, timeout=120)
    assert refused.returncode == 2
    assert refused.stderr == 'lake-coverage: error: --replan-lag does nothing with sail: it ' \
        "sails the route's cells, not a sailed path (add --steer)\n"
    for lag in ('-1', 'nan', 'inf'):
        refused = subprocess.run(arguments + ['--steer', '--replan-lag', lag],
                                 capture_output=True, text=True, timeout=120)
        assert refused.returncode == 2
        assert refused.stderr == 'lake-coverage: error: --replan-lag must be a finite number ' \
            f'of seconds of at least 0, got {float(lag):g}\n'
    # A boat that sails on while each rest is planned, as the boat node's does: said so, and
    # every rest still taken one way or another, none jumped to on this pond.
    lagged = subprocess.run(arguments + ['--steer', '--replan-lag', '3', '--json',
                                         str(tmp_path / 'lagged.json')],
                            capture_output=True, text=True, timeout=300)
    assert lagged.returncode == 0, lagged.stderr
    document = json.loads((tmp_path / 'lagged.json').read_text())
    metrics = document['metrics']
    assert document['replan_lag_s'] == 3.0 and metrics['ended'] == 'the path is done'
    assert metrics['replans'] >= 1 and metrics['jumps_m'] == []
    joins = metrics['joins']
    assert sum(joins[kind] for kind in ('first_pose', 'on_the_way_it_came', 'round_land',
                                        'further_along', 'put_on')) == metrics['replans']
    assert f"replans        {metrics['replans']}, median latency " in lagged.stdout
    assert '(the boat sails on 3 s of boat time before it takes each)\n' in lagged.stdout

"""``make demo`` as a user runs it, and its recording read back by mcap-ros2-support."""

import importlib.util
import math
import os
from pathlib import Path
import re
import subprocess
import sys

from conftest import REPOSITORY
from lake_coverage.boat_model import BoatModel
from lake_coverage.geometry import points_to_cells
from lake_coverage.maps import LakeMap
from lake_coverage.messages import path_to_poses
from lake_coverage.steering import SteeringBoat
from mcap_ros2.reader import read_ros2_messages
import numpy as np
from PIL import Image
import pytest
from ros_harness import claim_domain_id

pytestmark = pytest.mark.ros

COMMAND = Path(sys.executable).parent / 'lake-coverage'


def lake_map_of(grid):
    """Return the LakeMap of an OccupancyGrid as mcap-ros2-support decodes it (data a list)."""
    info, orientation = grid.info, grid.info.origin.orientation
    yaw = 2.0 * math.atan2(orientation.z, orientation.w)
    return LakeMap(np.array(grid.data, dtype=np.int8).reshape(info.height, info.width),
                   info.resolution, (info.origin.position.x, info.origin.position.y, yaw))


def test_the_demo_covers_the_lake_records_the_run_and_replays_its_picture(tmp_path):
    domain_id, domain_lock = claim_domain_id()
    # The boat is asked to sail the path in 5 s of wall clock, not the 30 s a user watches
    # (faster than this machine steps the kinematic boat: it says so and takes longer).
    environment = dict(os.environ, OUT=str(tmp_path), FOXGLOVE_PORT='0',
                       DEMO_ROS_DOMAIN_ID=str(domain_id), DEMO_SAIL_SECONDS='5',
                       ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', PYTHONUNBUFFERED='1')
    with domain_lock:
        demo = subprocess.run([sys.executable, str(REPOSITORY / 'tools' / 'demo.py')],
                              capture_output=True, text=True, timeout=300, env=environment)
    assert demo.returncode == 0, demo.stdout + demo.stderr
    assert re.search(r'live view: open ws://127\.0\.0\.1:\d+ in Foxglove', demo.stdout)
    assert 'stopped: foxglove exit 0, map_server exit 0, planner exit 0, boat exit 0' in \
        demo.stdout

    # What the boat says it published and heard, topic by topic, against what the bag holds.
    boat_log = (tmp_path / 'demo_boat.log').read_text()
    said = re.search(r'recorded (\d+) messages on (\d+) topics to \S+ \(recorded/published or '
                     r'heard: (.*)\)', boat_log)
    assert said, boat_log
    offered = {}
    for item in said.group(3).split(', '):
        topic, counts = item.split(' ')
        recorded, published = map(int, counts.split('/'))
        assert recorded == published, item
        offered[topic] = published
    bag = tmp_path / 'demo_bag'
    assert sorted(p.name for p in bag.iterdir()) == ['demo_bag.mcap', 'metadata.yaml']
    messages = list(read_ros2_messages(str(bag / 'demo_bag.mcap')))
    topics = [m.channel.topic for m in messages]
    assert {topic: topics.count(topic) for topic in set(topics)} == offered
    assert {'/map', '/coverage_grid', '/coverage_path', '/boat/pose', '/coverage/progress',
            '/coverage/repetition_rate', '/coverage/visit_counts'} <= set(offered)
    assert int(said.group(1)) == len(messages) and int(said.group(2)) == len(offered)

    # The last visit counts are the boat's final counts: those of the default (kinematic) boat
    # steering the recorded path to its end on the recorded grid, off the recorded map's land.
    last = {m.channel.topic: m.ros_msg for m in messages}
    grid = lake_map_of(last['/coverage_grid'])
    boat = SteeringBoat(grid, lake_map_of(last['/map']), BoatModel(1.5).resolved(grid.resolution),
                        grid.resolution, grid.resolution, (0.0, 0.0), keep_track=False)
    boat.start_path(path_to_poses(last['/coverage_path']))
    assert boat.advance(math.inf) and boat.stopped is None
    counts = np.array(last['/coverage/visit_counts'].data, dtype=np.int64).reshape(
        grid.height, grid.width)
    assert np.array_equal(counts, np.where(grid.water, np.minimum(boat.visit_counts, 100), -1))
    assert last['/coverage/progress'].data == pytest.approx(boat.progress(), abs=1e-6)
    assert boat.progress() >= 0.995
    done = re.search(r'path done: coverage (\d+\.\d)% .* in ([\d.]+) s of boat time.* '
                     r'\(([\d.]+) s wall clock\)', boat_log)
    assert done.groups()[:2] == (f'{100 * boat.progress():.1f}', f'{boat.time_s:.1f}'), done
    # The visited cells go out at most once a second while it sails (each is tens of
    # milliseconds of work on this lake), and at once for each empty grid (/map's, then
    # /coverage_grid's) and at the end; the last are all it visited, as the counts say.
    assert 2 <= offered['/coverage/visited_cells'] <= float(done.group(3)) + 4
    visited = points_to_cells(np.array([[cell.x, cell.y] for cell in
                                        last['/coverage/visited_cells'].cells]), grid)
    assert sorted(map(tuple, visited.tolist())) == sorted(
        (int(x), int(y)) for y, x in np.argwhere(counts > 0))

    replayed = tmp_path / 'replayed.png'
    replay = subprocess.run([str(COMMAND), 'replay', str(bag), '--png', str(replayed)],
                            capture_output=True, text=True, timeout=120)
    assert replay.returncode == 0, replay.stderr
    live = np.asarray(Image.open(tmp_path / 'demo_lake_sailed.png'))
    assert np.array_equal(np.asarray(Image.open(replayed)), live)


def demo_module():
    """Return tools/demo.py as a module (it starts nothing on import)."""
    spec = importlib.util.spec_from_file_location('demo', REPOSITORY / 'tools' / 'demo.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize('text, seconds', [(None, 30.0), ('', 30.0), ('5', 5.0), ('0.5', 0.5)])
def test_the_sail_time_is_30_s_unless_set(monkeypatch, text, seconds):
    if text is None:
        monkeypatch.delenv('DEMO_SAIL_SECONDS', raising=False)
    else:
        monkeypatch.setenv('DEMO_SAIL_SECONDS', text)
    assert demo_module().sail_seconds() == seconds


@pytest.mark.parametrize('text', ['soon', '0', '-3', 'inf', 'nan'])
def test_a_bad_sail_time_is_one_line_that_says_what_was_wrong(monkeypatch, text):
    monkeypatch.setenv('DEMO_SAIL_SECONDS', text)
    with pytest.raises(SystemExit) as stopped:
        demo_module().sail_seconds()
    assert str(stopped.value) == (f'demo: DEMO_SAIL_SECONDS is {text!r}; it must be a positive '
                                  'number of seconds')

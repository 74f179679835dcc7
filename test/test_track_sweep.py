"""tools/track_sweep.py on recordings written here: its figures, and a bag of two maps refused."""

from pathlib import Path
import sys

from builtin_interfaces.msg import Time
from lake_coverage.maps import LakeMap
from lake_coverage.messages import lake_map_to_occupancy_grid, odometry
from lake_coverage.recording import BagRecorder
import numpy as np
import pytest
from rclpy.serialization import serialize_message
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'tools'))
import track_sweep  # noqa: E402, I100  (a script of tools/, not a module of the package)

STAMP = Time(sec=1, nanosec=0)


def _lake(width=8, height=5):
    """Water 6 x 3 cells of 1 m inside a border of land."""
    occupancy = np.full((height, width), 100, dtype=np.int8)
    occupancy[1:height - 1, 1:width - 1] = 0
    return LakeMap(occupancy, 1.0)


def _record(path, maps):
    """Record a coverage grid, ``maps`` on /map, and a track along the middle row."""
    recorder = BagRecorder(path)
    grid = lake_map_to_occupancy_grid(_lake(), 'map', STAMP)
    recorder.write('/coverage_grid', 'nav_msgs/msg/OccupancyGrid', serialize_message(grid), 0,
                   latched=True)
    for index, lake in enumerate(maps):
        message = lake_map_to_occupancy_grid(lake, 'map', STAMP)
        recorder.write('/map', 'nav_msgs/msg/OccupancyGrid', serialize_message(message),
                       index * 1_000_000_000, latched=True)
    for index, x in enumerate(np.arange(1.5, 6.51, 0.5)):
        message = odometry(float(x), 2.5, 0.0, (1.5, 0.0), 0.0, 'map', Time(sec=10 + index))
        recorder.write('/boat/odom', 'nav_msgs/msg/Odometry', serialize_message(message),
                       (5 + index) * 1_000_000_000)
    recorder.close()
    return path


def test_the_track_sweeps_its_swath_and_keeps_its_least_distance_from_land(tmp_path, capsys):
    bag = _record(tmp_path / 'bag', [_lake()])
    track_sweep.main(str(bag))
    printed = capsys.readouterr().out
    # 11 poses over 10 s; from x 1.5 to 6.5 the tool sweeps 5 of the 18 water cells' m2; the
    # track's ends are 0.5 m from the land at x 1 and x 7.
    assert '11 poses stamped over 10.0 s' in printed
    assert 'swept 27.78% (5.0 of 18.0 m2, tool 1 m)' in printed
    assert 'lowest clearance of the track 0.500 m from the land of the recorded /map' in printed


def test_a_recording_of_two_maps_is_refused_unless_the_map_comes_from_a_file(tmp_path, capsys):
    other = LakeMap(np.zeros((5, 8), dtype=np.int8), 1.0)
    bag = _record(tmp_path / 'bag', [_lake(), other, _lake()])
    with pytest.raises(SystemExit, match=r'2 different /map messages \(8 x 5 cells of 1 m, '
                                         r'first 0.0 s into the recording; 8 x 5 cells of 1 m, '
                                         r'first 1.0 s into the recording\); the recording '
                                         r'caught another graph.s messages: record on a ROS '
                                         r'domain of its own, or pass --map YAML'):
        track_sweep.main(str(bag))
    # The map file: the lake of the first map, whose land is 0.5 m from the track's ends.
    (tmp_path / 'lake.pgm').write_bytes(b'P5\n8 5\n255\n' + bytes(
        np.where(_lake().occupancy[::-1] == 0, 254, 0).astype(np.uint8)))
    (tmp_path / 'lake.yaml').write_text(yaml.safe_dump({
        'image': 'lake.pgm', 'resolution': 1.0, 'origin': [0.0, 0.0, 0.0], 'negate': 0,
        'occupied_thresh': 0.65, 'free_thresh': 0.196}))
    track_sweep.main(str(bag), str(tmp_path / 'lake.yaml'))
    printed = capsys.readouterr().out
    assert f'lowest clearance of the track 0.500 m from the land of {tmp_path}/lake.yaml' \
        in printed


def test_a_recording_that_did_not_finish_is_one_error_naming_it(tmp_path):
    # A boat killed before it closed its recording leaves the MCAP file but no metadata.yaml.
    (tmp_path / 'run').mkdir()
    (tmp_path / 'run' / 'run.mcap').write_bytes(b'')
    with pytest.raises(SystemExit, match=f'^{tmp_path}/run has no metadata.yaml: not a rosbag2 '
                                         'recording, or one that did not finish$'):
        track_sweep.main(str(tmp_path / 'run'))

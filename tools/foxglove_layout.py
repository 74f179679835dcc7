"""
Write ``config/lake_coverage.foxglove.json``, the Foxglove layout of the live view.

The layout is built with the Foxglove SDK's own layout classes (``foxglove.layouts``), so that
its JSON is the schema Foxglove reads rather than one copied by hand:

- a 3D panel, seen from above in the ``map`` frame: the map, the coverage grid, what the
  boat's sensor found, the visit counts, the path, the boat's pose and odometry;
- two plots: coverage progress, and the repetition rate with the cross-track error.

``python tools/foxglove_layout.py`` rewrites the file; ``test_foxglove_layout`` checks that the
file is what this script writes.
"""

import json
from pathlib import Path
import sys

import foxglove.layouts as fl

LAYOUT = Path(__file__).resolve().parents[1] / 'config' / 'lake_coverage.foxglove.json'

#: The topics the 3D panel draws, in the order they are listed.
SCENE_TOPICS = ('/map', '/coverage_grid', '/coverage/observed_map', '/coverage/visit_counts',
                '/coverage_path', '/boat/pose', '/boat/odom')
#: The plotted message paths, by panel title.
PLOTS = {'coverage progress': ('/coverage/progress.data',),
         'repetition rate and cross-track error': ('/coverage/repetition_rate.data',
                                                   '/boat/cross_track_error.data')}


def scene():
    """Return the 3D panel: the lake from above, in the map frame."""
    topics = {
        '/map': fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=True, color_mode='map', alpha=1.0, draw_behind=True),
        # The coverage grid is the map at the tool's width: hidden until asked for.
        '/coverage_grid': fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=False, color_mode='map', alpha=0.5),
        # What the boat's sensor has seen: obstacles found, over the map.
        '/coverage/observed_map': fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=True, color_mode='custom', min_color='#00000000', max_color='#d62728ff',
            unknown_color='#00000000', invalid_color='#00000000', alpha=0.9),
        # Visit counts run from 0 (water not yet visited) to a few; -1 is off the water.
        '/coverage/visit_counts': fl.BaseRendererRosOccupancyGridTopicSettings(
            visible=True, color_mode='custom', min_color='#1e90ff33', max_color='#ff3030ff',
            unknown_color='#00000000', invalid_color='#00000000', alpha=0.8),
        '/coverage_path': fl.BaseRendererPosesTopicSettings(
            visible=True, type='line', line_width=0.4, gradient=('#e08000ff', '#e08000ff')),
        '/boat/pose': fl.BaseRendererPoseTopicSettings(
            visible=True, type='arrow', arrow_scale=(4.0, 1.0, 1.0), color='#10a010ff'),
        '/boat/odom': fl.BaseRendererPoseTopicSettings(
            visible=False, type='arrow', arrow_scale=(4.0, 1.0, 1.0), color='#a01090ff'),
    }
    assert tuple(topics) == SCENE_TOPICS
    return fl.ThreeDeePanel(title='lake', config=fl.ThreeDeeConfig(
        follow_tf='map', follow_mode='follow-none', topics=topics,
        camera_state=fl.ThreeDeeCameraState(perspective=False, distance=600.0,
                                            target_offset=(320.0, 220.0, 0.0))))


def plot(title, paths):
    """Return a plot of message paths against time."""
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=path, enabled=True) for path in paths],
        show_legend=True, min_y_value=0.0))


def layout():
    """Return the live view's layout."""
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=2, content=scene()),
        fl.SplitItem(proportion=1, content=fl.SplitContainer(direction='column', items=[
            fl.SplitItem(content=plot(title, paths)) for title, paths in PLOTS.items()])),
    ]))


def layout_json():
    """Return the layout file's text: the SDK's JSON, indented."""
    return json.dumps(json.loads(layout().to_json()), indent=2) + '\n'


def main():
    """Write the layout file."""
    LAYOUT.write_text(layout_json())
    print(f'wrote {LAYOUT}')
    return 0


if __name__ == '__main__':
    sys.exit(main())

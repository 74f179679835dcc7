"""
What the planner node's check of the path ahead costs each observation, on benchmark lakes.

With ``path_mode: sailed`` the planner checks, on an observation that nothing else replans for,
whether the sailed path ahead of the boat comes nearer the known land than the clearance
(``replanning.path_ahead_nears_land``).  This plans each lake as ``plan`` does (the default
boat, ``--lane-angle auto``), puts the boat halfway along its path, and times one check beside
the rest of one ``remainder_for_observation`` of an observation that changes nothing.

    .venv/bin/python tools/path_ahead_cost.py [LAKE ...]
"""

import argparse
import time

from lake_coverage.benchmark import suite
from lake_coverage.replanning import path_ahead_nears_land, remainder_for_observation
from lake_coverage.sailed_plan import plan_and_sail
import numpy as np


def main():
    """Print, for each lake, the path's poses and the seconds of the check and of the rest."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('lakes', nargs='*', default=['ragged-2000'],
                        help='benchmark lakes (default: ragged-2000, the largest)')
    arguments = parser.parse_args()
    builders = dict(suite())
    unknown = [name for name in arguments.lakes if name not in builders]
    if unknown:
        parser.error(f'no such benchmark lake: {", ".join(unknown)}; the lakes are '
                     f'{", ".join(builders)}')
    for name in arguments.lakes:
        lake = builders[name]()
        plan = plan_and_sail(lake, None, 'cell_boustrophedon', lambda grid_map: None)
        points = plan.sailed.poses[:, :2]
        boat_xy = tuple(points[len(points) // 2])
        began = time.perf_counter()
        near = path_ahead_nears_land(points, boat_xy, plan.lanes_map, plan.route.grid.boat)
        check_s = time.perf_counter() - began
        nothing_seen = np.full(lake.occupancy.shape, -1, dtype=np.int8)
        began = time.perf_counter()
        remainder_for_observation(lake, nothing_seen, plan.angle_deg, plan.shift_cells, None,
                                  plan.route.cells, None, boat_xy, 'cell_boustrophedon', 8)
        rest_s = time.perf_counter() - began
        print(f'{name}: {len(points):,} poses; the check {check_s:.3f} s (the path ahead '
              f'{"nears" if near else "keeps clear of"} land); the rest of '
              f'remainder_for_observation {rest_s:.3f} s')


if __name__ == '__main__':
    main()

"""
What a curved way round land costs a boat that cannot pivot, and how often one is found.

``curved_way.curved_way`` runs in the boat node's callback when a kinematic boat that cannot
pivot joins a rest its Dubins curve does not reach (``SteeringBoat.curved_way_between``, which
this calls).  This times, for the default boat (radius 0.5 m, hull 1 m, 1 m cells):

- the worst case: a goal walled in by rocks on a 60 x 44 m lake, so that the search expands
  every pose it may (``MOST_EXPANDED``) and finds nothing, ``--runs`` times;
- random ways on a 16 x 10 m lake with up to 12 random rocks, between two random poses whose
  hull keeps clear of land: how many are found, and the slowest.

    .venv/bin/python tools/curved_way_cost.py [--runs 4] [--ways 200] [--seed 1]
"""

import argparse
import math
import random
import time

from lake_coverage.boat_model import BoatModel
from lake_coverage.curved_way import MOST_EXPANDED
from lake_coverage.steering import SteeringBoat
from lake_coverage.synthetic import walled_lake

RADIUS_M, HULL_M, TOOL_M = 0.5, 1.0, 1.0


def timed_search(lake, begin, end, limit_m):
    """Return (the way or None, seconds) of the default boat's search on ``lake``."""
    boat = SteeringBoat(lake, lake, BoatModel(1.5, RADIUS_M, 30.0, can_pivot=False), TOOL_M,
                        HULL_M, (0.0, 0.0))
    began = time.perf_counter()
    way = boat.curved_way_between(begin, end, limit_m)
    return way, time.perf_counter() - began


def main():
    """Print the worst case's times, then the random ways' share found and slowest."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--runs', type=int, default=4, help='runs of the worst case')
    parser.add_argument('--ways', type=int, default=200, help='random ways drawn')
    parser.add_argument('--seed', type=int, default=1, help='seed of the random ways')
    arguments = parser.parse_args()
    ring = [(x, y) for x in range(20, 27) for y in (10, 16)] + \
        [(x, y) for y in range(10, 17) for x in (20, 26)]
    walled = walled_lake(60, 44, ring)
    seconds = []
    for _ in range(arguments.runs):
        way, spent = timed_search(walled, (5.5, 13.5, 0.0), (24.0, 14.0, 0.0), 40.0)
        assert way is None, 'a way into the walled pond: the worst case is not one'
        seconds.append(spent)
    print(f'walled-in goal, {MOST_EXPANDED} poses expanded, nothing found: '
          + ', '.join(f'{value:.3f}' for value in seconds) + ' s')
    draw = random.Random(arguments.seed)
    tried = found = 0
    slowest = 0.0
    while tried < arguments.ways:
        rocks = [(draw.randint(0, 15), draw.randint(0, 9)) for _ in range(draw.randint(0, 12))]
        lake = walled_lake(16, 10, rocks)
        poses = [(draw.uniform(1, 15), draw.uniform(1, 9), draw.uniform(-math.pi, math.pi))
                 for _ in range(2)]
        probe = SteeringBoat(lake, lake, BoatModel(1.5, RADIUS_M, 30.0, can_pivot=False),
                             TOOL_M, HULL_M, (0.0, 0.0))
        if min(probe.land_distance(x, y) for x, y, _ in poses) < HULL_M / 2.0 + 0.1:
            continue
        tried += 1
        way, spent = timed_search(lake, *poses, 40.0)
        found += way is not None
        slowest = max(slowest, spent)
    print(f'random ways on a 16 x 10 m lake: {found} of {tried} found (at most 40 m), the '
          f'slowest search {slowest:.3f} s')


if __name__ == '__main__':
    main()

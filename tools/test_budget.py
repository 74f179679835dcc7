"""
Measure the worst case of the planner property tests: what bounds ``make test``'s time.

Runs ``test_properties.check_route``, the body of both property tests, on the most expensive
lake each test can draw (every side at its largest, 30 % of the cells rocks: the densest noise
the strategy draws) for every planner and connectivity, and multiplies by the example counts of
the ``ci`` profile.  The sum is an upper bound on the CPU time of those tests, as far as the
largest, densest lake is the slowest; it prints the bound over ``--workers`` processes as well.

``--sails`` measures the random sails among obstacles of ``test_replanning`` instead: the
largest lake, the most obstacles at their largest, every sensor range and field of view, on a
few seeds, and multiplies the slowest by the examples.

    .venv/bin/python tools/test_budget.py [--workers 2] [--sails]
"""

import argparse
from pathlib import Path
import sys
import time

from lake_coverage.maps import LakeMap
from lake_coverage.planners import PLANNERS
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))

from test_properties import check_route, LARGE_LAKES, SMALL_LAKES  # noqa: E402, I100
import test_replanning  # noqa: E402, I100

#: The densest rock noise ``test_properties.lakes`` draws.
DENSITY = 0.3


def densest_lake(side, seed=1):
    """Return a side x side lake with DENSITY of its cells land, and a start on water."""
    land = np.random.default_rng(seed).random((side, side)) < DENSITY
    row, column = np.argwhere(~land)[0]
    return LakeMap(np.where(land, 100, 0).astype(np.int8), 1.0), (int(column), int(row))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--workers', type=int, default=2,
                        help='pytest-xdist processes to divide the bound by (default 2)')
    parser.add_argument('--sails', action='store_true',
                        help="measure test_replanning's random sails among obstacles instead")
    arguments = parser.parse_args()
    if arguments.sails:
        sails_budget()
        return
    cases = [('small', 24, SMALL_LAKES), ('large', 200, LARGE_LAKES)]
    print('| test | planner | connectivity | worst example (s) | examples | bound (s) |')
    print('|---|---|---|---|---|---|')
    total_s = 0.0
    for size, side, examples in cases:
        case = densest_lake(side)
        for planner in sorted(PLANNERS):
            for connectivity in (4, 8):
                began = time.perf_counter()
                check_route(planner, connectivity, case, size)
                worst_s = time.perf_counter() - began
                total_s += worst_s * examples
                print(f'| {size} lakes | {planner} | {connectivity} | {worst_s:.2f} | '
                      f'{examples} | {worst_s * examples:.0f} |', flush=True)
    print(f'\nbound on the planner property tests: {total_s:.0f} s of CPU, '
          f'{total_s / arguments.workers:.0f} s of wall time on {arguments.workers} workers')


#: The seeds of the random sails' worst draws: generate_lake's shore, and the obstacles'.
SAIL_SEEDS = (0, 1, 10 ** 6)


def sails_budget():
    """Print each worst-case random sail's time, and the slowest times the examples: a bound."""
    side = test_replanning.SAIL_SIDES[1]
    count, size = test_replanning.SAIL_OBSTACLES[1], test_replanning.SAIL_SIZES[1]
    print(f'random sails: {side} x {side} lakes, {count} obstacles of {size:g} cells')
    print('| seed | sensor range (m) | field of view (deg) | time (s) |')
    print('|---|---|---|---|')
    worst_s = 0.0
    for seed in SAIL_SEEDS:
        for sensor_range in test_replanning.SAIL_SENSOR_RANGES:
            for fov in test_replanning.SAIL_FIELDS_OF_VIEW:
                began = time.perf_counter()
                test_replanning.check_random_sail(side, side, seed, count, size, sensor_range,
                                                  fov)
                took_s = time.perf_counter() - began
                worst_s = max(worst_s, took_s)
                print(f'| {seed} | {sensor_range:g} | {fov:g} | {took_s:.2f} |', flush=True)
    examples = test_replanning.SAIL_EXAMPLES
    print(f'\nbound on the random sails: {worst_s:.2f} s x {examples} examples = '
          f'{worst_s * examples:.0f} s of CPU')


if __name__ == '__main__':
    main()

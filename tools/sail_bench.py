"""
``make sail-bench``: sailing the benchmark lakes with obstacles their maps do not show.

For each lake and each of three seeds, ``lake_coverage.obstacles`` puts 10, 25 or 40
obstacles (moored boats 6 m long, buoys, reed patches) into a truth map, the start kept clear.
The default boat sails the map with a sensor of 20 m or 10 cells, whichever is longer
(``replanning.sail_with_replanning``), and an omniscient plan is made on the truth itself from
the same start.  Lanes run along x in both (``--lane-angle 0``), so that the two compare.  It
prints one row per sail and the issue's targets, measured:

- entries into the truth's land: 0 on every sail;
- coverage of the truth's reachable sweepable water: at least 99 % on every sail;
- sailed length at most 110 % of the omniscient plan's, over the suite;
- median replanning latency at most 1 s on lakes up to 1 M cells.

``python tools/sail_bench.py [--lakes NAME ...] [--seeds N]``; the default lakes are those of
``lake-coverage bench --quick`` (the paper lake is too small for obstacles).
"""

import argparse
import statistics
import sys
import time

from lake_coverage.benchmark import QUICK_NAMES, SUITE
from lake_coverage.obstacles import add_obstacles
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import default_start
from lake_coverage.replanning import sail_with_replanning

COUNTS = (10, 25, 40)
OBSTACLE_SIZE_M = 6.0
SENSOR_RANGE_M = 20.0
SENSOR_RANGE_CELLS = 10


def main(argv=None):
    """Run the sails; exit status 0 when every target is met."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--lakes', nargs='+', metavar='NAME',
                        default=[name for name in QUICK_NAMES if name != 'paper'])
    parser.add_argument('--seeds', type=int, default=3, metavar='N')
    arguments = parser.parse_args(argv)
    specs = {spec.name: spec for spec in SUITE}
    unknown = [name for name in arguments.lakes if name not in specs]
    if unknown:
        parser.error(f'unknown lakes: {", ".join(unknown)}; choose from {", ".join(specs)}')
    print('| lake | cells | seed | obstacles | coverage | sailed m | omniscient m | ratio | '
          'replans | median latency s | stops | entries | unreachable m2 | wall s |')
    print('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    rows = []
    for name in arguments.lakes:
        lake = specs[name].build()
        start = default_start(lake.water)
        sensor = max(SENSOR_RANGE_M, SENSOR_RANGE_CELLS * lake.resolution)
        for seed in range(arguments.seeds):
            count = COUNTS[seed % len(COUNTS)]
            truth, obstacles = add_obstacles(lake, count, OBSTACLE_SIZE_M, seed, start)
            began = time.perf_counter()
            result = sail_with_replanning(lake, truth, sensor, start=start, lane_angle_deg=0.0)
            wall = time.perf_counter() - began
            omniscient = plan_coverage(truth, start=start).metrics.path_length_m
            report = result.report()
            row = {'lake': name, 'cells': int(lake.water.sum()), 'seed': seed,
                   'obstacles': len(obstacles), 'coverage': result.coverage,
                   'sailed': result.length_m, 'omniscient': omniscient,
                   'latency': report['median_replan_latency_s'], 'replans': report['replans'],
                   'stops': report['stops_at_unseen_obstacles'],
                   'entries': report['truth_land_entries'],
                   'unreachable': report['unreachable_m2'], 'wall': wall}
            rows.append(row)
            latency = '-' if row['latency'] is None else f'{row["latency"]:.4f}'
            print(f'| {name} | {row["cells"]:,} | {seed} | {row["obstacles"]} | '
                  f'{row["coverage"]:.2%} | {row["sailed"]:,.0f} | {omniscient:,.0f} | '
                  f'{row["sailed"] / omniscient:.3f} | {row["replans"]} | {latency} | '
                  f'{row["stops"]} | {row["entries"]} | {row["unreachable"]:,.0f} | '
                  f'{wall:.1f} |', flush=True)
    sailed = sum(row['sailed'] for row in rows)
    omniscient = sum(row['omniscient'] for row in rows)
    small = [row['latency'] for row in rows if row['cells'] <= 1_000_000 and row['latency']]
    checks = [
        ("entries into the truth's land: 0 on every sail",
         f'{max(row["entries"] for row in rows)} at most', all(r['entries'] == 0 for r in rows)),
        ('coverage at least 99 % on every sail', f'{min(r["coverage"] for r in rows):.2%} lowest',
         all(r['coverage'] >= 0.99 for r in rows)),
        ('sailed length at most 110 % of omniscient over the suite',
         f'{sailed / omniscient:.1%} ({sailed:,.0f} m against {omniscient:,.0f} m)',
         sailed <= 1.10 * omniscient),
        ('median replan latency at most 1 s, lakes up to 1 M cells',
         f"{statistics.median(small):.4f} s median of the sails' medians; worst sail "
         f'{max(small):.4f} s' if small else 'no replans', all(v <= 1.0 for v in small)),
    ]
    print('\n| target | measured | met |\n|---|---|---|')
    for target, measured, met in checks:
        print(f'| {target} | {measured} | {"yes" if met else "NO"} |')
    return 0 if all(met for _, _, met in checks) else 1


if __name__ == '__main__':
    sys.exit(main())

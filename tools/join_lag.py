"""
Sail random lakes among obstacles with the kinematic boat sailing on while each rest is planned.

The boat node's boat sails on while the planner plans a rest, so the rest starts where the boat
was, metres behind it at a high ``time_scale``.  ``sail --steer`` waits for each plan; here
``steered_sail.steer_with_replanning`` lets it sail on for ``--lag`` boat seconds first
(``replan_lag_s``), the lakes of the obstacle node test's kind: 60 x 44 cells, 8 obstacles of
3 m (``obstacles.add_obstacles``, seed 4), a sensor of 10 cells.  It prints how the boat joined
each lake's rests (``SteeredSailResult.joins``: at the first pose, on the way it came, which
leaves out only path it sailed, round land, further along, which leaves out path it did not
sail, or put on the first pose, and how far), and what it swept and how long it took.

    .venv/bin/python tools/join_lag.py [--lag 6] [--lakes 0 8] [--no-pivot] [--safety-margin M]
"""

import argparse
import math

from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.obstacles import add_obstacles
from lake_coverage.preparation import default_start
from lake_coverage.steered_sail import JOIN_KINDS, no_joins, steer_with_replanning
from lake_coverage.synthetic import generate_lake


def main():
    """Sail each lake and print how its rests were joined, then the totals."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--lag', type=float, default=6.0,
                        help='boat seconds sailed on while a rest is planned (default 6)')
    parser.add_argument('--lakes', type=int, nargs=2, default=(0, 8), metavar=('FIRST', 'END'),
                        help='the seeds of the random lakes, END excluded (default 0 8)')
    parser.add_argument('--no-pivot', action='store_true',
                        help='a boat that cannot turn on the spot (can_pivot false)')
    parser.add_argument('--safety-margin', type=float, default=0.0,
                        help='metres kept from land beyond half the hull (default 0: the '
                        'path runs exactly half the hull from land)')
    arguments = parser.parse_args()
    if not (math.isfinite(arguments.lag) and arguments.lag >= 0.0):
        parser.error(f'--lag must be a finite number of seconds of at least 0, got '
                     f'{arguments.lag}')
    totals = no_joins()
    covered = sweeps = seconds = put_m = 0.0
    lakes = range(*arguments.lakes)
    for seed in lakes:
        lake = generate_lake(60, 44, seed)
        truth, _ = add_obstacles(lake, 8, 3.0, 4, default_start(lake.water))
        result = steer_with_replanning(lake, truth, 10 * lake.resolution,
                                       boat=BoatGeometry(safety_margin_m=arguments.safety_margin),
                                       model=BoatModel(can_pivot=not arguments.no_pivot),
                                       replan_lag_s=arguments.lag)
        print(f'lake {seed}: {result.coverage:.2%} of the cells, {result.swept_coverage:.2%} '
              f'swept, {result.time_s:,.1f} s; {_joins(result.joins, sum(result.jumps_m))}; '
              f'{result.ended}', flush=True)
        for kind, value in result.joins.items():
            totals[kind] += value
        covered += result.coverage
        sweeps += result.swept_coverage
        seconds += result.time_s
        put_m += sum(result.jumps_m)
    count = max(len(lakes), 1)
    print(f'{len(lakes)} lakes, lag {arguments.lag:g} s: {_joins(totals, put_m)}; mean '
          f'{covered / count:.3%} of the cells, {sweeps / count:.3%} swept; {seconds:,.1f} s of '
          'boat time')


def _joins(joins, put_m):
    """Return how rests were joined (``SteeredSailResult.joins``), in words."""
    return (f"{sum(joins[kind] for kind in JOIN_KINDS)} rests: {joins['first_pose']} at their "
            f"first pose, {joins['on_the_way_it_came']} on the way it came, "
            f"{joins['round_land']} round land, {joins['further_along']} further along "
            f"({joins['further_along_m']:.2f} m of path left out, not sailed), put on "
            f"{joins['put_on']} ({put_m:.2f} m)")


if __name__ == '__main__':
    main()

"""
Sail random lakes among obstacles with the kinematic boat sailing on while each rest is planned.

The boat node's boat sails on while the planner plans a rest, so the rest starts where the boat
was, metres behind it at a high ``time_scale``.  ``sail --steer`` waits for each plan; here
``steered_sail.steer_with_replanning`` lets it sail on for ``--lag`` boat seconds first
(``replan_lag_s``), the lakes of the obstacle node test's kind: 60 x 44 cells, 8 obstacles of
3 m (``obstacles.add_obstacles``, seed 4), a sensor of 10 cells.  It prints how the boat joined
each lake's rests (``SteeringBoat.start_path``): how many on the way it came (leaving out path it
sailed), how many further along (leaving out path it did not sail), how many round land, how
many it was put on (and how far), and what it swept and how long it took.

    .venv/bin/python tools/join_lag.py [--lag 6] [--lakes 0 8]
"""

import argparse
import math

from lake_coverage.obstacles import add_obstacles
from lake_coverage.preparation import default_start
from lake_coverage.steered_sail import steer_with_replanning
from lake_coverage.synthetic import generate_lake


class Joins:
    """How the boat took each rest: the observer ``steer_with_replanning`` calls."""

    def __init__(self):
        self.ahead_m, self.jumps_m = [], []
        self.rests = self.behind = self.round_land = 0

    def begin(self, boat, poses, estimate_s):
        """Take the first path: nothing joined."""

    def sailed(self, boat):
        """Sample the boat: not kept."""

    def end(self, boat, sensing):
        """End the sail: nothing more to count."""

    def path(self, boat, poses, sensing):
        """Count how the boat joined a rest it just took."""
        self.rests += 1
        if boat.joined_along_m > 0.0 and not boat.joined_behind:
            self.ahead_m.append(boat.joined_along_m)
        self.behind += boat.joined_behind
        self.round_land += boat.leg_round_land
        if boat.jump_m > 0.0:
            self.jumps_m.append(boat.jump_m)


def main():
    """Sail each lake and print how its rests were joined, then the totals."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--lag', type=float, default=6.0,
                        help='boat seconds sailed on while a rest is planned (default 6)')
    parser.add_argument('--lakes', type=int, nargs=2, default=(0, 8), metavar=('FIRST', 'END'),
                        help='the seeds of the random lakes, END excluded (default 0 8)')
    arguments = parser.parse_args()
    if not (math.isfinite(arguments.lag) and arguments.lag >= 0.0):
        parser.error(f'--lag must be a finite number of seconds of at least 0, got '
                     f'{arguments.lag}')
    totals = Joins()
    covered = sweeps = seconds = 0.0
    lakes = range(*arguments.lakes)
    for seed in lakes:
        lake = generate_lake(60, 44, seed)
        truth, _ = add_obstacles(lake, 8, 3.0, 4, default_start(lake.water))
        joins = Joins()
        result = steer_with_replanning(lake, truth, 10 * lake.resolution, observer=joins,
                                       replan_lag_s=arguments.lag)
        seconds += result.time_s
        print(f'lake {seed}: {result.coverage:.2%} of the cells, {result.swept_coverage:.2%} '
              f'swept, {result.time_s:,.1f} s; {joins.rests} rests: '
              f'{joins.behind} on the way it came, {len(joins.ahead_m)} further along '
              f'({", ".join(f"{m:.2f}" for m in joins.ahead_m) or "-"} m), '
              f'{joins.round_land} round land, put on {len(joins.jumps_m)} '
              f'({sum(joins.jumps_m):.2f} m); {result.ended}', flush=True)
        totals.rests += joins.rests
        totals.behind += joins.behind
        totals.ahead_m += joins.ahead_m
        totals.round_land += joins.round_land
        totals.jumps_m += joins.jumps_m
        covered += result.coverage
        sweeps += result.swept_coverage
    count = max(len(lakes), 1)
    print(f'{len(lakes)} lakes, lag {arguments.lag:g} s: {totals.rests} rests joined: '
          f'{totals.behind} on the way it came, {len(totals.ahead_m)} further along '
          f'({sum(totals.ahead_m):.2f} m of path not sailed left out), '
          f'{totals.round_land} round land, put on {len(totals.jumps_m)} '
          f'({sum(totals.jumps_m):.2f} m); mean {covered / count:.3%} of the cells, '
          f'{sweeps / count:.3%} swept; {seconds:,.1f} s of boat time')


if __name__ == '__main__':
    main()

"""
What any route of whole lanes at one angle turns and takes, at least, on the benchmark's lakes.

Two bounds on the turning, beside that of today's routes (``RouteMetrics.turning_angle_deg``,
what ``bench`` compares with; the issue's target is 60 % of it), and two on the time, over the
floor of the default plan (``lake-coverage plan``, ``--lane-angle auto``), beside that plan's own
estimate over its floor (the target is 1.05 on average):

- **coming about at every lane end** (``N``): a route of whole lanes that comes about between
  one lane and the next turns at least 180 (N - 1) degrees and takes at least
  ``lane_bounds.come_about_time_s``, where N is the fewest lanes at any of
  ``lanes.choose_angle``'s estimated angles (36 angles, lanes counted on samples the tool width
  apart, or coarser on large lakes).  The boustrophedon routes of the planners are of this
  kind.  N is an estimate, not a bound on every angle, and none of this holds for a route that
  goes on ahead past an island or an arm instead of coming about;
- **any whole-lane route** (``W``, ``lane_bounds.lane_route_bound``): at least 180 (W - 1)
  degrees, and its time bound, for every angle, order and direction of the lanes.  Only on the
  quick lakes: its cross-sections take minutes on the larger ones.

The default boat (tool and hull one cell, no margin) and ``BoatModel()``; the navigable region
is that which the default plan's path passes through (``lane_bounds.navigable_region``).

    .venv/bin/python tools/lane_route_bound.py [--suite]
"""

import argparse
import statistics

from lake_coverage.benchmark import QUICK_NAMES, suite
from lake_coverage.geometry import map_to_grid
from lake_coverage.lane_bounds import come_about_time_s, lane_route_bound, navigable_region
from lake_coverage.lanes import choose_angle
from lake_coverage.planning import plan_coverage
from lake_coverage.sailed_plan import plan_and_sail

PAPER_MAP = 'config/maps/paper_lake.yaml'


def _share(part, whole):
    return '-' if part is None else f'{part / whole:.0%}'


def _ratio(value):
    return '-' if value is None else f'{value:.3f}'


def main(whole_suite=False):
    """Print one line per lake (the quick ones, or ``whole_suite``), then sums and means."""
    rows = []
    print(f'{"lake":20s} {"N":>5s} {"W":>5s} {"today (deg)":>12s} {"N turning":>9s} '
          f'{"W turning":>9s} {"N time":>7s} {"W time":>7s} {"plan":>6s}  (times / floor)')
    for name, build in suite(quick=not whole_suite, paper_map=PAPER_MAP):
        lake_map = build()
        sailed = plan_and_sail(lake_map, None, 'cell_boustrophedon', lambda grid_map: None).sailed
        region = navigable_region(lake_map, sailed.clearance_m,
                                  map_to_grid(sailed.poses[:, :2], lake_map.origin))
        today = plan_coverage(lake_map).metrics.turning_angle_deg
        # The paper lake has no safe water sampled the tool width apart: no estimate.
        fewest = min(estimate.lanes for estimate in choose_angle(lake_map)[1]) \
            if name != 'paper' else None
        coming_about = time_coming_about = None
        if fewest:
            coming_about = 180.0 * (fewest - 1)
            time_coming_about = come_about_time_s(region, sailed.tool_width_m, fewest,
                                                  sailed.model) / sailed.time_floor_s
        bound = lane_route_bound(region, sailed.tool_width_m, sailed.model) \
            if name in QUICK_NAMES else None
        rows.append((coming_about, bound and bound.turning_deg, today, time_coming_about,
                     bound and bound.time_s / sailed.time_floor_s, sailed.time_over_floor))
        print(f'{name:20s} {fewest or "-":>5} {bound.lanes_across if bound else "-":>5} '
              f'{today:12,.0f} {_share(coming_about, today):>9s} '
              f'{_share(rows[-1][1], today):>9s} {_ratio(time_coming_about):>7s} '
              f'{_ratio(rows[-1][4]):>7s} {sailed.time_over_floor:6.3f}')
    columns = list(zip(*rows))

    def total(column):
        return sum(value or 0.0 for value in columns[column])

    quick = [row for row in rows if row[1] is not None]
    print(f"turning: coming about at least {total(0):,.0f} deg of today's {total(2):,.0f} "
          f'({total(0) / total(2):.0%}); any whole-lane route at least '
          f"{sum(row[1] for row in quick):,.0f} deg of today's "
          f'{sum(row[2] for row in quick):,.0f} on the quick lakes '
          f'({sum(row[1] for row in quick) / sum(row[2] for row in quick):.0%}); the target is '
          f'60 %')
    print(f'mean time / floor over {len(rows)} lakes: coming about at least '
          f"{statistics.mean(value or 0.0 for value in columns[3]):.3f} (the paper lake's 0), "
          f'the plans {statistics.mean(columns[5]):.3f}; on the {len(quick)} quick lakes any '
          f'whole-lane route at least {statistics.mean(row[4] for row in quick):.3f}, the plans '
          f'{statistics.mean(row[5] for row in quick):.3f}; the target is 1.05')


if __name__ == '__main__':
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('--suite', action='store_true',
                        help='every lake of the suite, not only the quick ones')
    main(parser.parse_args().suite)

"""
What any route of whole lanes at one angle turns and takes, at least, on the quick lakes.

Two bounds on the turning, beside that of today's routes (``RouteMetrics.turning_angle_deg``,
what ``bench`` compares with; the issue's target is 60 % of it), and one on the time:

- **coming about at every lane end** (``N``): a route that comes about between one lane and
  the next turns at least 180 (N - 1) degrees, where N is the fewest lanes at any of
  ``lanes.choose_angle``'s estimated angles (36 angles, lanes counted on samples the tool width
  apart).  The boustrophedon routes of the planners are of this kind.  It is an estimate, not
  a bound on every angle, and does not hold for a route that goes on ahead past an island or
  an arm instead of coming about;
- **any whole-lane route** (``W``, ``lane_bounds.lane_route_bound``): at least 180 (W - 1)
  degrees, for every angle, order and direction of the lanes;
- **time**: ``lane_route_bound``'s least estimated time of any whole-lane route, over the floor
  of the default plan (``lake-coverage plan`` with ``--lane-angle auto``), beside that plan's own
  estimate over its floor.

The default boat (tool and hull one cell, no margin) and ``BoatModel()``; the navigable region
is that which the default plan's path passes through (``lane_bounds.navigable_region``).

    .venv/bin/python tools/lane_route_bound.py
"""

import statistics

from lake_coverage.benchmark import suite
from lake_coverage.geometry import map_to_grid
from lake_coverage.lane_bounds import lane_route_bound, navigable_region
from lake_coverage.lanes import choose_angle
from lake_coverage.planning import plan_coverage
from lake_coverage.sailed_plan import plan_and_sail

PAPER_MAP = 'config/maps/paper_lake.yaml'


def main():
    """Print one line per quick lake, then the sums and the means."""
    rows = []
    print(f'{"lake":16s} {"N":>5s} {"W":>5s} {"today (deg)":>12s} {"N bound":>8s} '
          f'{"W bound":>8s} {"time bound / floor":>19s} {"plan / floor":>13s}')
    for name, build in suite(quick=True, paper_map=PAPER_MAP):
        lake_map = build()
        sailed = plan_and_sail(lake_map, None, 'cell_boustrophedon', lambda grid_map: None).sailed
        region = navigable_region(lake_map, sailed.clearance_m,
                                  map_to_grid(sailed.poses[:, :2], lake_map.origin))
        bound = lane_route_bound(region, sailed.tool_width_m, sailed.model)
        today = plan_coverage(lake_map).metrics.turning_angle_deg
        # The paper lake has no safe water sampled the tool width apart: no estimate.
        fewest = min(estimate.lanes for estimate in choose_angle(lake_map)[1]) \
            if name != 'paper' else None
        coming_about = 180.0 * (fewest - 1) if fewest else 0.0
        rows.append((coming_about, bound.turning_deg, today,
                     bound.time_s / sailed.time_floor_s, sailed.time_over_floor))
        print(f'{name:16s} {fewest or "-":>5} {bound.lanes_across:5d} {today:12,.0f} '
              f'{f"{coming_about / today:.0%}" if fewest else "-":>8s} '
              f'{bound.turning_deg / today:8.0%} {rows[-1][3]:19.3f} {rows[-1][4]:13.3f}')
    coming_about, whole_lanes, today, time_bounds, plans = zip(*rows)
    print(f'all: coming about at least {sum(coming_about):,.0f} deg, any whole-lane route at '
          f"least {sum(whole_lanes):,.0f} deg, of today's {sum(today):,.0f} "
          f'({sum(coming_about) / sum(today):.0%} and {sum(whole_lanes) / sum(today):.0%}; the '
          f'target is 60 %)')
    print(f'mean time / floor: any whole-lane route at least {statistics.mean(time_bounds):.3f}, '
          f'the plans {statistics.mean(plans):.3f} (the target is 1.05)')


if __name__ == '__main__':
    main()

"""
The least a route of lanes can turn on each quick benchmark lake, against today's routes.

A route of lanes at one angle, each sailed once, turns at least 180 degrees between one lane
and the next: it must come about.  So it turns at least 180 (N - 1) degrees, where N is the
fewest lanes at any angle (lanes at other angles in other regions are not bounded by this).
N is taken from ``lanes.choose_angle``'s estimates: 36 sampled angles, each run of safe
water along a row of tool-width samples one lane, and the shortlisted angles on their own
coverage grids.  On the quick lakes the samples are the tool width apart; on larger lakes they
are coarser, and N is an estimate, which is why only the quick lakes are printed.  Each line
sets that bound beside the turning of today's cell route (``RouteMetrics.turning_angle_deg``,
what ``bench`` compares with): the issue's target is 60 % of it.

    .venv/bin/python tools/lane_turning_bound.py
"""

from lake_coverage.benchmark import suite
from lake_coverage.lanes import choose_angle
from lake_coverage.planning import plan_coverage


def main():
    """Print one line per quick lake (the paper lake has no lanes of its own), then the sum."""
    bound_sum = route_sum = 0.0
    for name, build in suite(quick=True):
        lake_map = build()
        route_turning = plan_coverage(lake_map).metrics.turning_angle_deg
        _, estimates = choose_angle(lake_map)
        fewest = min(estimate.lanes for estimate in estimates)
        bound = 180.0 * (fewest - 1)
        bound_sum += bound
        route_sum += route_turning
        print(f'{name:16s} fewest lanes {fewest:4d}: at least {bound:9,.0f} deg; today '
              f'{route_turning:9,.0f} deg ({bound / route_turning:.0%})')
    print(f'{"all":16s} at least {bound_sum:,.0f} deg of today\'s {route_sum:,.0f} '
          f'({bound_sum / route_sum:.0%}); the target is 60 %')


if __name__ == '__main__':
    main()

"""
Where the sailed paths' turning beyond their routes' comes from, on the benchmark's lakes.

Issue 11 compares the sailed paths' turning with today's routes' (``RouteMetrics
.turning_angle_deg``, the heading changes of the polyline through the route's cells, diagonal
steps past land corners included).  The sailing stage first sails each diagonal step past a
land corner as two straight steps through the other cell beside it (``sailing.clear_corners``),
then replaces corners by turns.  This prints, per lake, the turning of the route, of the route's
cells with those corners cleared (``SailedPath.cells``), and of the sailed path, so that what
each stage adds is apart.  The default boat and model, ``--lane-angle auto``.

    .venv/bin/python tools/turning_breakdown.py [--suite | LAKE ...]
"""

import argparse

from lake_coverage.benchmark import QUICK_NAMES, suite
from lake_coverage.route import heading_changes, merge_consecutive_duplicates
from lake_coverage.sailed_plan import plan_and_sail

PAPER_MAP = 'config/maps/paper_lake.yaml'


def cells_turning_deg(cells):
    """Return the heading changes, degrees, of the polyline through ``cells`` (x, y) in order."""
    return float(heading_changes(merge_consecutive_duplicates(cells)).sum())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0].strip())
    parser.add_argument('lakes', nargs='*', help='benchmark lake names (default: the quick ones)')
    parser.add_argument('--suite', action='store_true', help='every lake of the suite')
    arguments = parser.parse_args()
    names = set(arguments.lakes) if arguments.lakes else None
    totals = [0.0, 0.0, 0.0, 0]
    print(f'{"lake":<20} {"route (deg)":>12} {"corners cleared (deg)":>22} {"sailed (deg)":>13} '
          f'{"corners":>8} {"sailed / route":>15}')
    for name, build in suite(paper_map=PAPER_MAP):
        if names is not None and name not in names or names is None and not arguments.suite \
                and name not in QUICK_NAMES:
            continue
        plan = plan_and_sail(build(), None, 'cell_boustrophedon', lambda grid_map: None)
        sailed = plan.sailed
        row = (plan.route.metrics.turning_angle_deg, cells_turning_deg(sailed.cells),
               sailed.turning_deg, sailed.corners_cleared)
        totals = [total + value for total, value in zip(totals, row)]
        print(f'{name:<20} {row[0]:>12,.0f} {row[1]:>22,.0f} {row[2]:>13,.0f} {row[3]:>8,} '
              f'{row[2] / row[0]:>15.3f}', flush=True)
    route, cleared, sailed, corners = totals
    print(f'{"all":<20} {route:>12,.0f} {cleared:>22,.0f} {sailed:>13,.0f} {corners:>8,} '
          f'{sailed / route:>15.3f}')
    print("of the sailed turning beyond the route's, clearing the corners adds "
          f'{cleared - route:,.0f} deg ({(cleared - route) / corners:.0f} per corner) and the '
          f'turns {sailed - cleared:,.0f} deg')


if __name__ == '__main__':
    main()

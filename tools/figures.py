"""
Draw the pictures of the README and docs/.

The cells of a suite lake and its route (README), and the demo lake's sailed path with one
stretch of it up close (docs/sailing.md).
"""

import os
from pathlib import Path

from lake_coverage.benchmark import SUITE
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.maps import load_map
from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import prepare_problem
from lake_coverage.render import draw_cells, draw_route, draw_sailed_path, route_title
from lake_coverage.sailing import sail_route

LAKE = 'reservoir-160'
DEMO_LAKE = Path(__file__).resolve().parents[1] / 'config' / 'maps' / 'demo_lake.yaml'
#: The boat of the sailed-path picture, metres, and the window of its close-up.
SAILED_BOAT = BoatGeometry(6.0, 3.0, 1.5)
SAILED_MODEL = BoatModel(turn_radius_m=3.0)
CLOSE_UP = (330.0, 240.0, 400.0, 290.0)


def main():
    out = Path(os.environ.get('OUT', 'out'))
    out.mkdir(exist_ok=True)
    spec = next(spec for spec in SUITE if spec.name == LAKE)
    lake_map = spec.build()
    route = plan_coverage(lake_map)
    grid = CellBoustrophedonPlanner().cell_grid(prepare_problem(lake_map.water, None, 8))
    draw_cells(lake_map, grid, route.cells, out / f'{LAKE}_cells.png',
               f'{LAKE}: the {grid.max() + 1} cells of cell_boustrophedon and its route')
    draw_route(lake_map, route.cells, out / f'{LAKE}_cell_boustrophedon.png',
               f'{LAKE}: ' + route_title(route))
    print(f'wrote {out / f"{LAKE}_cells.png"} and {out / f"{LAKE}_cell_boustrophedon.png"}')
    demo = load_map(DEMO_LAKE)
    sailed = sail_route(plan_coverage(demo, boat=SAILED_BOAT), demo, SAILED_MODEL)
    draw_sailed_path(
        demo, sailed, out / 'demo_lake_sailed_path.png',
        f'demo lake, tool 6 m, hull 3 m, margin 1.5 m, radius 3 m: '
        f'{sailed.estimated_time_s:,.0f} s ({sailed.time_over_floor:.3f} x the floor), lowest '
        f'clearance {sailed.lowest_clearance_m:.2f} m of {sailed.clearance_m:g} m\n'
        f'{sailed.fillets} fillets, {sailed.dubins_turns} Dubins turns, {sailed.pivots} pivots; '
        f'swept coverage {sailed.swept_coverage:.1%}', CLOSE_UP)
    print(f'wrote {out / "demo_lake_sailed_path.png"}')


if __name__ == '__main__':
    main()

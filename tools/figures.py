"""Draw the README's picture of cell_boustrophedon: the cells of a suite lake and its route."""

import os
from pathlib import Path

from lake_coverage.benchmark import SUITE
from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import prepare_problem
from lake_coverage.render import draw_cells, draw_route, route_title

LAKE = 'reservoir-160'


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


if __name__ == '__main__':
    main()

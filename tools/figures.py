"""
Draw the pictures of the README and docs/.

The cells of a suite lake and its route (README), the demo lake's sailed path with one
stretch of it up close (docs/sailing.md), a lake at 40 degrees swept in lanes at the angle
``--lane-angle auto`` chooses, with one end of it up close, a suite pond sailed with the
shore pass, with a stretch of its shore up close, and the demo lake sailed by a boat that
cannot pivot, with a stretch of its cut turns up close.
"""

from dataclasses import replace
import os
from pathlib import Path

from lake_coverage import geo, lanes
from lake_coverage.benchmark import SUITE
from lake_coverage.boat_model import BoatModel
from lake_coverage.coverage_grid import BoatGeometry
from lake_coverage.maps import FREE, LakeMap, load_map, OCCUPIED
from lake_coverage.planners.cell_boustrophedon import CellBoustrophedonPlanner
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import prepare_problem
from lake_coverage.render import draw_cells, draw_route, draw_sailed_path, route_title
from lake_coverage.sailing import sail_route, swept_area
import numpy as np
import shapely
from shapely import affinity

LAKE = 'reservoir-160'
DEMO_LAKE = Path(__file__).resolve().parents[1] / 'config' / 'maps' / 'demo_lake.yaml'
#: The boat of the sailed-path picture, metres, and the window of its close-up.
SAILED_BOAT = BoatGeometry(6.0, 3.0, 1.5)
SAILED_MODEL = BoatModel(turn_radius_m=3.0)
CLOSE_UP = (330.0, 240.0, 400.0, 290.0)
#: The lake at an angle: 400 m x 60 m at 40 degrees, 1 m cells, and the same kind of boat.
ANGLED_BOAT = BoatGeometry(4.0, 2.0, 0.5)
ANGLED_CLOSE_UP = (310.0, 245.0, 370.0, 290.0)
#: The pond of the shore pass's picture, and the window of its close-up.
SHORE_PASS_LAKE = 'pond-50'
SHORE_PASS_CLOSE_UP = (14.0, 30.0, 30.0, 46.0)
#: The boat of the no-pivot picture (the issue's second boat on 2 m cells), and its close-up.
NO_PIVOT_BOAT = BoatGeometry(6.0, 4.0, 2.0)
NO_PIVOT_MODEL = BoatModel(turn_radius_m=6.0)
NO_PIVOT_CLOSE_UP = (180.0, 120.0, 240.0, 180.0)


def angled_lake():
    """Return the 400 m x 60 m lake whose long side runs at 40 degrees, on 1 m cells."""
    water = geo.rasterise(angled_polygon(), (0.0, 0.0), 1.0, 400, 320)
    return LakeMap(np.where(water, FREE, OCCUPIED).astype(np.int8), 1.0)


def angled_polygon():
    """Return the polygon of the lake at 40 degrees, in metres."""
    lake = affinity.rotate(shapely.box(-200, -30, 200, 30), 40.0, origin=(0, 0))
    return affinity.translate(lake, 200, 160)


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
    lake_map = angled_lake()
    turned, angle, chosen = lanes.align_lanes(lake_map, None, ANGLED_BOAT)
    sailed = sail_route(plan_coverage(turned, boat=ANGLED_BOAT), turned, BoatModel())
    across = sail_route(plan_coverage(lake_map, boat=ANGLED_BOAT), lake_map, BoatModel())
    draw_sailed_path(
        lake_map, sailed, out / 'angled_lake_lanes.png',
        f'a lake at 40 deg, tool 4 m, hull 2 m, margin 0.5 m; lanes at {angle:g} deg (auto): '
        f'{sailed.estimated_time_s:,.0f} s, turning {sailed.turning_deg:,.0f} deg\n'
        f'(lanes along x: {across.estimated_time_s:,.0f} s, turning '
        f'{across.turning_deg:,.0f} deg); lowest clearance {sailed.lowest_clearance_m:.2f} m '
        f'of {sailed.clearance_m:g} m', ANGLED_CLOSE_UP)
    print(f'wrote {out / "angled_lake_lanes.png"}')
    polygon = angled_polygon()
    for name, path in ((f'lanes at {angle:g} deg', sailed), ('lanes along x', across)):
        swept, _ = swept_area(path.poses, ANGLED_BOAT.tool_width_m, polygon)
        print(f'{name}: {path.estimated_time_s:,.0f} s, turning {path.turning_deg:,.0f} deg, '
              f'sweeps {swept / polygon.area:.1%} of the lake polygon')
    draw_shore_pass(out / 'pond_50_shore_pass.png')
    print(f'wrote {out / "pond_50_shore_pass.png"}')
    draw_no_pivot(demo, out / 'demo_lake_no_pivot.png')
    print(f'wrote {out / "demo_lake_no_pivot.png"}')


def draw_no_pivot(demo, path):
    """Draw the demo lake sailed by a boat that cannot pivot, against one that can."""
    route = plan_coverage(demo, boat=NO_PIVOT_BOAT)
    pivoting = sail_route(route, demo, NO_PIVOT_MODEL)
    sailed = sail_route(route, demo, replace(NO_PIVOT_MODEL, can_pivot=False))
    draw_sailed_path(
        demo, sailed, path,
        f'demo lake, tool 6 m, hull 4 m, margin 2 m, radius 6 m, --no-pivot: '
        f'{sailed.cut_turns} cut turns, {sailed.pivots} pivots left\n'
        f'{sailed.estimated_time_s:,.0f} s, swept {sailed.swept_coverage:.2%} (pivoting: '
        f'{pivoting.pivots} pivots, {pivoting.estimated_time_s:,.0f} s, '
        f'{pivoting.swept_coverage:.2%})', NO_PIVOT_CLOSE_UP)


def draw_shore_pass(path):
    """Draw a suite pond sailed with the shore pass, its figures against those without it."""
    spec = next(spec for spec in SUITE if spec.name == SHORE_PASS_LAKE)
    lake_map = spec.build()
    route = plan_coverage(lake_map)
    without = sail_route(route, lake_map, BoatModel())
    sailed = sail_route(route, lake_map, BoatModel(), shore_pass=True)
    draw_sailed_path(
        lake_map, sailed, path,
        f'{SHORE_PASS_LAKE} with the shore pass ({sailed.shore_loops} shore sailed right '
        f'round): swept {sailed.swept_coverage:.2%} in {sailed.estimated_time_s:,.0f} s\n'
        f'(without it: {without.swept_coverage:.2%} in {without.estimated_time_s:,.0f} s; the '
        f'tool reaches {sailed.swept_coverage_bound:.2%})', SHORE_PASS_CLOSE_UP)


if __name__ == '__main__':
    main()

"""
Properties every registered planner keeps on random maps (hypothesis).

The lakes come in two tests, so that what they cost is bounded:

- small lakes, 1 to 24 cells a side: ``SMALL_LAKES`` examples for each planner and
  connectivity, which cost milliseconds each;
- large lakes, 25 to 200 cells on at least one side: ``LARGE_LAKES`` examples for each pair.
  One of them takes up to 17 s (a 200 x 200 lake with 30 % of its cells rocks, planned twice
  by cell_boustrophedon), so their number, not chance, bounds the suite's time.

Before, one test drew both, a side large with a chance of a quarter, and a run took 20 to 50
minutes as the draw went.  The counts are those of the ``ci`` profile; ``fast`` and
``thorough`` scale them (conftest.py).
"""

from conftest import example_count, record_reliability
from hypothesis import given, settings, strategies as st
from lake_coverage.bounds import forced_revisits
from lake_coverage.errors import PlanningInputError
from lake_coverage.maps import LakeMap
from lake_coverage.planners import PLANNERS
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import reachable_from
from lake_coverage.route import (
    cells_between_waypoints, measure_route, route_problems, waypoints_of)
import numpy as np
import pytest

#: Examples for each planner and connectivity in the ``ci`` profile: 6 pairs of 380 small
#: lakes and 10 large ones make 2,340 random maps a run.
SMALL_LAKES = 380
LARGE_LAKES = 10

SMALL_SIDE = st.integers(1, 24)
LARGE_SIDE = st.integers(25, 200)
ANY_SIDE = st.one_of(SMALL_SIDE, LARGE_SIDE)
#: (width, height) of small lakes, and of large ones: one side large, the other either.
SMALL_SIDES = st.tuples(SMALL_SIDE, SMALL_SIDE)
LARGE_SIDES = st.one_of(st.tuples(LARGE_SIDE, ANY_SIDE), st.tuples(SMALL_SIDE, LARGE_SIDE))


@st.composite
def lakes(draw, sides):
    """
    Random lakes with (width, height) drawn from ``sides``.

    Obstacle noise, rectangular islands, land walls crossed by channels 1 to 3 cells wide, and
    enclosed ponds (water inside a ring of land, which the boat cannot reach).
    """
    width, height = draw(sides)
    generator = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    density = draw(st.sampled_from([0.0, 0.05, 0.15, 0.3]))
    land = generator.random((height, width)) < density
    for _ in range(draw(st.integers(0, 4))):
        x0, y0 = generator.integers(0, width), generator.integers(0, height)
        land[y0:y0 + generator.integers(1, 8), x0:x0 + generator.integers(1, 8)] = True
    for _ in range(draw(st.integers(0, 2))):
        # A wall across the lake with a channel through it.
        gap = int(generator.integers(1, 4))
        if generator.random() < 0.5:
            column = int(generator.integers(0, width))
            at = int(generator.integers(0, height))
            land[:, column] = True
            land[at:at + gap, column] = False
        else:
            row = int(generator.integers(0, height))
            at = int(generator.integers(0, width))
            land[row, :] = True
            land[row, at:at + gap] = False
    if draw(st.booleans()) and width >= 5 and height >= 5:
        # An enclosed pond: a ring of land with water inside.
        x0 = int(generator.integers(0, width - 4))
        y0 = int(generator.integers(0, height - 4))
        size_x = int(generator.integers(5, min(width - x0, 12) + 1))
        size_y = int(generator.integers(5, min(height - y0, 12) + 1))
        land[y0:y0 + size_y, x0:x0 + size_x] = True
        land[y0 + 1:y0 + size_y - 1, x0 + 1:x0 + size_x - 1] = False
    water_cells = np.argwhere(~land)
    if draw(st.integers(0, 4)) == 0 or len(water_cells) == 0:
        # Anywhere, on land and just outside the map included.
        start = (draw(st.integers(-1, width)), draw(st.integers(-1, height)))
    else:
        row, column = water_cells[draw(st.integers(0, 10**6)) % len(water_cells)]
        start = (int(column), int(row))
    occupancy = np.where(land, 100, 0).astype(np.int8)
    return LakeMap(occupancy, 1.0), start


@pytest.mark.parametrize('planner', sorted(PLANNERS))
@pytest.mark.parametrize('connectivity', [4, 8])
@settings(max_examples=example_count(SMALL_LAKES))
@given(case=lakes(SMALL_SIDES))
def test_routes_on_small_lakes_are_valid_complete_and_measured_honestly(
        planner, connectivity, case):
    check_route(planner, connectivity, case, 'small')


@pytest.mark.parametrize('planner', sorted(PLANNERS))
@pytest.mark.parametrize('connectivity', [4, 8])
@settings(max_examples=example_count(LARGE_LAKES))
@given(case=lakes(LARGE_SIDES))
def test_routes_on_large_lakes_are_valid_complete_and_measured_honestly(
        planner, connectivity, case):
    check_route(planner, connectivity, case, 'large')


def check_route(planner, connectivity, case, size):
    """Plan ``case`` and check the route; count it in the reliability table as ``size``."""
    lake_map, start = case
    water = lake_map.water
    inside = 0 <= start[0] < lake_map.width and 0 <= start[1] < lake_map.height
    if not inside or not water[start[1], start[0]]:
        with pytest.raises(PlanningInputError):
            plan_coverage(lake_map, planner, start, connectivity)
        record_reliability('random starts on land or outside the map (hypothesis)', 1,
                           'PlanningInputError naming the start')
        return
    route = plan_coverage(lake_map, planner, start, connectivity)
    assert route.cells[0].tolist() == list(start)
    assert route_problems(route.cells, water, connectivity) == []
    reachable = reachable_from(water, start)
    visited = np.zeros_like(water)
    visited[route.cells[:, 1], route.cells[:, 0]] = True
    assert np.array_equal(visited, reachable)
    unreachable = np.zeros_like(water)
    if len(route.unreachable_cells):
        unreachable[route.unreachable_cells[:, 1], route.unreachable_cells[:, 0]] = True
    assert np.array_equal(unreachable, water & ~reachable)
    recomputed = measure_route(route.cells, water, lake_map.resolution,
                               route.metrics.planning_time_s)
    assert recomputed == route.metrics
    assert np.array_equal(cells_between_waypoints(waypoints_of(route.cells)), route.cells)
    assert route.metrics.revisits >= forced_revisits(reachable, connectivity)
    again = plan_coverage(lake_map, planner, start, connectivity)
    assert np.array_equal(again.cells, route.cells)
    record_reliability(f'random {size} maps through every planner (hypothesis)', 1,
                       'valid, complete, exact unreachable water, deterministic, honest metrics')

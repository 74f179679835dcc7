"""
Properties every registered planner keeps on random maps (hypothesis).

The number of examples is set by the hypothesis profile: ``ci`` (the default: 500 for each of
the planner and connectivity pairs, 3,000 maps in all) or ``thorough`` (4 times as many),
chosen with HYPOTHESIS_PROFILE=thorough for longer local runs.
"""

import os

from conftest import record_reliability
from hypothesis import given, HealthCheck, settings, strategies as st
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

settings.register_profile('ci', max_examples=500, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile('thorough', max_examples=2000, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get('HYPOTHESIS_PROFILE', 'ci'))


SIDES = st.one_of(st.integers(1, 24), st.integers(1, 24), st.integers(1, 24),
                  st.integers(25, 200))


@st.composite
def lakes(draw):
    """
    Random lakes, 1 to 200 cells a side (most small, about a quarter of sides large).

    Obstacle noise, rectangular islands, land walls crossed by channels 1 to 3 cells wide, and
    enclosed ponds (water inside a ring of land, which the boat cannot reach).
    """
    width, height = draw(SIDES), draw(SIDES)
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
@given(case=lakes())
def test_routes_are_valid_complete_and_measured_honestly(planner, connectivity, case):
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
    record_reliability('random maps through every planner (hypothesis)', 1,
                       'valid, complete, exact unreachable water, deterministic, honest metrics')

"""
Properties every registered planner keeps on random maps (hypothesis).

The number of examples is set by the hypothesis profile: ``ci`` (the default) or ``thorough``,
chosen with HYPOTHESIS_PROFILE=thorough for longer local runs.
"""

import os

from hypothesis import given, HealthCheck, settings, strategies as st
from lake_coverage.errors import PlanningInputError
from lake_coverage.maps import LakeMap
from lake_coverage.planners import PLANNERS
from lake_coverage.planning import plan_coverage
from lake_coverage.preparation import reachable_from
from lake_coverage.route import measure_route, route_problems
import numpy as np
import pytest

settings.register_profile('ci', max_examples=500, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile('thorough', max_examples=2000, deadline=None, database=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get('HYPOTHESIS_PROFILE', 'ci'))


@st.composite
def lakes(draw):
    """Random lakes: obstacle noise plus rectangular islands, 1..24 cells a side."""
    width = draw(st.integers(1, 24))
    height = draw(st.integers(1, 24))
    seed = draw(st.integers(0, 2**32 - 1))
    density = draw(st.sampled_from([0.0, 0.1, 0.25, 0.4]))
    generator = np.random.default_rng(seed)
    occupancy = np.where(generator.random((height, width)) < density, 100, 0)
    for _ in range(draw(st.integers(0, 3))):
        x0, y0 = generator.integers(0, width), generator.integers(0, height)
        occupancy[y0:y0 + generator.integers(1, 6), x0:x0 + generator.integers(1, 6)] = 100
    start = (draw(st.integers(-1, width)), draw(st.integers(-1, height)))
    return LakeMap(occupancy.astype(np.int8), 1.0), start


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
    again = plan_coverage(lake_map, planner, start, connectivity)
    assert np.array_equal(again.cells, route.cells)

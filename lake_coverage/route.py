"""Routes and their metrics, computed from the cells of the route and the map alone."""

from dataclasses import asdict, dataclass
import math

from lake_coverage.geometry import line_cells
from lake_coverage.preparation import reachable_from
from lake_coverage.search import step_is_allowed
import numpy as np


def as_cell_array(cells):
    """Return route cells as an int64 array of shape (N, 2) holding (x, y) rows."""
    array = np.asarray(cells, dtype=np.int64)
    if array.size == 0:
        return array.reshape(0, 2)
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f'route cells must be (x, y) pairs, got an array of shape {array.shape}')
    return array


def repetition_rate(visits, distinct_cells):
    """Return (visits beyond the first) / (distinct cells visited); 0 when nothing is visited."""
    if distinct_cells == 0:
        return 0.0
    return float((visits - distinct_cells) / distinct_cells)


def merge_consecutive_duplicates(cells):
    """Drop each point that repeats the one before it (a route standing still is not a visit)."""
    cells = as_cell_array(cells)
    if len(cells) == 0:
        return cells
    keep = np.ones(len(cells), dtype=bool)
    keep[1:] = np.any(cells[1:] != cells[:-1], axis=1)
    return cells[keep]


@dataclass(frozen=True)
class RouteMetrics:
    """
    The figures of one route.  Cell counts are grid cells, lengths metres, angles degrees.

    ``repetition_rate`` is (visits beyond the first) / (distinct cells covered), the seed paper's
    figure, counted after consecutive duplicate points are merged.  ``coverage`` is the share of
    the water reachable from the route's first cell that the route visits.
    """

    route_points: int
    distinct_cells: int
    revisits: int
    repetition_rate: float
    reachable_water_cells: int
    covered_water_cells: int
    coverage: float
    path_length_m: float
    turns: int
    turning_angle_deg: float
    unreachable_water_cells: int
    planning_time_s: float

    def as_dict(self):
        """Return the metrics as a plain dictionary (for JSON)."""
        return asdict(self)


def waypoints_of(cells):
    """
    Return the route's waypoints: its first and last points and each point where it turns.

    Consecutive duplicates are merged first.  Every stretch between two waypoints is straight in
    one of the 8 grid directions, so ``cells_between_waypoints`` gives back the exact route.
    """
    route = merge_consecutive_duplicates(cells)
    if len(route) <= 2:
        return route
    steps = np.diff(route, axis=0)
    turning = np.any(steps[1:] != steps[:-1], axis=1)
    keep = np.concatenate([[True], turning, [True]])
    return route[keep]


def cells_between_waypoints(waypoints):
    """Join consecutive waypoints with straight 8-connected lines; return every cell, in order."""
    waypoints = as_cell_array(waypoints)
    if len(waypoints) <= 1:
        return waypoints
    pieces = [waypoints[:1]]
    for (x0, y0), (x1, y1) in zip(waypoints[:-1].tolist(), waypoints[1:].tolist()):
        pieces.append(line_cells((x0, y0), (x1, y1))[1:])
    return np.concatenate(pieces)


def heading_changes(cells):
    """Return the turning angle in degrees (0..180) at each interior point of a merged route."""
    steps = np.diff(as_cell_array(cells), axis=0).astype(np.float64)
    if len(steps) < 2:
        return np.zeros(0)
    headings = np.arctan2(steps[:, 1], steps[:, 0])
    change = np.abs(np.diff(headings))
    change = np.minimum(change, 2.0 * math.pi - change)
    return np.degrees(change)


def distinct_values(values):
    """
    Return the sorted distinct values of an int array, as ``np.unique`` does.

    A sort and one comparison: numpy 2.4's ``np.unique`` (a hash table) took 2.3 s on 2.5 M
    cell indices here, a hundred times the sort.
    """
    ordered = np.sort(np.asarray(values).ravel())
    if len(ordered) == 0:
        return ordered
    return ordered[np.r_[True, ordered[1:] != ordered[:-1]]]


def route_length_cells(cells):
    """Return the length of a route of (x, y) cells, in cells: the straight lines between them."""
    steps = np.diff(np.asarray(cells, dtype=np.float64).reshape(-1, 2), axis=0)
    return float(np.hypot(steps[:, 0], steps[:, 1]).sum()) if len(steps) else 0.0


def measure_route(cells, water, resolution, planning_time_s=0.0):
    """
    Compute every metric of a route over a water grid.

    :param cells: the route, (x, y) cells in order; its first cell is the start.
    :param water: bool [y, x], the map's water cells.
    :param resolution: metres per cell.
    :param planning_time_s: how long planning took, seconds (measured by the caller).
    """
    route = merge_consecutive_duplicates(cells)
    water = np.asarray(water, dtype=bool)
    if len(route) == 0:
        raise ValueError('cannot measure an empty route')
    flat = route[:, 1] * water.shape[1] + route[:, 0]
    distinct = distinct_values(flat)
    reachable = reachable_from(water, tuple(route[0]))
    reachable_count = int(reachable.sum())
    covered = int(reachable.ravel()[distinct].sum())
    length_cells = route_length_cells(route)
    angles = heading_changes(route)
    turning = angles > 1e-9
    return RouteMetrics(
        route_points=int(len(route)),
        distinct_cells=int(len(distinct)),
        revisits=int(len(route) - len(distinct)),
        repetition_rate=repetition_rate(len(route), len(distinct)),
        reachable_water_cells=reachable_count,
        covered_water_cells=covered,
        coverage=covered / reachable_count if reachable_count else 0.0,
        path_length_m=length_cells * float(resolution),
        turns=int(turning.sum()),
        turning_angle_deg=float(angles[turning].sum()),
        unreachable_water_cells=int((water & ~reachable).sum()),
        planning_time_s=float(planning_time_s),
    )


def route_problems(cells, water, connectivity):
    """
    List what makes a route invalid: steps that are not allowed moves, or cells not water.

    Returns an empty list for a valid route.  Consecutive duplicates are merged first.
    """
    route = merge_consecutive_duplicates(cells)
    water = np.asarray(water, dtype=bool)
    height, width = water.shape
    problems = []
    for x, y in route:
        if not (0 <= x < width and 0 <= y < height) or not water[y, x]:
            problems.append(f'cell ({x}, {y}) is not water')
    largest_step = 1 if connectivity == 4 else 2
    for (x0, y0), (x1, y1) in zip(route[:-1], route[1:]):
        dx, dy = int(x1 - x0), int(y1 - y0)
        if abs(dx) > 1 or abs(dy) > 1 or abs(dx) + abs(dy) > largest_step:
            problems.append(f'step ({x0}, {y0}) -> ({x1}, {y1}) is not a move to a neighbour')
        elif water[y0, x0] and not step_is_allowed(water, int(x0), int(y0), dx, dy):
            problems.append(f'step ({x0}, {y0}) -> ({x1}, {y1}) slips between two obstacles')
    return problems


@dataclass(frozen=True)
class SweepReport:
    """
    What the route sweeps, in square metres, with the tool-width footprint accounted for.

    Each coverage cell the route visits is swept whole: the boat passes its centre, and the
    cell is the tool width across.

    :ivar boat: the BoatGeometry the route was planned for (metres).
    :ivar areas: the map's SweepAreas: water, unsweepable (clearance, footprint), navigable.
    :ivar unreachable_m2: navigable water the boat cannot reach from its start.
    :ivar sweepable_m2: navigable water reachable from the start.
    :ivar swept_m2: the part of it the route sweeps.
    :ivar footprint_coverage: ``swept_m2 / sweepable_m2``.
    """

    boat: object
    areas: object
    unreachable_m2: float
    sweepable_m2: float
    swept_m2: float
    footprint_coverage: float

    def as_dict(self):
        """Return the JSON form: boat widths, the map's areas and the route's."""
        return {
            'tool_width_m': self.boat.tool_width_m,
            'hull_width_m': self.boat.hull_width_m,
            'safety_margin_m': self.boat.safety_margin_m,
            'clearance_m': self.boat.clearance_m,
            **self.areas.as_dict(),
            'unreachable_m2': self.unreachable_m2,
            'sweepable_m2': self.sweepable_m2,
            'swept_m2': self.swept_m2,
            'footprint_coverage': self.footprint_coverage,
        }


def measure_sweep(metrics, grid):
    """Return the SweepReport of a route from its RouteMetrics over ``grid`` (a CoverageGrid)."""
    cell_m2 = grid.cell_area_m2
    sweepable = metrics.reachable_water_cells * cell_m2
    swept = metrics.covered_water_cells * cell_m2
    return SweepReport(grid.boat, grid.areas, metrics.unreachable_water_cells * cell_m2,
                       sweepable, swept, swept / sweepable if sweepable else 0.0)


@dataclass(frozen=True)
class CoverageRoute:
    """
    A planned route with what is needed to judge it.

    :ivar planner: registry name of the planner that made it.
    :ivar start: (x, y) coverage cell the route starts in.
    :ivar connectivity: 4 or 8.
    :ivar cells: int array (N, 2) of (x, y) coverage cells in the order sailed.
    :ivar metrics: RouteMetrics of ``cells`` over the coverage grid (lengths in metres).
    :ivar unreachable_cells: int array (M, 2) of the navigable coverage cells the boat cannot
        reach.
    :ivar grid: the ``coverage_grid.CoverageGrid`` planned on; ``grid.lake_map`` places its
        cells in the map frame.
    :ivar sweep: SweepReport of the route.
    :ivar preparation_time_s: wall time of map preparation (inflation, coverage grid, the
        reachable water) before the planner ran, seconds.
    """

    planner: str
    start: tuple
    connectivity: int
    cells: np.ndarray
    metrics: RouteMetrics
    unreachable_cells: np.ndarray
    grid: object
    sweep: SweepReport
    preparation_time_s: float = 0.0

    def as_dict(self):
        """Return the JSON form: planner, start, grid, cells, metrics, sweep, unreachable."""
        coverage_map = self.grid.lake_map
        return {
            'planner': self.planner,
            'start': [int(v) for v in self.start],
            'connectivity': self.connectivity,
            'coverage_grid': {'width': coverage_map.width, 'height': coverage_map.height,
                              'cell_m': coverage_map.resolution,
                              'origin': list(coverage_map.origin)},
            'cells': self.cells.tolist(),
            'metrics': self.metrics.as_dict(),
            'sweep': self.sweep.as_dict(),
            'preparation_time_s': self.preparation_time_s,
            'unreachable_cells': self.unreachable_cells.tolist(),
        }

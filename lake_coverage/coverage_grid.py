"""
Map preparation for a boat with a size: shore clearance, and a coverage grid at the tool width.

The map's resolution is the mapper's choice; the boat brings three lengths of its own, metres:

- ``hull_width_m`` and ``safety_margin_m``: land is inflated by half the hull width plus the
  margin.  A map cell is *safe* when it is water and its centre lies at least that far from every
  cell that is not water (land or unknown, each taken as its whole square) and from the map's
  edge.  This is exact on the grid: the distances are measured to the squares, not to their
  centres.
- ``tool_width_m``: the width the boat sweeps, hence the lane spacing.  The coverage grid's cells
  are squares of that edge, laid from the map's origin.  A coverage cell is *navigable* when
  every map cell its square overlaps is safe, so whatever the boat sails between two neighbouring
  navigable cells stays on safe water, and a visited cell's whole square is swept water.

With all three at their defaults (tool and hull one map cell, no margin) the coverage grid is the
map's water grid itself, so the paper's lake is planned as in the paper.
"""

from dataclasses import asdict, dataclass
import math

from lake_coverage.errors import NoSweepableWater, PlanningInputError
from lake_coverage.maps import FREE, LakeMap, OCCUPIED
from lake_coverage.shore import shore_safe
import numpy as np
from scipy import ndimage

#: The largest coverage grid built, in cells: the map loader's default limit.  A tool far
#: narrower than the map's cells would otherwise ask for an enormous grid.
MAX_COVERAGE_CELLS = 25_000_000

# Lengths are compared with this slack, in cells, so that a tool of exactly two map cells is two
# map cells and not 1.9999999.
_SLACK = 1e-9

# Rows of map cells inflated at a time: bounds the memory of the distance transform.
_BAND_ROWS = 512


@dataclass(frozen=True)
class BoatGeometry:
    """
    The boat's widths and its clearance from land, metres.

    None for ``tool_width_m`` or ``hull_width_m`` means the map's resolution.
    """

    tool_width_m: object = None
    hull_width_m: object = None
    safety_margin_m: float = 0.0

    def resolved(self, resolution):
        """
        Return a BoatGeometry with every width a number, defaults taken from ``resolution``.

        :raises PlanningInputError: for a width that is not a positive finite number of metres,
            or a margin that is negative or not finite.
        """
        widths = {}
        for name in ('tool_width_m', 'hull_width_m'):
            value = getattr(self, name)
            value = float(resolution) if value is None else _metres(name, value)
            if not value > 0:
                raise PlanningInputError(f'{_LABELS[name]} must be more than 0 m, got {value:g}')
            widths[name] = value
        margin = _metres('safety_margin_m', self.safety_margin_m)
        if margin < 0:
            raise PlanningInputError(f'{_LABELS["safety_margin_m"]} must be 0 m or more, got '
                                     f'{margin:g}')
        return BoatGeometry(widths['tool_width_m'], widths['hull_width_m'], margin)

    @property
    def clearance_m(self):
        """How far the boat's centre keeps from land: half the hull width plus the margin."""
        return self.hull_width_m / 2.0 + self.safety_margin_m


_LABELS = {'tool_width_m': 'tool width (tool_width_m)',
           'hull_width_m': 'hull width (hull_width_m)',
           'safety_margin_m': 'safety margin (safety_margin_m)'}


def _metres(name, value):
    name = _LABELS[name]
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise PlanningInputError(f'{name} must be a number of metres, got {value!r}') from None
    if not math.isfinite(value):
        raise PlanningInputError(f'{name} must be a finite number of metres, got {value}')
    return value


def inflate_obstacles(water, clearance_cells):
    """
    Return the safe water: bool [y, x], water cells whose centre keeps ``clearance_cells`` away.

    The distance is from the cell's centre to the nearest square of a cell that is not water, or
    to the map's edge; a cell exactly ``clearance_cells`` away is safe.  A water cell's centre is
    at least half a cell from any other square, so a clearance of up to 0.5 leaves all the water.

    The distances come from a Euclidean distance transform on a lattice of half cells, which holds
    every cell centre and every corner and edge midpoint of the squares: the point of a square
    nearest to a cell centre is one of those, so the distance is exact.
    """
    water = np.asarray(water, dtype=bool)
    if clearance_cells <= 0.5 + _SLACK:
        return water.copy()
    height, width = water.shape
    halo = int(math.ceil(clearance_cells)) + 1
    # One cell of land round the map: the boat keeps clear of the map's edge too.
    padded = np.pad(water, 1, constant_values=False)
    safe = np.zeros_like(water)
    for top in range(0, height, _BAND_ROWS):
        bottom = min(top + _BAND_ROWS, height)
        # Rows of the padded grid: the band and every row within the clearance of it.
        first, last = max(top + 1 - halo, 0), min(bottom + 1 + halo, height + 2)
        band = ~padded[first:last]
        lattice = np.zeros((2 * band.shape[0] + 1, 2 * band.shape[1] + 1), dtype=bool)
        lattice[1::2, 1::2] = band
        # A lattice point lies in an obstacle's closed square when one of the (up to four)
        # cells round it is an obstacle: its 3 x 3 lattice neighbourhood holds exactly those.
        lattice = ndimage.binary_dilation(lattice, np.ones((3, 3), dtype=bool))
        distance = ndimage.distance_transform_edt(~lattice) * 0.5
        rows = slice(2 * (top + 1 - first) + 1, 2 * (bottom + 1 - first), 2)
        centres = distance[rows, 3:-2:2]
        safe[top:bottom] = water[top:bottom] & (centres >= clearance_cells - _SLACK)
    return safe


@dataclass(frozen=True)
class SweepAreas:
    """
    Where the boat can and cannot sweep, square metres; computed from the grids alone.

    :ivar water_m2: all water on the map.
    :ivar clearance_m2: water within the clearance of land or of the map's edge.
    :ivar footprint_m2: safe water that no whole tool-width cell of safe water covers.
    :ivar unsweepable_m2: ``clearance_m2 + footprint_m2``: water the boat cannot sweep.
    :ivar navigable_m2: the squares of all navigable coverage cells.
    """

    water_m2: float
    clearance_m2: float
    footprint_m2: float
    unsweepable_m2: float
    navigable_m2: float

    def as_dict(self):
        """Return the areas as a plain dictionary (for JSON)."""
        return asdict(self)


@dataclass(frozen=True)
class CoverageGrid:
    """
    The grid a planner covers: cells of the tool width over the map, navigable or not.

    :ivar navigable: bool [y, x] over coverage cells, OccupancyGrid order like the map.
    :ivar lake_map: the coverage grid as a LakeMap (0 navigable, 100 not), at the tool width
        and with the map's origin, so ``geometry.cell_centres`` gives map-frame poses.
    :ivar safe: bool [y, x] over map cells: the water that keeps the clearance.
    :ivar boat: the BoatGeometry, every width resolved to metres.
    :ivar cells_per_coverage_cell: tool width / map resolution (below 1 for a narrow tool).
    :ivar areas: SweepAreas of this grid.
    """

    navigable: np.ndarray
    lake_map: LakeMap
    safe: np.ndarray
    boat: BoatGeometry
    cells_per_coverage_cell: float
    areas: SweepAreas

    @property
    def cell_area_m2(self):
        """Return the area of one coverage cell, square metres."""
        return self.boat.tool_width_m ** 2

    @property
    def is_map_grid(self):
        """Tell whether coverage cells are the map's own cells (tool width = resolution)."""
        return _is_one_map_cell(self.cells_per_coverage_cell)

    def coverage_cell_of(self, map_cell):
        """Return the (x, y) coverage cell holding the centre of an (x, y) map cell."""
        x, y = map_cell
        ratio = self.cells_per_coverage_cell
        return (int(math.floor((x + 0.5) / ratio + _SLACK)),
                int(math.floor((y + 0.5) / ratio + _SLACK)))


def build_coverage_grid(lake_map, boat=None, max_cells=MAX_COVERAGE_CELLS):
    """
    Inflate the land of ``lake_map`` for ``boat`` and lay the coverage grid over its water.

    :param boat: a BoatGeometry; None for the defaults (everything one map cell, no margin).
    :raises PlanningInputError: for a bad width or margin, or a coverage grid of more than
        ``max_cells`` cells.
    """
    boat = (boat or BoatGeometry()).resolved(lake_map.resolution)
    resolution = lake_map.resolution
    ratio = boat.tool_width_m / resolution
    height, width = lake_map.occupancy.shape
    columns = int(math.ceil(width / ratio - _SLACK))
    rows = int(math.ceil(height / ratio - _SLACK))
    if columns * rows > max_cells:
        raise PlanningInputError(
            f'a tool width of {boat.tool_width_m:g} m on a map of {resolution:g} m cells makes a '
            f'coverage grid of {columns} x {rows} = {columns * rows:,} cells, more than the '
            f'{max_cells:,} allowed; use a wider tool or a coarser map')
    water = lake_map.water
    safe = inflate_obstacles(water, boat.clearance_m / resolution)
    if lake_map.shore is not None:
        safe = shore_safe(safe, lake_map.shore, boat.clearance_m, resolution)
    if _is_one_map_cell(ratio):
        # Coverage cells are the map's cells: each overlaps only itself.
        navigable = safe
    else:
        navigable = _fully_safe_cells(safe, ratio, columns, rows)
        if ratio < 1.0:
            # A coverage cell's centre lies anywhere in its map cell, and that map cell's
            # centre keeping the clearance does not make every point of it keep it.
            navigable = _centres_keep_clearance(navigable, water, resolution,
                                                boat.tool_width_m, boat.clearance_m)
        if lake_map.shore is not None:
            # Lanes join the coverage cells' centres, which the map cells' crosses do not hold.
            navigable = shore_safe(navigable, lake_map.shore, boat.clearance_m,
                                   boat.tool_width_m)
    occupancy = np.where(navigable, FREE, OCCUPIED).astype(np.int8)
    areas = _sweep_areas(water, safe, navigable, resolution, boat.tool_width_m)
    return CoverageGrid(navigable, LakeMap(occupancy, boat.tool_width_m, lake_map.origin), safe,
                        boat, ratio, areas)


def _is_one_map_cell(ratio):
    return abs(ratio - 1.0) <= _SLACK


def require_sweepable(grid, water):
    """
    Raise NoSweepableWater when the map has water but the boat can sweep none of it.

    :param grid: the CoverageGrid of the map.
    :param water: bool [y, x], the map's water.
    """
    if water.any() and not grid.navigable.any():
        raise NoSweepableWater(
            f'no water is sweepable: no {grid.boat.tool_width_m:g} m tool cell fits on water '
            f'that keeps {grid.boat.clearance_m:g} m (half the hull width plus the safety '
            f'margin) from land and the map edge')


def _fully_safe_cells(safe, ratio, columns, rows):
    """Return bool [rows, columns]: coverage cells whose square overlaps only safe map cells."""
    height, width = safe.shape
    # Summed-area table of unsafe map cells, with a zero row and column in front.
    unsafe = np.zeros((height + 1, width + 1), dtype=np.int64)
    unsafe[1:, 1:] = np.cumsum(np.cumsum(~safe, axis=0), axis=1)

    def spans(count, limit):
        # Map cells [first, last) that the open interval (i * ratio, (i + 1) * ratio) meets.
        edges = np.arange(count + 1) * ratio
        first = np.floor(edges[:-1] + _SLACK).astype(np.int64)
        last = np.ceil(edges[1:] - _SLACK).astype(np.int64)
        inside = last <= limit
        return np.minimum(first, limit), np.minimum(last, limit), inside

    x_first, x_last, x_inside = spans(columns, width)
    y_first, y_last, y_inside = spans(rows, height)
    ys0, ys1 = y_first[:, None], y_last[:, None]
    counts = (unsafe[ys1, x_last[None, :]] - unsafe[ys0, x_last[None, :]]
              - unsafe[ys1, x_first[None, :]] + unsafe[ys0, x_first[None, :]])
    return (counts == 0) & y_inside[:, None] & x_inside[None, :]


def _centres_keep_clearance(navigable, water, resolution, tool_width, clearance_m):
    """
    Return ``navigable`` without the coverage cells whose centre is nearer land than clearance.

    For coverage cells smaller than map cells.  Every point of a map cell is within half its
    diagonal of the cell's centre, so a map cell whose centre keeps the clearance and half a
    diagonal more holds only centres that keep the clearance; the centres in other map cells are
    measured, to the squares of the land cells round them and to the map's edge.
    """
    rows, columns = np.nonzero(navigable)
    if len(rows) == 0 or clearance_m <= 0.0:
        return navigable
    centres = (np.column_stack([columns, rows]) + 0.5) * tool_width
    cells = np.minimum(np.floor(centres / resolution).astype(np.int64),
                       np.array(water.shape[::-1]) - 1)
    sure = inflate_obstacles(water, clearance_m / resolution + math.sqrt(0.5))
    measured = np.flatnonzero(~sure[cells[:, 1], cells[:, 0]])
    if len(measured) == 0:
        return navigable
    points, cells = centres[measured] / resolution, cells[measured]
    reach = int(math.ceil(clearance_m / resolution)) + 1
    # Land beyond the map's edge: the boat keeps clear of the edge too.
    padded = np.pad(water, reach, constant_values=False)
    nearest = np.full(len(points), np.inf)
    for dy in range(-reach, reach + 1):
        for dx in range(-reach, reach + 1):
            x0, y0 = cells[:, 0] + dx, cells[:, 1] + dy
            land = ~padded[y0 + reach, x0 + reach]
            gap_x = np.maximum(0.0, np.maximum(x0 - points[:, 0], points[:, 0] - (x0 + 1)))
            gap_y = np.maximum(0.0, np.maximum(y0 - points[:, 1], points[:, 1] - (y0 + 1)))
            nearest = np.where(land, np.minimum(nearest, np.hypot(gap_x, gap_y)), nearest)
    too_near = measured[nearest * resolution < clearance_m - _SLACK]
    kept = navigable.copy()
    kept[rows[too_near], columns[too_near]] = False
    return kept


def _sweep_areas(water, safe, navigable, resolution, tool_width):
    cell_m2 = resolution ** 2
    water_m2 = float(water.sum()) * cell_m2
    clearance_m2 = float((water & ~safe).sum()) * cell_m2
    navigable_m2 = float(navigable.sum()) * tool_width ** 2
    # Navigable squares lie inside safe water and do not overlap, so their area is a part of it;
    # the clamp only absorbs rounding.
    footprint_m2 = max(water_m2 - clearance_m2 - navigable_m2, 0.0)
    return SweepAreas(water_m2, clearance_m2, footprint_m2, clearance_m2 + footprint_m2,
                      navigable_m2)

"""
What the map does not show: seeded obstacles for a lake's truth map, for tests and demos.

``add_obstacles`` places ``count`` obstacles in a lake's water, from a seed:

- moored boats: rectangles ``size_m`` long and a third as wide, at any heading, near the shore
  (within three lengths of land) where the lake has such water;
- buoys: discs a quarter of ``size_m`` across (at least one cell), anywhere on the water;
- reed patches: a few overlapping discs about ``size_m`` across, grown from the shore.

Kinds take turns: boat, buoy, reeds, boat, ...  A cell is an obstacle when its centre is in
one.  No obstacle covers a keep-clear disc round ``start`` (``size_m`` in radius), so the boat
can set off; nothing stops obstacles from sealing off water, which the replanning must report.
Each obstacle takes at least one cell no other took; when no water is left for one, no more
are placed.
"""

from dataclasses import dataclass
import math

from lake_coverage.errors import PlanningInputError
from lake_coverage.maps import FREE, LakeMap, OCCUPIED
import numpy as np
from scipy import ndimage

KINDS = ('moored boat', 'buoy', 'reed patch')


@dataclass(frozen=True)
class Obstacle:
    """
    One obstacle: its kind, its centre in map-frame metres, and the map cells it made land.

    :ivar cells: int (N, 2) of (x, y) map cells, water in the map and land in the truth.
    """

    kind: str
    centre_m: tuple
    cells: np.ndarray


def _cell_centres_m(lake_map, xs, ys):
    resolution = lake_map.resolution
    return (xs + 0.5) * resolution, (ys + 0.5) * resolution


def add_obstacles(lake_map, count, size_m, seed, start=None, clear_radius_m=None):
    """
    Return (the truth LakeMap, [Obstacle, ...]): ``lake_map`` with ``count`` obstacles.

    Fewer when the water runs out: every obstacle's cells are cells no earlier one took.

    Positions are in the map's grid metres (origin at its lower-left corner); the map's yaw
    does not matter.  The same map, count, size and seed give the same truth.

    :param start: (x, y) map cell kept clear, or None.
    :param clear_radius_m: the radius of the disc round ``start``'s centre kept clear, metres;
        None: ``size_m`` (at least one cell).
    :raises PlanningInputError: for a negative count, a size that is not a positive number of
        metres, or a map without water.
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
        raise PlanningInputError(f'obstacle count must be a whole number, 0 or more, got '
                                 f'{count!r}')
    if not (isinstance(size_m, (int, float)) and math.isfinite(size_m) and size_m > 0):
        raise PlanningInputError(f'obstacle size must be a positive number of metres, got '
                                 f'{size_m!r}')
    water = lake_map.water
    if not water.any():
        raise PlanningInputError('the map has no water to put obstacles in')
    rng = np.random.default_rng(seed)
    resolution = lake_map.resolution
    # Metres from each water cell's centre to the nearest land cell (the map edge is land).
    padded = np.pad(water, 1, constant_values=False)
    to_land = ndimage.distance_transform_edt(padded)[1:-1, 1:-1] * resolution
    keep_clear = np.zeros_like(water)
    if start is not None:
        ys, xs = np.indices(water.shape)
        cx, cy = _cell_centres_m(lake_map, xs, ys)
        sx, sy = (start[0] + 0.5) * resolution, (start[1] + 0.5) * resolution
        radius = size_m if clear_radius_m is None else clear_radius_m
        keep_clear = np.hypot(cx - sx, cy - sy) <= max(radius, resolution)
    candidates = {
        'moored boat': water & (to_land <= 3 * size_m) & (to_land > size_m / 3),
        'buoy': water & (to_land > size_m / 4),
        'reed patch': water & (to_land <= 1.5 * resolution),
    }
    occupancy = lake_map.occupancy.copy()
    obstacles = []
    for index in range(count):
        kind = KINDS[index % len(KINDS)]
        pool = candidates[kind] & ~keep_clear
        if not pool.any():
            pool = water & ~keep_clear
        if not pool.any():
            break
        ys, xs = np.nonzero(pool)
        pick = int(rng.integers(len(xs)))
        centre = _cell_centres_m(lake_map, xs[pick], ys[pick])
        inside = _shape(kind, centre, size_m, resolution, rng, water.shape)
        cells = inside & water & ~keep_clear & (occupancy == FREE)
        if not cells.any():
            # Too small to hold a cell centre, or on cells earlier obstacles took: one cell
            # of its own, the picked one if it is still water, else another of the pool (or of
            # the water, when the pool has none left).
            if occupancy[ys[pick], xs[pick]] != FREE:
                free = (occupancy == FREE) & ~keep_clear
                ys, xs = np.nonzero(pool & free)
                if not len(xs):
                    ys, xs = np.nonzero(water & free)
                if not len(xs):
                    # Every cell outside the keep-clear disc is land already.
                    break
                pick = int(rng.integers(len(xs)))
                centre = _cell_centres_m(lake_map, xs[pick], ys[pick])
            cells = np.zeros_like(water)
            cells[ys[pick], xs[pick]] = True
        occupancy[cells] = OCCUPIED
        cell_ys, cell_xs = np.nonzero(cells)
        obstacles.append(Obstacle(kind, (float(centre[0]), float(centre[1])),
                                  np.column_stack([cell_xs, cell_ys]).astype(np.int64)))
    return LakeMap(occupancy, resolution, lake_map.origin), obstacles


def _shape(kind, centre, size_m, resolution, rng, shape):
    """Return bool [y, x]: the cells whose centres lie in one obstacle of ``kind``."""
    reach = 1.5 * size_m + resolution
    x0, y0 = centre
    height, width = shape
    columns = np.arange(max(0, int((x0 - reach) / resolution)),
                        min(width, int((x0 + reach) / resolution) + 1))
    rows = np.arange(max(0, int((y0 - reach) / resolution)),
                     min(height, int((y0 + reach) / resolution) + 1))
    inside = np.zeros(shape, dtype=bool)
    if not len(columns) or not len(rows):
        return inside
    gx, gy = np.meshgrid((columns + 0.5) * resolution, (rows + 0.5) * resolution)
    dx, dy = gx - x0, gy - y0
    if kind == 'moored boat':
        heading = rng.uniform(0.0, math.pi)
        along = dx * math.cos(heading) + dy * math.sin(heading)
        across = -dx * math.sin(heading) + dy * math.cos(heading)
        part = (np.abs(along) <= size_m / 2) & (np.abs(across) <= size_m / 6)
    elif kind == 'buoy':
        part = np.hypot(dx, dy) <= max(size_m / 8, resolution / 2)
    else:
        part = np.zeros_like(dx, dtype=bool)
        for _ in range(3):
            offset = rng.normal(0.0, size_m / 4, 2)
            radius = rng.uniform(size_m / 4, size_m / 2)
            part |= np.hypot(dx - offset[0], dy - offset[1]) <= radius
    inside[np.ix_(rows, columns)] = part
    return inside

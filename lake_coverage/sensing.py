"""
The boat's sensor: what it sees of the real lake (the truth map) from where it is.

A ``Sensor`` sees the truth's cells whose centres are within ``range_m`` of the boat, within
its field of view about the heading, and in line of sight: land hides what lies behind it,
and the first land cell on a line is itself seen.  ``Observations`` keeps what has been seen,
as an OccupancyGrid-style int8 grid (UNKNOWN where nothing was seen), and merges it into the
map the planner knows.

``LakeSensing`` puts the two together for a boat, and looks only where a look can change the
map the planner knows: within range of a cell where the truth and the map differ that has not
been seen yet.  Every other look is kept and made when the observed grid itself is asked for,
so that grid is always what every look would have seen.
"""

from array import array
import math

from lake_coverage.errors import PlanningInputError
from lake_coverage.geometry import centres_on_water, map_point_to_grid
from lake_coverage.maps import FREE, LakeMap, UNKNOWN
import numpy as np

#: The most points the lines of sight of a ``Sensor`` may take: about 2 pi r^3 for a reach
#: of r cells, worked out once and again at each look from off a cell's centre.  A reach of
#: 100 cells takes 6.2 million, 0.5 GB and 8 s to make; this allows up to about 117 cells.
MAX_LINE_POINTS = 10_000_000


class SensorRangeError(PlanningInputError):
    """A sensor range that reaches too many cells of its map for its lines of sight."""


def longest_sensor_range_m(resolution):
    """Return the longest sensor range, metres, on a map of ``resolution`` m cells."""
    # In thousandths of a cell, down: a Sensor of this range is always made.
    cells = math.floor(1000.0 * (MAX_LINE_POINTS / (2.0 * math.pi)) ** (1.0 / 3.0)) / 1000.0
    return cells * resolution


def check_same_grid(lake_map, other, name='the truth map'):
    """
    Raise PlanningInputError unless ``other`` (a truth, an observation) is on ``lake_map``'s grid.

    :param name: what ``other`` is, for the message.
    :raises PlanningInputError: naming what differs: size, resolution or origin.
    """
    if other.occupancy.shape != lake_map.occupancy.shape:
        raise PlanningInputError(
            f'{name} is {other.width} x {other.height} cells, the map '
            f'{lake_map.width} x {lake_map.height}: they must be the same grid')
    if not math.isclose(other.resolution, lake_map.resolution, rel_tol=1e-9):
        raise PlanningInputError(f'{name} has {other.resolution:g} m cells, the map '
                                 f'{lake_map.resolution:g} m: they must be the same grid')
    if not np.allclose(other.origin, lake_map.origin, atol=1e-9):
        raise PlanningInputError(f"{name}'s origin is {tuple(other.origin)}, the "
                                 f"map's {tuple(lake_map.origin)}: they must be the same grid")


def known_map(lake_map, observed):
    """Return ``lake_map`` with ``observed`` (int8 [y, x], UNKNOWN where unseen) over it."""
    occupancy = np.where(observed != UNKNOWN, observed, lake_map.occupancy).astype(np.int8)
    return LakeMap(occupancy, lake_map.resolution, lake_map.origin, lake_map.shore)


class Sensor:
    """A range sensor with a field of view and line of sight over a truth LakeMap."""

    def __init__(self, truth, range_m, fov_deg=360.0):
        """
        Make the sensor of a truth map.

        A range beyond the map's diagonal sees every cell of the map, and its lines of sight
        are worked out to the diagonal only.

        :raises PlanningInputError: for a range that is not a positive number of metres, or a
            field of view outside (0, 360] degrees.
        :raises SensorRangeError: for a range that reaches more cells of the map than
            ``MAX_LINE_POINTS`` allows (``longest_sensor_range_m``).
        """
        if not (isinstance(range_m, (int, float)) and math.isfinite(range_m) and range_m > 0):
            raise PlanningInputError(f'sensor range must be a positive number of metres, got '
                                     f'{range_m!r}')
        if not (isinstance(fov_deg, (int, float)) and 0 < fov_deg <= 360):
            raise PlanningInputError(f'sensor field of view must be more than 0 and at most '
                                     f'360 degrees, got {fov_deg!r}')
        self.truth = truth
        # The truth's water, once: each look reads a few thousand cells of it.
        self._water = truth.water
        self.range_m = float(range_m)
        self.fov_rad = math.radians(fov_deg)
        resolution = truth.resolution
        # No two cell centres of the map are further apart than its diagonal.
        diagonal_m = math.hypot(*truth.occupancy.shape) * resolution
        reach_m = min(self.range_m, diagonal_m)
        line_points = 2.0 * math.pi * (reach_m / resolution) ** 3
        if line_points > MAX_LINE_POINTS:
            raise SensorRangeError(
                f'sensor range {range_m:g} m reaches {reach_m / resolution:,.0f} cells of '
                f'{resolution:g} m' + (' (the diagonal of the map)' if reach_m < self.range_m
                                       else '') +
                f': its lines of sight would take about {line_points:,.0f} points, over the '
                f'{MAX_LINE_POINTS:,} allowed; on this map the range may be up to '
                f'{longest_sensor_range_m(resolution):,.1f} m: give a shorter range, or a map '
                'of coarser cells')
        reach = int(math.ceil(reach_m / resolution)) + 1
        offsets = np.arange(-reach, reach + 1)
        self._dx, self._dy = (a.ravel() for a in np.meshgrid(offsets, offsets))
        # Points along each line, half a cell apart: enough to meet every cell it crosses
        # but a corner's sliver.
        self._steps = max(2, int(math.ceil(2.0 * reach_m / resolution)))
        # From a cell's centre, where the sail loop always looks from, the lines are the same
        # everywhere: the cells in range, and the cells each line's points fall in, relative
        # to the boat's cell, are worked out once.
        near = np.hypot(self._dx, self._dy) * resolution <= reach_m
        self._near_dx, self._near_dy = self._dx[near], self._dy[near]
        self._near_bearing = np.arctan2(self._near_dy, self._near_dx)
        fractions = np.arange(1, self._steps) / self._steps
        line_dx = np.floor(0.5 + np.outer(self._near_dx, fractions)).astype(np.int64)
        line_dy = np.floor(0.5 + np.outer(self._near_dy, fractions)).astype(np.int64)
        checked = ~(((line_dx == self._near_dx[:, None]) & (line_dy == self._near_dy[:, None]))
                    | ((line_dx == 0) & (line_dy == 0)))
        # Each line's distinct cells once: (line, dx, dy), flat, for one gather per look.
        line = np.repeat(np.arange(len(self._near_dx)), checked.sum(axis=1))
        cells = np.unique(np.column_stack([line, line_dx[checked], line_dy[checked]]), axis=0)
        self._line_of, self._line_cell_dx, self._line_cell_dy = cells.T

    def visible(self, x, y, yaw):
        """
        Return int (N, 2): the (x, y) truth cells seen from map-frame (x, y) metres, facing yaw.

        The cell the boat is in is always seen.
        """
        truth = self.truth
        resolution = truth.resolution
        gx, gy = map_point_to_grid(x, y, truth.origin)
        cx, cy = int(math.floor(gx / resolution)), int(math.floor(gy / resolution))
        if abs(gx - (cx + 0.5) * resolution) < 1e-9 * resolution and \
                abs(gy - (cy + 0.5) * resolution) < 1e-9 * resolution:
            return self._visible_from_centre(cx, cy, yaw - truth.origin[2])
        return self._visible_from(x, y, yaw)

    def _visible_from_centre(self, cx, cy, heading):
        """``visible`` from the centre of cell (cx, cy), with the lines worked out once."""
        truth = self.truth
        height, width = truth.occupancy.shape
        xs, ys = cx + self._near_dx, cy + self._near_dy
        keep = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
        if self.fov_rad < 2 * math.pi - 1e-9:
            off = np.abs((self._near_bearing - heading + math.pi) % (2 * math.pi) - math.pi)
            keep &= (off <= self.fov_rad / 2) | ((self._near_dx == 0) & (self._near_dy == 0))
        qx = np.clip(cx + self._line_cell_dx, 0, width - 1)
        qy = np.clip(cy + self._line_cell_dy, 0, height - 1)
        land = ~self._water[qy, qx]
        blocked = np.bincount(self._line_of[land], minlength=len(xs)) > 0
        seen = keep & ~blocked
        return np.column_stack([xs[seen], ys[seen]]).astype(np.int64)

    def _visible_from(self, x, y, yaw):
        """``visible`` from anywhere: each line's points worked out for this position."""
        truth = self.truth
        resolution = truth.resolution
        gx, gy = map_point_to_grid(x, y, truth.origin)
        heading = yaw - truth.origin[2]
        cx, cy = int(math.floor(gx / resolution)), int(math.floor(gy / resolution))
        xs, ys = cx + self._dx, cy + self._dy
        height, width = truth.occupancy.shape
        inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
        xs, ys = xs[inside], ys[inside]
        ex, ey = (xs + 0.5) * resolution - gx, (ys + 0.5) * resolution - gy
        distance = np.hypot(ex, ey)
        keep = distance <= self.range_m
        if self.fov_rad < 2 * math.pi - 1e-9:
            bearing = np.arctan2(ey, ex) - heading
            off = np.abs((bearing + math.pi) % (2 * math.pi) - math.pi)
            keep &= off <= self.fov_rad / 2
        keep |= (xs == cx) & (ys == cy)
        xs, ys = xs[keep], ys[keep]
        if not len(xs):
            return np.zeros((0, 2), dtype=np.int64)
        # Line of sight: a point of the line short of the target in a land cell hides it.
        fractions = np.arange(1, self._steps) / self._steps
        px = gx + np.outer((xs + 0.5) * resolution - gx, fractions)
        py = gy + np.outer((ys + 0.5) * resolution - gy, fractions)
        qx = np.clip(np.floor(px / resolution).astype(np.int64), 0, width - 1)
        qy = np.clip(np.floor(py / resolution).astype(np.int64), 0, height - 1)
        own = (qx == xs[:, None]) & (qy == ys[:, None])
        start = (qx == cx) & (qy == cy)
        blocked = (~self._water[qy, qx]) & ~own & ~start
        seen = ~blocked.any(axis=1)
        return np.column_stack([xs[seen], ys[seen]]).astype(np.int64)


class Observations:
    """
    What the boat has seen of the truth, and the map the planner knows from it.

    :ivar grid: int8 [y, x]: UNKNOWN where nothing was seen, else the truth's occupancy.
    """

    def __init__(self, lake_map):
        """Start with nothing seen, over the grid of ``lake_map`` (the map the boat was given)."""
        self.lake_map = lake_map
        self.grid = np.full(lake_map.occupancy.shape, UNKNOWN, dtype=np.int8)

    def add(self, truth, cells):
        """
        Record the truth at ``cells`` (int (N, 2) of (x, y)); return (new land, new water).

        New land counts the cells seen as land that the known map had as water (obstacles
        found); new water, the cells seen as water that it had as land.
        """
        if not len(cells):
            return 0, 0
        xs, ys = cells[:, 0], cells[:, 1]
        seen = self.grid[ys, xs]
        before = np.where(seen != UNKNOWN, seen == FREE, self.lake_map.occupancy[ys, xs] == FREE)
        truth_here = truth.occupancy[ys, xs]
        self.grid[ys, xs] = truth_here
        after = truth_here == FREE
        return int((before & ~after).sum()), int((~before & after).sum())

    @property
    def known_water(self):
        """Bool [y, x]: water as known now: what was seen, else what the map says."""
        seen = self.grid != UNKNOWN
        return np.where(seen, self.grid == 0, self.lake_map.water)

    def known_map(self):
        """Return the LakeMap the planner knows: the map with what was seen over it."""
        return known_map(self.lake_map, self.grid)

    def found(self):
        """Return (obstacles found, water found): bool [y, x] grids against the map."""
        seen = self.grid != UNKNOWN
        return seen & (self.grid != 0) & self.lake_map.water, \
            seen & (self.grid == 0) & ~self.lake_map.water


class LakeSensing:
    """
    A boat's view of the real lake beside the map it was given: for the node and the sail loop.

    A look can change the map the planner knows only where it sees a cell that it had not seen
    and where the truth's occupancy differs from the map's.  ``sense`` therefore looks at once
    only where such a cell is within the sensor's reach; it keeps every other look and makes
    it when the observed grid is asked for (``observations``, ``observed_map``).  The grid is
    then what every look would have seen, and ``known_map`` and ``found`` are the same as
    after every look: the looks kept see only cells where the truth and the map agree.

    :ivar truth: the real lake (the map itself when none is given): what the sensor sees and
        where the boat must never go.
    """

    #: Cells of differing occupancy whose reach is counted in one pass, bounding its memory.
    _COUNT_CHUNK = 4096
    #: Looks kept at most; more are made at once, so a boat sailing for days keeps little.
    _KEPT_LOOKS = 100_000

    def __init__(self, lake_map, truth, range_m, fov_deg=360.0):
        """
        Watch ``truth`` from a boat on ``lake_map``; they must be the same grid.

        :raises PlanningInputError: for a truth on another grid, or a bad sensor.
        """
        check_same_grid(lake_map, truth)
        self.lake_map = lake_map
        self.truth = truth
        self.sensor = Sensor(truth, range_m, fov_deg)
        self._observations = Observations(lake_map)
        self._kept_looks = array('d')
        # A look from anywhere in a cell sees cells whose centres are within the range of a
        # point of it: within range + half a diagonal of its centre.  The sensor's square of
        # offsets, a cell wider than its range each way, holds them all.
        resolution = lake_map.resolution
        dx, dy = self.sensor._dx, self.sensor._dy
        inside = np.hypot(dx, dy) * resolution <= \
            self.sensor.range_m + resolution * (math.sqrt(0.5) + 1e-9)
        self._reach_dx, self._reach_dy = dx[inside], dy[inside]
        self._differs = truth.occupancy != lake_map.occupancy
        # [y, x]: how many unseen cells of differing occupancy are within reach of each cell.
        self._unseen_differing = np.zeros(lake_map.occupancy.shape, dtype=np.int32)
        differing = np.argwhere(self._differs)[:, ::-1]
        for begin in range(0, len(differing), self._COUNT_CHUNK):
            flat = self._reach_of(differing[begin:begin + self._COUNT_CHUNK])
            self._unseen_differing += np.bincount(
                flat, minlength=self._unseen_differing.size).reshape(
                    self._unseen_differing.shape).astype(np.int32)

    def _reach_of(self, cells):
        """Return the flat [y, x] indices of the cells within reach of each of ``cells``."""
        height, width = self._unseen_differing.shape
        xs = (cells[:, 0:1] + self._reach_dx[None, :]).ravel()
        ys = (cells[:, 1:2] + self._reach_dy[None, :]).ravel()
        inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
        return ys[inside] * width + xs[inside]

    def sense(self, x, y, yaw, sensor=None):
        """
        Look from map-frame (x, y) metres facing ``yaw``; tell whether it saw anything new.

        New is a cell seen as land that the known map had as water, or water it had as land.

        :param sensor: another Sensor of the same truth (a contact sensor), to look with at
            once; None for the boat's own.
        """
        if sensor is None:
            gx, gy = map_point_to_grid(x, y, self.lake_map.origin)
            resolution = self.lake_map.resolution
            cx, cy = int(math.floor(gx / resolution)), int(math.floor(gy / resolution))
            height, width = self._unseen_differing.shape
            if 0 <= cx < width and 0 <= cy < height and not self._unseen_differing[cy, cx]:
                if self._kept_looks[-3:].tolist() != [x, y, yaw]:
                    self._kept_looks.extend((x, y, yaw))
                    if len(self._kept_looks) > 3 * self._KEPT_LOOKS:
                        self._make_kept_looks()
                return False
            sensor = self.sensor
        cells = sensor.visible(x, y, yaw)
        if len(cells):
            xs, ys = cells[:, 0], cells[:, 1]
            first_seen = (self._observations.grid[ys, xs] == UNKNOWN) & self._differs[ys, xs]
            if first_seen.any():
                np.subtract.at(self._unseen_differing.ravel(),
                               self._reach_of(cells[first_seen]), 1)
        new_land, new_water = self._observations.add(self.truth, cells)
        return bool(new_land or new_water)

    @property
    def observations(self):
        """Return the Observations of every look, the kept ones made now."""
        self._make_kept_looks()
        return self._observations

    def _make_kept_looks(self):
        kept = self._kept_looks
        for begin in range(0, len(kept), 3):
            self._observations.add(self.truth, self.sensor.visible(*kept[begin:begin + 3]))
        del kept[:]

    def known_map(self):
        """Return the LakeMap the planner knows: the map with what was seen over it."""
        return self._observations.known_map()

    def found(self):
        """Return (obstacles found, water found): bool [y, x] grids against the map."""
        return self._observations.found()

    def observed_map(self):
        """Return what was seen as a LakeMap: UNKNOWN where nothing was, the truth elsewhere."""
        return LakeMap(self.observations.grid.copy(), self.lake_map.resolution,
                       self.lake_map.origin)

    def sweepable_on(self, grid_map):
        """
        Return bool [y, x] over a counting grid: the cells whose centre is the truth's water.

        The real lake's water as progress counts it on a grid of another cell size or angle.
        """
        return centres_on_water(grid_map, self.truth)

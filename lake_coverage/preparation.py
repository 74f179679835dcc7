"""Map preparation: from a LakeMap and a start cell to the problem a planner solves."""

from dataclasses import dataclass

from lake_coverage.errors import PlanningCancelled, PlanningInputError
import numpy as np
from scipy import ndimage


@dataclass(frozen=True)
class CoverageProblem:
    """
    What a planner gets: where it may go, where it starts, how it moves.

    :ivar water: bool [y, x], every water cell of the map.
    :ivar reachable: bool [y, x], the water cells the boat can reach from ``start``.
    :ivar start: (x, y) grid cell the route begins at, always reachable.
    :ivar connectivity: 4 or 8 neighbours per step.
    :ivar should_stop: called now and then while planning; when it returns True the planner
        raises PlanningCancelled.
    :ivar lanes_along_x: True: sweep lanes along the grid's x axis, for a planner that would
        otherwise choose the axis itself (``cell_boustrophedon``); the others sweep along x.
    :ivar lane_worth: what a planner that weighs its tours by revisits and lanes
        (``cell_boustrophedon``) charges per lane sailed, in revisits; None for its own
        constant.  ``sailed_plan`` gives the boat model's price (``boat_model.lane_worth_cells``).
    """

    water: np.ndarray
    reachable: np.ndarray
    start: tuple
    connectivity: int
    should_stop: object = None
    lanes_along_x: bool = False
    lane_worth: object = None

    def check_stop(self):
        """Raise PlanningCancelled if the caller asked the planner to stop."""
        if self.should_stop is not None and self.should_stop():
            raise PlanningCancelled('planning was cancelled')

    @property
    def unreachable(self):
        """Bool [y, x]: water the boat cannot reach from the start."""
        return self.water & ~self.reachable


def reachable_from(water, start):
    """
    Return the water cells connected to ``start``.

    Under the no-corner-slip rule a diagonal step is allowed only next to a water cell that joins
    the same two cells by straight steps, so 8-connected reachability equals 4-connected
    reachability and one labelling serves both.
    """
    labels, _ = ndimage.label(water)
    x, y = start
    return labels == labels[y, x]


def default_start(water):
    """
    Choose the start when the user gives none: a corner of the largest body of water.

    It is the first cell of that body in image order (top row first, then left to right), which
    on the paper's lake is the paper's own start, its top-left corner.
    """
    labels, count = ndimage.label(water)
    if count == 0:
        raise PlanningInputError('the map has no water cells (occupancy 0) to cover')
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    largest = labels == int(np.argmax(sizes))
    rows = np.flatnonzero(largest.any(axis=1))
    top = int(rows[-1])
    left = int(np.flatnonzero(largest[top])[0])
    return left, top


def check_start(water, start):
    """Raise PlanningInputError unless ``start`` is a water cell inside the map."""
    height, width = water.shape
    try:
        x, y = (int(v) for v in start)
    except (TypeError, ValueError):
        raise PlanningInputError(f'start must be two integers (x, y), got {start!r}') from None
    if (x, y) != tuple(start):
        raise PlanningInputError(f'start must be two integers (x, y), got {start!r}')
    if not (0 <= x < width and 0 <= y < height):
        raise PlanningInputError(
            f'start ({x}, {y}) is outside the map, whose cells run from (0, 0) to '
            f'({width - 1}, {height - 1})')
    if not water[y, x]:
        raise PlanningInputError(f'start ({x}, {y}) is not water (it is land or unknown)')
    return x, y


def prepare_problem(water, start=None, connectivity=4, should_stop=None, lanes_along_x=False,
                    lane_worth=None):
    """Build the CoverageProblem for a water grid and an optional start cell."""
    water = np.asarray(water, dtype=bool)
    if connectivity not in (4, 8):
        raise PlanningInputError(f'connectivity must be 4 or 8, got {connectivity!r}')
    if not water.any():
        raise PlanningInputError('the map has no water cells (occupancy 0) to cover')
    start = default_start(water) if start is None else check_start(water, start)
    return CoverageProblem(water, reachable_from(water, start), start, connectivity, should_stop,
                           lanes_along_x, lane_worth)

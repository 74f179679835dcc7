"""
Sailing zigzag passes on a water grid: lanes, lane changes, rocks and transits.

A pass is a list of lanes, (row, first column, last column), swept one after another in
alternate directions.  The builder turns passes into route cells: a lane change is one
straight or diagonal step when two lanes end at most one column apart, else the boat runs
along the longer lane to the shorter one's end; a rock inside a lane is sailed round through
the lane beside it; anything else (reaching a pass, a lane change a shore makes awkward) is a
straight line where the water allows and a shortest path (``search.shortest_path``) where not.
"""

from lake_coverage.geometry import line_cells
from lake_coverage.search import shortest_path, step_is_allowed
import numpy as np

_EMPTY = np.zeros(0, dtype=np.int64)
#: Steps checked one by one, not by numpy: most lane changes are one or two steps, and numpy's
#: calls cost more than a few cells' checks.
_FEW_STEPS = 8


class RouteBuilder:
    """The route as it grows: the boat's position and the cells sailed so far, in pieces."""

    def __init__(self, problem, reachable, start):
        self.problem = problem
        self.reachable = reachable
        self.connectivity = problem.connectivity
        self.here = tuple(start)
        self.xs = [np.array([start[0]])]
        self.ys = [np.array([start[1]])]

    def append(self, xs, ys):
        if len(xs):
            self.xs.append(np.asarray(xs, dtype=np.int64))
            self.ys.append(np.asarray(ys, dtype=np.int64))
            self.here = (int(xs[-1]), int(ys[-1]))

    def move_to(self, target):
        """Sail a shortest path to ``target``."""
        if target == self.here:
            return
        xs, ys = self._between(self.here, target)
        self.append(np.append(xs, target[0]), np.append(ys, target[1]))

    def _between(self, here, there):
        """Return the cells strictly between ``here`` and ``there`` on a shortest path."""
        dx, dy = there[0] - here[0], there[1] - here[1]
        if (max(abs(dx), abs(dy)) == 1
                and (self.connectivity == 8 or abs(dx) + abs(dy) == 1)
                and step_is_allowed(self.reachable, here[0], here[1], dx, dy)):
            return _EMPTY, _EMPTY
        if self.connectivity == 8:
            # In open water the straight line is a shortest path: max(|dx|, |dy|) steps.
            line = line_cells(here, there)
            if self._steps_allowed(line[:, 0], line[:, 1]):
                return line[1:-1, 0], line[1:-1, 1]
        path = shortest_path(self.reachable, here, there, self.connectivity,
                             self.problem.check_stop)
        inner = np.asarray(path[1:-1], dtype=np.int64).reshape(-1, 2)
        return inner[:, 0], inner[:, 1]

    def zigzag(self, lanes, rightwards, turn_back_at=None):
        """
        Sweep ``lanes``, a list of (row, first column, last column) in order, as one zigzag.

        The first lane runs rightwards if ``rightwards``; the lanes then alternate, except that
        after lane ``turn_back_at`` the boat sails back along it, so the zigzag ends on the
        other side (see ``zigzag_ends``).
        """
        previous = None
        for index, (row, low, high) in enumerate(lanes):
            self.problem.check_stop()
            begin, end = (low, high) if rightwards else (high, low)
            if previous is None:
                self.move_to((begin, row))
            else:
                self._lane_change(previous, (begin, row), rightwards)
            step = 1 if rightwards else -1
            xs = np.arange(begin + step, end + step, step) if begin != end else _EMPTY
            self._sail_lane(xs, row)
            previous = (end, row)
            if index == turn_back_at:
                xs = np.arange(end - step, begin - step, -step) if begin != end else _EMPTY
                self._sail_lane(xs, row)
                previous = (begin, row)
                continue
            rightwards = not rightwards

    def _sail_lane(self, xs, row):
        """Sail along ``row`` through columns ``xs``, round any rock in the way."""
        water = self.reachable[row, xs]
        if water.all():
            self.append(xs, np.full(len(xs), row))
            return
        land = np.flatnonzero(~water)
        # Runs of water between rocks: sail each, and hop round the rock to the next.
        breaks = np.flatnonzero(np.diff(land) > 1)
        run_starts = np.concatenate([[land[0]], land[breaks + 1]])
        run_ends = np.concatenate([land[breaks], [land[-1]]])
        done = 0
        for first, last in zip(run_starts.tolist(), run_ends.tolist()):
            self.append(xs[done:first], np.full(first - done, row))
            self._hop((int(xs[last + 1]), row))
            done = last + 2
        self.append(xs[done:], np.full(len(xs) - done, row))

    def _hop(self, target):
        """Sail round a rock to ``target`` in the same lane: beside it if open, else round."""
        (x, row), (target_x, _) = self.here, target
        step = 1 if target_x > x else -1
        widen = 0 if self.connectivity == 8 else 1
        columns = np.arange(x + step * (1 - widen), target_x + step * widen, step)
        for other in (row - 1, row + 1):
            xs = np.concatenate([[x], columns, [target_x]])
            ys = np.concatenate([[row], np.full(len(columns), other), [row]])
            if self._steps_allowed(xs, ys):
                self.append(xs[1:], ys[1:])
                return
        self.move_to(target)

    def _lane_change(self, end, begin, rightwards):
        """
        Sail from the end of one lane to the beginning of the next.

        ``rightwards`` is the next lane's direction.  One step joins the lanes when their ends
        are in the same column, or, with 8 neighbours, one column apart (diagonally);
        otherwise the boat runs along the longer lane to reach the shorter one's end.  If that
        is not open water all the way (the lanes are not neighbours), a shortest path is taken.
        """
        (end_x, row), (begin_x, next_row) = end, begin
        arrived = -1 if rightwards else 1
        offset = (begin_x - end_x) * arrived
        diagonal = 1 if self.connectivity == 8 else 0
        if abs(next_row - row) != 1:
            xs = ys = None
        elif abs(offset) <= diagonal:
            xs, ys = _EMPTY, _EMPTY
        elif offset > 0:
            # The next lane reaches further: step onto it and run out to its end.
            xs = np.arange(end_x + diagonal * arrived, begin_x, arrived)
            ys = np.full(len(xs), next_row)
        else:
            # The next lane is shorter: run back along this one to beside its end.
            xs = np.arange(end_x - arrived, begin_x + (diagonal - 1) * arrived, -arrived)
            ys = np.full(len(xs), row)
        if xs is not None and self._steps_allowed(np.concatenate([[end_x], xs, [begin_x]]),
                                                  np.concatenate([[row], ys, [next_row]])):
            self.append(np.append(xs, begin_x), np.append(ys, next_row))
        else:
            self.move_to(begin)

    def _steps_allowed(self, xs, ys):
        """Tell whether the cells (xs, ys) are water and each step between them allowed."""
        reachable = self.reachable
        height, width = reachable.shape
        if len(xs) <= _FEW_STEPS:
            return self._few_steps_allowed(xs.tolist(), ys.tolist())
        if xs.min() < 0 or ys.min() < 0 or xs.max() >= width or ys.max() >= height:
            return False
        if not reachable[ys, xs].all():
            return False
        dx, dy = np.diff(xs), np.diff(ys)
        if np.any(np.maximum(np.abs(dx), np.abs(dy)) > 1):
            return False
        diagonal = (dx != 0) & (dy != 0)
        if not diagonal.any():
            return True
        if self.connectivity == 4:
            return False
        x0, y0 = xs[:-1][diagonal], ys[:-1][diagonal]
        x1, y1 = xs[1:][diagonal], ys[1:][diagonal]
        return bool(np.all(reachable[y0, x1] | reachable[y1, x0]))

    def _few_steps_allowed(self, xs, ys):
        """Tell, as ``_steps_allowed`` does, for lists of a few cells, step by step."""
        reachable = self.reachable
        height, width = reachable.shape
        if not (0 <= xs[0] < width and 0 <= ys[0] < height and reachable[ys[0], xs[0]]):
            return False
        for x, y, next_x, next_y in zip(xs, ys, xs[1:], ys[1:]):
            dx, dy = next_x - x, next_y - y
            if max(abs(dx), abs(dy)) > 1 or (dx and dy and self.connectivity == 4) or \
                    not step_is_allowed(reachable, x, y, dx, dy):
                return False
        return True

    def cells(self):
        """Return the route so far as an int array (N, 2) of (x, y) cells."""
        return np.column_stack([np.concatenate(self.xs), np.concatenate(self.ys)])


def zigzag_ends(lanes, rightwards, turned_back):
    """
    Return (first cell, last cell) of a zigzag over ``lanes`` starting ``rightwards``.

    ``turned_back`` tells whether it sails back along one lane, which swaps the side it ends on.
    """
    row, low, high = lanes[0]
    begin = (low if rightwards else high, row)
    row, low, high = lanes[-1]
    last_rightwards = (rightwards == (len(lanes) % 2 == 1)) != turned_back
    return begin, (high if last_rightwards else low, row)


def chebyshev(a, b):
    """Return the Chebyshev distance between two cells: the steps of an 8-connected path."""
    return max(abs(a[0] - b[0]), abs(a[1] - b[1]))


def pass_ends(zigzag_pass):
    """Return (first cell, last cell) of a pass (lanes, rightwards, turn_back_at)."""
    lanes, rightwards, turn_back_at = zigzag_pass
    return zigzag_ends(lanes, rightwards, turn_back_at is not None)

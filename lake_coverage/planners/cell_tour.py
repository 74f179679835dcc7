"""
The ways to sweep one boustrophedon cell, and the tour that orders the cells of a lake.

Choosing the order of the cells and the way into each is a generalised travelling salesman
problem: ``CellTour`` builds a tour greedily (nearest entry, neighbours first) and improves it
by local search (best way per cell, 2-opt, Or-opt), then gives the tour the best ways for its
order exactly (dynamic programming).  A tour of a few cells is searched exhaustively, and one of
a dozen by moves that re-choose every way.  Its cost counts the cells a route sails
twice: the transits between cells (Chebyshev distance, the steps of an 8-connected line) and
what each way of sweeping costs inside its cell (``CellSweeps.passes``).
"""

import itertools

from lake_coverage.planners.route_builder import chebyshev, pass_ends
import numpy as np

#: The internal cost of a way to sweep that must not be chosen.
_NEVER = 1e9


class CellSweeps:
    """
    The ways to sweep each cell, as lists of zigzag passes, with where each begins and ends.

    A cell is swept *through* (one zigzag from its bottom lane to its top lane or back) or
    *out and back* (a zigzag over one half of each lane away from an end, then one over the
    other halves back to it, so the boat ends where it began).  Either may sail back once
    along its shortest lane, which moves its end to the other side.  That makes 8 ways through
    and 16 out and back (``VARIANTS``); sailing any of them backwards makes 48 *modes*.
    """

    VARIANTS = 24

    def __init__(self, decomposition, reachable):
        self.decomposition = decomposition
        self.reachable = reachable
        self.rows = decomposition.rows.tolist()
        self.first = decomposition.first.tolist()
        self.last = decomposition.last.tolist()
        count = len(decomposition.cells)
        self._lanes = {}
        self.entry_x = np.zeros((count, self.VARIANTS), dtype=np.int64)
        self.entry_y = np.zeros((count, self.VARIANTS), dtype=np.int64)
        self.exit_x = np.zeros((count, self.VARIANTS), dtype=np.int64)
        self.exit_y = np.zeros((count, self.VARIANTS), dtype=np.int64)
        self.extra = np.zeros((count, self.VARIANTS), dtype=np.float64)
        #: Lanes each way sails, a lane sailed back included: the way's turns, about twice it.
        self.lane_passes = np.zeros((count, self.VARIANTS), dtype=np.int64)
        for cell in range(count):
            single_lane = len(decomposition.cells[cell]) == 1
            for variant in range(self.VARIANTS):
                if single_lane and variant >= 8:
                    # Out and back along one lane is the same as through: never choose it.
                    self.entry_x[cell, variant] = self.entry_x[cell, variant % 8]
                    self.entry_y[cell, variant] = self.entry_y[cell, variant % 8]
                    self.exit_x[cell, variant] = self.exit_x[cell, variant % 8]
                    self.exit_y[cell, variant] = self.exit_y[cell, variant % 8]
                    self.extra[cell, variant] = _NEVER
                    self.lane_passes[cell, variant] = self.lane_passes[cell, variant % 8]
                    continue
                passes, internal = self.passes(cell, variant)
                (entry, _), (_, exit_) = pass_ends(passes[0]), pass_ends(passes[-1])
                self.entry_x[cell, variant], self.entry_y[cell, variant] = entry
                self.exit_x[cell, variant], self.exit_y[cell, variant] = exit_
                self.extra[cell, variant] = internal
                self.lane_passes[cell, variant] = sum(
                    len(lanes) + (turn_back_at is not None) for lanes, _, turn_back_at in passes)

    def lanes(self, cell, from_bottom, half=None):
        """
        Return the lanes of a cell from the ``from_bottom`` end, as (row, first, last).

        ``half`` 0 keeps the left half of each lane (the middle cell of an odd one included),
        1 the right half (empty halves left out), None the whole lane.
        """
        key = (cell, from_bottom, half)
        if key in self._lanes:
            return self._lanes[key]
        members = self.decomposition.cells[cell]
        if not from_bottom:
            members = members[::-1]
        lanes = []
        self._lanes[key] = lanes
        for segment in members:
            row, low, high = self.rows[segment], self.first[segment], self.last[segment]
            if half is not None:
                middle = self._middle(row, low, high)
                low, high = (low, middle - 1) if half == 0 else (middle, high)
            if low <= high:
                lanes.append((row, low, high))
        return lanes

    def _middle(self, row, low, high):
        """Return where to split a lane in halves: its middle, moved off any rock."""
        middle = low + (high - low + 2) // 2
        if middle > high or (self.reachable[row, middle] and self.reachable[row, middle - 1]):
            return middle
        lane = self.reachable[row, low:high + 1]
        # Both cells either side of the split must be water; rocks are a few cells wide.
        both = np.flatnonzero(lane[1:] & lane[:-1]) + 1 + low
        if len(both) == 0:
            return high + 1
        return int(both[np.argmin(np.abs(both - middle))])

    def passes(self, cell, variant):
        """
        Return (passes, internal cost) of one way to sweep ``cell``.

        Variant bits: 1 entered at the bottom lane, 2 at the left end, 4 the (first) pass sails
        back along its shortest lane; variants 8 to 23 are out and back, and 16 to 23 also
        sail back along the shortest lane of the way back.  A pass is (lanes, rightwards,
        turn_back_at) for ``RouteBuilder.zigzag``.  The internal cost counts the cells sailed
        twice that the way itself makes: at lane changes, along the lane sailed back, and on
        the hop from the end of the way out to the start of the way back.
        """
        from_bottom, from_left = bool(variant & 1), bool(variant & 2)
        if variant < 8:
            lanes = self.lanes(cell, from_bottom)
            turn_back, cost = _turn_back(lanes, variant & 4)
            return [(lanes, from_left, turn_back)], cost + _lane_change_cost(
                lanes, from_left, turn_back)
        out_turn, back_turn = variant & 4, variant & 16
        half = 0 if from_left else 1
        out_lanes = self.lanes(cell, from_bottom, half)
        back_lanes = self.lanes(cell, not from_bottom, 1 - half)
        if not out_lanes:
            # One cell wide: there is no right half to go out along; never choose this way.
            return [(self.lanes(cell, from_bottom), from_left, None)], _NEVER
        # The way out starts at the outer end of its first lane.
        out_turn_at, out_cost = _turn_back(out_lanes, out_turn)
        out_pass = (out_lanes, from_left, out_turn_at)
        out_cost += _lane_change_cost(*out_pass)
        if not back_lanes:
            return [out_pass], out_cost
        _, out_end = pass_ends(out_pass)
        row, low, high = back_lanes[0]
        # The way back starts at whichever end of its first lane is nearer.
        rightwards = chebyshev(out_end, (low, row)) <= chebyshev(out_end, (high, row))
        back_turn_at, back_cost = _turn_back(back_lanes, back_turn)
        back_pass = (back_lanes, rightwards, back_turn_at)
        back_cost += _lane_change_cost(*back_pass)
        hop = chebyshev(out_end, pass_ends(back_pass)[0])
        return [out_pass, back_pass], out_cost + back_cost + max(hop - 1, 0)


def _turn_back(lanes, wanted):
    """Return (index of the shortest lane, its length) if ``wanted``, else (None, 0)."""
    if not wanted or not lanes:
        return None, 0
    widths = [high - low for _, low, high in lanes]
    shortest = min(range(len(widths)), key=widths.__getitem__)
    return shortest, widths[shortest]


def _lane_change_cost(lanes, rightwards, turn_back_at):
    """
    Return the cells a zigzag sails twice at its lane changes.

    Where two lanes end d > 1 columns apart on the side the boat changes lanes, it runs d - 1
    cells along the longer one (see ``RouteBuilder._lane_change``).
    """
    # A plain loop: a cell has tens of lanes, too few for numpy to pay for its calls, and
    # this runs for each of the 24 ways of every cell.
    cost = 0
    previous_end = None
    for index, (_, low, high) in enumerate(lanes):
        # Lanes alternate, with one more swap after the lane sailed back.
        flips = index + (turn_back_at is not None and index > turn_back_at)
        begin, end = (low, high) if (flips % 2 == 0) == rightwards else (high, low)
        if previous_end is not None:
            cost += max(abs(begin - previous_end) - 1, 0)
        # The lane sailed back is left where it was begun.
        previous_end = begin if index == turn_back_at else end
    return cost


class CellTour:
    """
    The order to sweep the cells in, and the way each is swept.

    A generalised travelling salesman tour over the cells, built greedily and improved by
    local search.

    Each cell is swept in one of the 48 modes of ``CellSweeps``.  The cost of a tour is the
    sum of the Chebyshev distances from each cell's exit to the next one's entry (the cells a
    transit sails through, nearly all of them revisits) plus each mode's internal cost.
    """

    #: Distance evaluations the local search may spend, about rounds * cells^2.
    SEARCH_BUDGET = 4e6
    #: Tours of at most this many cells try every order (the first cell fixed).
    EXHAUSTIVE_CELLS = 6
    #: Tours of at most this many cells also try every single-cell move with the best ways for
    #: the whole new order, which takes a tour out of optima that need two changes at once.
    SMALL_TOUR_CELLS = 12
    #: Tours of at most this many cells get the exact best ways for their order.
    EXACT_MODES_CELLS = 20000
    #: Elements of the arrays by which 2-opt and Or-opt weigh many moves at once: big enough
    #: that a tour of a few hundred cells is weighed in a few numpy calls, small enough for a
    #: tour of thousands to take little memory.
    _ROWS_AT_ONCE = 1 << 14

    def __init__(self, sweeps, start, lane_cost=0.0):
        variants = CellSweeps.VARIANTS
        self.count = len(sweeps.entry_x)
        # Modes below VARIANTS sail a variant forwards, the others backwards.
        self.entry_x = np.concatenate([sweeps.entry_x, sweeps.exit_x], axis=1)
        self.entry_y = np.concatenate([sweeps.entry_y, sweeps.exit_y], axis=1)
        self.exit_x = np.concatenate([sweeps.exit_x, sweeps.entry_x], axis=1)
        self.exit_y = np.concatenate([sweeps.exit_y, sweeps.entry_y], axis=1)
        self.revisits = np.concatenate([sweeps.extra, sweeps.extra], axis=1)
        self.lane_passes = np.concatenate([sweeps.lane_passes, sweeps.lane_passes], axis=1)
        # What the search minimises: revisits, plus ``lane_cost`` for each lane sailed.
        self.extra = self.revisits + lane_cost * self.lane_passes
        modes = np.arange(2 * variants)
        self.reversed_mode = np.broadcast_to((modes + variants) % (2 * variants),
                                             (self.count, 2 * variants))
        self.mode_count = 2 * variants
        self.start = tuple(start)

    def distance(self, from_x, from_y, to_x, to_y):
        return np.maximum(np.abs(from_x - to_x), np.abs(from_y - to_y))

    def greedy(self, neighbours, first_cell):
        """Return (cells, modes): each step the nearest entry of an unswept neighbour, else any."""
        swept = np.zeros(self.count, dtype=bool)
        order, modes = [], []
        here_x, here_y = self.start
        candidates = [first_cell]
        while len(order) < self.count:
            if candidates:
                pool = np.asarray(sorted(candidates), dtype=np.int64)
            else:
                # Nothing unswept touches the last cell: the unswept cell with the nearest
                # corner (the entries of the four plain ways through it), then its best mode.
                pool = np.flatnonzero(~swept)
                corner = self.distance(here_x, here_y, self.entry_x[pool, :4],
                                       self.entry_y[pool, :4])
                pool = pool[[int(np.argmin(corner)) // 4]]
            cost = self.distance(here_x, here_y, self.entry_x[pool],
                                 self.entry_y[pool]) + self.extra[pool]
            best = int(np.argmin(cost))
            cell, mode = int(pool[best // self.mode_count]), best % self.mode_count
            swept[cell] = True
            order.append(cell)
            modes.append(mode)
            here_x, here_y = self.exit_x[cell, mode], self.exit_y[cell, mode]
            candidates = [other for other in neighbours[cell] if not swept[other]]
        return np.asarray(order, dtype=np.int64), np.asarray(modes, dtype=np.int64)

    def cost(self, order, modes):
        """Return what the tour costs, in cells sailed twice (see the class docstring)."""
        entry_x, entry_y = self.entry_x[order, modes], self.entry_y[order, modes]
        exit_x, exit_y = self.exit_x[order, modes], self.exit_y[order, modes]
        transits = self.distance(exit_x[:-1], exit_y[:-1], entry_x[1:], entry_y[1:]).sum()
        first = self.distance(self.start[0], self.start[1], entry_x[0], entry_y[0])
        return float(transits + first + self.extra[order, modes].sum())

    def expected_revisits(self, order, modes):
        """Return the tour's cells sailed twice, without any lane cost."""
        transits = self.cost(order, modes) - self.extra[order, modes].sum()
        return float(transits + self.revisits[order, modes].sum())

    def improve(self, order, modes, rounds=50, check=None):
        """
        Improve the tour by local search until no move helps (or ``rounds`` rounds).

        Moves: the best mode of each cell given its neighbours in the tour, 2-opt (sailing a
        stretch of the tour backwards) and Or-opt (moving one to three cells elsewhere).  The
        first cell stays first.
        """
        order, modes = order.copy(), modes.copy()
        # Each round costs about (cells)^2 distance evaluations, vectorised per cell; bound
        # the rounds so that the search stays linear in practice on lakes of many cells.
        rounds = max(1, min(rounds, int(self.SEARCH_BUDGET / max(len(order), 1) ** 2)))
        lengths = (1, 2, 3) if len(order) <= 1000 else (1,)
        for _ in range(rounds):
            if check is not None:
                check()
            improved = self._best_modes(order, modes)
            improved |= self._two_opt(order, modes)
            for length in lengths:
                moved, order, modes = self._or_opt(order, modes, length)
                improved |= moved
            if not improved:
                break
        count = len(order)
        if count <= 1 or count > self.EXACT_MODES_CELLS:
            return order, modes
        # Exact for the order, so never worse than the modes local search chose.
        best_modes, best_cost = self.best_modes_for(order)
        if count <= self.EXHAUSTIVE_CELLS:
            for rest in itertools.permutations(order[1:].tolist()):
                candidate = np.asarray([order[0], *rest], dtype=np.int64)
                candidate_modes, cost = self.best_modes_for(candidate)
                if cost < best_cost - 1e-9:
                    order, best_modes, best_cost = candidate, candidate_modes, cost
        elif count <= self.SMALL_TOUR_CELLS:
            order, best_modes = self._move_with_best_modes(order, best_modes, best_cost, check)
        return order, best_modes

    def best_modes_for(self, order):
        """
        Return (modes, cost): the ways to sweep the cells of ``order`` that make it cheapest.

        A shortest path through one layer of modes per cell (dynamic programming), exact for
        the order given; about cells * modes^2 distance evaluations.
        """
        first = order[0]
        cost = self.distance(self.start[0], self.start[1], self.entry_x[first],
                             self.entry_y[first]) + self.extra[first]
        columns = np.arange(self.mode_count)
        choices = []
        for previous, cell in zip(order[:-1].tolist(), order[1:].tolist()):
            step = self.distance(self.exit_x[previous][:, None], self.exit_y[previous][:, None],
                                 self.entry_x[cell][None, :], self.entry_y[cell][None, :])
            total = cost[:, None] + step
            choice = np.argmin(total, axis=0)
            choices.append(choice)
            cost = total[choice, columns] + self.extra[cell]
        mode = int(np.argmin(cost))
        modes = [mode]
        for choice in reversed(choices):
            mode = int(choice[mode])
            modes.append(mode)
        return np.asarray(modes[::-1], dtype=np.int64), float(cost.min())

    def _move_with_best_modes(self, order, modes, cost, check):
        """Move single cells elsewhere, with the best ways for each new order, while it helps."""
        improved = True
        while improved:
            improved = False
            for index, position in itertools.permutations(range(1, len(order)), 2):
                if check is not None:
                    check()
                candidate = np.insert(np.delete(order, index), position, order[index])
                candidate_modes, candidate_cost = self.best_modes_for(candidate)
                if candidate_cost < cost - 1e-9:
                    order, modes, cost = candidate, candidate_modes, candidate_cost
                    improved = True
        return order, modes

    def _best_modes(self, order, modes):
        improved = False
        count = len(order)
        all_modes = np.arange(self.mode_count)
        for index in range(count):
            cell = order[index]
            if index == 0:
                before_x, before_y = self.start
            else:
                before_x = self.exit_x[order[index - 1], modes[index - 1]]
                before_y = self.exit_y[order[index - 1], modes[index - 1]]
            cost = self.distance(before_x, before_y, self.entry_x[cell], self.entry_y[cell])
            cost = cost + self.extra[cell]
            if index + 1 < count:
                after = order[index + 1], modes[index + 1]
                cost = cost + self.distance(self.exit_x[cell], self.exit_y[cell],
                                            self.entry_x[after], self.entry_y[after])
            best = int(all_modes[np.argmin(cost)])
            if cost[best] < cost[modes[index]]:
                modes[index] = best
                improved = True
        return improved

    def _or_opt(self, order, modes, length):
        """
        Move stretches of ``length`` cells elsewhere in the tour where that shortens it.

        A stretch may also be put back the other way round.  The stretches are tried in tour
        order, each moved to its best place if that saves more than half a cell, as one loop
        over them would; while the tour does not change, the places of as many stretches as
        fill ``_ROWS_AT_ONCE`` array elements are weighed at once.  Returns (improved, order,
        modes).
        """
        improved = False
        index = 1
        while index + length <= len(order):
            count = len(order)
            # The tour's entries, exits and steps, gathered again after each move.
            exit_x, exit_y = self.exit_x[order, modes], self.exit_y[order, modes]
            entry_x, entry_y = self.entry_x[order, modes], self.entry_y[order, modes]
            steps = self.distance(exit_x[:-1], exit_y[:-1], entry_x[1:], entry_y[1:])
            # Cell p is followed by the entry at p + 1, over the step it replaces; the last
            # cell by nothing.
            following_x = np.append(entry_x[1:], 0.0)
            following_y = np.append(entry_y[1:], 0.0)
            replaced = np.append(steps, 0.0)
            joined = np.arange(count) < count - 1
            back = self.reversed_mode[order, modes]
            while index + length <= count:
                # Rows: the stretches that begin at ``starts``; columns: the cell p of the tour
                # without the stretch that it would follow.
                starts = np.arange(index, min(index + max(1, self._ROWS_AT_ONCE // count),
                                              count - length + 1))
                rows = np.arange(len(starts))
                tails = starts + length - 1
                before, after = starts - 1, starts + length
                inside = after < count
                after_in = np.minimum(after, count - 1)
                # What taking each stretch out saves: its two steps, less the bridge over it.
                bridge = np.where(inside, self.distance(exit_x[before], exit_y[before],
                                                        entry_x[after_in], entry_y[after_in]),
                                  0.0)
                saving = steps[before] + np.where(inside, steps[np.minimum(tails, count - 2)],
                                                  0.0) - bridge
                forwards = (entry_x[starts], entry_y[starts], exit_x[tails], exit_y[tails])
                tail_cells, head_cells = order[tails], order[starts]
                backwards = (self.entry_x[tail_cells, back[tails]],
                             self.entry_y[tail_cells, back[tails]],
                             self.exit_x[head_cells, back[starts]],
                             self.exit_y[head_cells, back[starts]])
                options = []
                for in_x, in_y, out_x, out_y in (forwards, backwards):
                    added = self.distance(exit_x[None, :], exit_y[None, :], in_x[:, None],
                                          in_y[:, None])
                    later = np.where(joined, self.distance(out_x[:, None], out_y[:, None],
                                                           following_x, following_y)
                                     - replaced, 0.0)
                    # Put after p = before, the stretch is followed by the cell after it.
                    later[rows, before] = np.where(inside, self.distance(
                        out_x, out_y, entry_x[after_in], entry_y[after_in]) - bridge, 0.0)
                    options.append(added + later)
                cost = np.minimum(options[0], options[1])
                columns = np.arange(count)
                cost[(columns >= starts[:, None]) & (columns <= tails[:, None])] = np.inf
                best = np.argmin(cost, axis=1)
                moving = np.flatnonzero(saving - cost[rows, best] > 0.5)
                if len(moving) == 0:
                    index = int(starts[-1]) + 1
                    continue
                row = int(moving[0])
                index, place = int(starts[row]), int(best[row])
                after = index + length
                flipped = options[1][row, place] < options[0][row, place]
                stretch = slice(index, after)
                cells, cell_modes = order[stretch].copy(), modes[stretch].copy()
                if flipped:
                    cell_modes = self.reversed_mode[cells, cell_modes][::-1]
                    cells = cells[::-1]
                kept_order = np.concatenate([order[:index], order[after:]])
                kept_modes = np.concatenate([modes[:index], modes[after:]])
                # ``place`` counts the stretch's cells when it lies beyond them.
                position = (place if place < index else place - length) + 1
                order = np.concatenate([kept_order[:position], cells, kept_order[position:]])
                modes = np.concatenate([kept_modes[:position], cell_modes,
                                        kept_modes[position:]])
                improved = True
                index += 1
                break
        return improved, order, modes

    def _two_opt(self, order, modes):
        """
        Apply improving reversals of order[i + 1 .. j]; return whether any was found.

        For each i in tour order the best j is taken if it saves more than half a cell, as one
        loop over i would; while the tour does not change, the reversals of as many values of
        i as fill ``_ROWS_AT_ONCE`` array elements are weighed at once.
        """
        improved = False
        count = len(order)
        index = 0
        columns = np.arange(count)
        while index < count - 1:
            # Gathered again after each reversal.
            exit_x, exit_y = self.exit_x[order, modes], self.exit_y[order, modes]
            entry_x, entry_y = self.entry_x[order, modes], self.entry_y[order, modes]
            reversed_modes = self.reversed_mode[order, modes]
            # Reversed, cell j is entered where it used to be left, and cell i + 1 left where
            # it used to be entered.
            new_entry_x = self.entry_x[order, reversed_modes]
            new_entry_y = self.entry_y[order, reversed_modes]
            new_exit_x = self.exit_x[order, reversed_modes]
            new_exit_y = self.exit_y[order, reversed_modes]
            # The step after each j, which a reversal up to j replaces; none after the last.
            old_after = np.append(self.distance(exit_x[:-1], exit_y[:-1], entry_x[1:],
                                                entry_y[1:]), 0.0)
            following_x, following_y = np.append(entry_x[1:], 0), np.append(entry_y[1:], 0)
            last = columns == count - 1
            while index < count - 1:
                # Rows: the values of i; columns: j, of which only those above i count.
                starts = np.arange(index, min(index + max(1, self._ROWS_AT_ONCE // count),
                                              count - 1))
                old = self.distance(exit_x[starts], exit_y[starts], entry_x[starts + 1],
                                    entry_y[starts + 1])
                new = self.distance(exit_x[starts, None], exit_y[starts, None],
                                    new_entry_x[None, :], new_entry_y[None, :])
                new_after = np.where(last, 0.0, self.distance(
                    new_exit_x[starts + 1, None], new_exit_y[starts + 1, None],
                    following_x[None, :], following_y[None, :]))
                gain = old[:, None] + old_after - new - new_after
                gain[columns <= starts[:, None]] = -np.inf
                best = np.argmax(gain, axis=1)
                reversing = np.flatnonzero(gain[np.arange(len(starts)), best] > 0.5)
                if len(reversing) == 0:
                    index = int(starts[-1]) + 1
                    continue
                row = int(reversing[0])
                index, end = int(starts[row]), int(best[row])
                stretch = slice(index + 1, end + 1)
                modes[stretch] = reversed_modes[stretch][::-1]
                order[stretch] = order[stretch][::-1]
                improved = True
                index += 1
                break
        return improved

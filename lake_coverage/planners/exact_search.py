"""
A bounded exact search for a route that visits every cell exactly once (a Hamiltonian path).

Small lakes, the paper's among them, often have one; a depth-first search with Warnsdorff's
rule and two prunings finds it in a few dozen steps, or gives up within a budget.
"""

from lake_coverage.search import step_is_allowed, steps_for
import numpy as np

#: How many search steps the exact search may take before it gives up.
EXACT_SEARCH_BUDGET = 2000


def exact_route(reachable, start, connectivity, budget=EXACT_SEARCH_BUDGET):
    """
    Search for a route from ``start`` that visits every reachable cell exactly once.

    A depth-first search that tries the neighbour with the fewest onward moves first
    (Warnsdorff's rule) and abandons a branch as soon as it cuts a cell off or leaves two cells
    that could only be the route's last.  Returns the route as a list of (x, y) cells, or None
    when none was found within ``budget`` search steps.
    """
    steps = steps_for(connectivity)
    cells = [(int(x), int(y)) for y, x in zip(*np.nonzero(reachable))]
    moves = {cell: [(cell[0] + dx, cell[1] + dy) for dx, dy in steps
                    if step_is_allowed(reachable, cell[0], cell[1], dx, dy)]
             for cell in cells}
    total = len(cells)
    start = tuple(start)
    # How many unvisited neighbours each cell has.
    free = {cell: len(moves[cell]) for cell in cells}
    visited = set()
    route = []
    budget_left = [budget]

    def enter(cell):
        visited.add(cell)
        route.append(cell)
        for other in moves[cell]:
            free[other] -= 1

    def leave(cell):
        visited.discard(cell)
        route.pop()
        for other in moves[cell]:
            free[other] += 1

    def hopeless(previous, head):
        # Only neighbours of the last two cells changed; an unvisited one among them that the
        # head cannot reach next and that has no free neighbour is cut off, and one with a
        # single way in can only be the last cell, of which there is one.
        dead_ends = 0
        for cell in set(moves[previous]) | set(moves[head]):
            if cell in visited:
                continue
            ways_in = free[cell] + (cell in moves[head])
            if ways_in == 0:
                return True
            if ways_in == 1:
                dead_ends += 1
        return dead_ends > 1 or not unvisited_stay_connected(head)

    def unvisited_stay_connected(head):
        remaining = total - len(visited)
        if remaining == 0:
            return True
        seen = {other for other in moves[head] if other not in visited}
        frontier = list(seen)
        while frontier:
            cell = frontier.pop()
            for other in moves[cell]:
                if other not in visited and other not in seen:
                    seen.add(other)
                    frontier.append(other)
        return len(seen) == remaining

    def extend():
        if len(route) == total:
            return True
        budget_left[0] -= 1
        if budget_left[0] < 0:
            return False
        head = route[-1]
        options = sorted((other for other in moves[head] if other not in visited),
                         key=free.__getitem__)
        for other in options:
            enter(other)
            if not hopeless(head, other) and extend():
                return True
            leave(other)
            if budget_left[0] < 0:
                return False
        return False

    enter(start)
    return list(route) if extend() else None

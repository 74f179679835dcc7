"""
Lower bounds on the revisits of any coverage route, from the shape of the water alone.

Some revisits no route can avoid.  A dead-end channel one cell wide must be left the way it
came in, and more generally so must any part of the water that hangs off the rest by a single
cell: a *pendant tree* of the move graph.  Such a tree of n cells costs at least n revisits
(each of its n links is crossed at least twice, and the boat arrives back where it entered),
unless the route starts or ends inside it.  Pruning leaves (cells with one neighbour left)
over and over finds every pendant tree.
"""

from lake_coverage.search import allowed_moves, step_is_allowed, steps_for
import numpy as np
from scipy import ndimage


def move_degrees(water, connectivity):
    """Return int [y, x]: how many allowed moves (see ``search``) leave each water cell."""
    water = np.asarray(water, dtype=bool)
    degree = np.zeros(water.shape, dtype=np.int64)
    for _, _, here, _, allowed in allowed_moves(water, connectivity):
        degree[here] += allowed
    return degree


def pendant_cells(water, connectivity):
    """
    Return bool [y, x]: the water cells that repeated leaf pruning removes.

    A cell is pruned when at most one of its moves leads to a cell not yet pruned.  The loop
    runs over pruned cells only; everything else is vectorised.
    """
    water = np.asarray(water, dtype=bool)
    degree = move_degrees(water, connectivity)
    pruned = np.zeros_like(water)
    steps = steps_for(connectivity)
    queue = [(int(x), int(y)) for y, x in np.argwhere(water & (degree <= 1))]
    while queue:
        x, y = queue.pop()
        if pruned[y, x]:
            continue
        pruned[y, x] = True
        for dx, dy in steps:
            nx, ny = x + dx, y + dy
            if not step_is_allowed(water, x, y, dx, dy) or pruned[ny, nx]:
                continue
            degree[ny, nx] -= 1
            if degree[ny, nx] <= 1:
                queue.append((nx, ny))
    return pruned


def forced_revisits(reachable, connectivity):
    """
    Return a lower bound on the revisits of any route covering ``reachable`` (bool [y, x]).

    The sum of the sizes of the pendant trees, less the two largest (where the route may start
    and end).  Trees are grouped by 8-neighbour touch, which can only merge two of them and so
    only lowers the bound.  When pruning removes everything (the water is itself a tree) the
    bound is 0.
    """
    reachable = np.asarray(reachable, dtype=bool)
    pruned = pendant_cells(reachable, connectivity)
    if not pruned.any() or pruned.sum() == reachable.sum():
        return 0
    labels, count = ndimage.label(pruned, structure=np.ones((3, 3), dtype=bool))
    sizes = np.sort(np.bincount(labels.ravel())[1:])
    return int(sizes[:-2].sum())

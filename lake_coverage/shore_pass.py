"""
The shore pass: the boat sails once round every shore of the water its route covers.

A lane that ends at the shore turns about there.  A boat that cannot pivot turns on a curve,
and its tool leaves the water between the curve and the shore unswept: with cells as wide as
the tool and a turning radius of half of it, about a quarter of a cell at every lane end
(docs/sailing.md).  Sailed round the shore one cell off land, the tool sweeps that strip.  A
cleaning boat may want the pass for its own sake too: what floats on a lake collects along its
shores.

The pass is made of coverage cells, and sailed by the sailing stage like the route:

- each ring of the covered water's outline (its outer shore, each island's) gives the cells
  just inside it, in order, with the water on the boat's left (``shore_rings``);
- the route visits every cell it covers, so it meets every ring: where it first does, it sails
  right round the ring and back to that cell, and goes on (``shore_loops``);
- its cells are then joined in straight legs where a leg keeps close to them
  (``pulled_points``): a straight shore in one leg, a shallow slope in few;
- a boat that can pivot pivots on the pass's convex corners, the left turns of its loop
  (``sailing``): a curve there cuts the corner, and the tool leaves the water's corner unswept.
"""

from lake_coverage.arrays import ragged_ranges
from lake_coverage.lanes import water_polygon
from lake_coverage.search import shortest_path
import numpy as np
import shapely
from shapely.geometry.polygon import orient


def shore_rings(covered):
    """
    Return the rings of the outline of ``covered``, each as the cells just inside it, in order.

    :param covered: bool [y, x], the cells the route covers (one 4-connected body of water).
    :returns: a list of int arrays (K, 2) of (x, y): the outer ring of each body first, then its
        islands'.  Each is a cycle, its last cell next to its first (which is not repeated), the
        water on the left of the way it runs.  Consecutive cells are 8-neighbours.
    """
    rings = []
    for polygon in shapely.get_parts(water_polygon(covered, 1.0)):
        polygon = orient(polygon, sign=1.0)
        for ring in [polygon.exterior, *polygon.interiors]:
            rings.append(_cells_inside(np.rint(np.asarray(ring.coords)).astype(np.int64)))
    return rings


def _cells_inside(corners):
    """Return the cell on the left of each unit edge of a closed axis-aligned ring, merged."""
    legs = np.diff(corners, axis=0)
    lengths = np.abs(legs).sum(axis=1)
    units = legs // np.maximum(lengths, 1)[:, None]
    owner, along = ragged_ranges(lengths)
    starts = corners[owner] + units[owner] * along[:, None]
    unit = units[owner]
    # The unit square on the left of the edge from p along u has its lowest corner at
    # p + min(u, 0) + min(n, 0), where n = (-u_y, u_x) is the edge's left normal.
    normal = np.column_stack([-unit[:, 1], unit[:, 0]])
    cells = starts + np.minimum(unit, 0) + np.minimum(normal, 0)
    # An edge that turns left keeps its cell (a convex corner of the water): merged, also
    # across the ring's closing edge.
    keep = np.any(cells != np.roll(cells, 1, axis=0), axis=1)
    return cells[keep] if keep.any() else cells[:1]


def shore_loops(cells, covered, sailed=None):
    """
    Return where the route ``cells`` meets each shore ring, and the loop it sails round it there.

    :param cells: int array (N, 2) of (x, y), the route; it covers ``covered`` (bool [y, x]),
        so it visits the cells of every ring of its outline (``shore_rings``).
    :param sailed: None, or bool [y, x]: the cells a boat has visited already, when ``cells``
        is the rest of a route after a replan.  Only a ring none of whose cells it has visited
        gets a loop.  The boat met the others already, and the pass went round each where it
        met it; a replan that cut a loop short does not sail it again from the start, which on
        a shore with many things found too late would begin it over and over.
    :returns: a list of (index, loop) pairs in the order of ``index``: the first cell of
        ``cells`` on the ring, and the ring's cells from it right round and back to it, with
        both ends.  A diagonal step of a ring beside no covered cell (where the water touches
        itself at a corner) is sailed round by a shortest path, so that consecutive cells of a
        loop are 8-neighbours with no corner slipped.  A ring the route does not meet (a route
        that left part of the water uncovered) has no loop.
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 2)
    rings = shore_rings(covered)
    width = covered.shape[1]
    flat = cells[:, 1] * width + cells[:, 0]
    # The first visit of each cell: unique keeps the first index of each value.
    visited, first = np.unique(flat, return_index=True)
    loops = []
    for ring in rings:
        if sailed is not None and sailed[ring[:, 1], ring[:, 0]].any():
            continue
        ring_flat = ring[:, 1] * width + ring[:, 0]
        where = np.searchsorted(visited, ring_flat)
        where = np.minimum(where, len(visited) - 1)
        seen = visited[where] == ring_flat
        if not seen.any():
            continue
        visits = np.where(seen, first[where], len(cells))
        at = int(np.argmin(visits))
        loops.append((int(visits[at]), _loop(np.vstack([ring[at:], ring[:at + 1]]), covered)))
    loops.sort(key=lambda pair: pair[0])
    return loops


def _loop(ring_cells, covered):
    """Return ``ring_cells`` with each corner-slipping diagonal step sailed round."""
    cells = [tuple(ring_cells[0])]
    for (x0, y0), (x1, y1) in zip(ring_cells[:-1].tolist(), ring_cells[1:].tolist()):
        if x0 != x1 and y0 != y1 and not (covered[y0, x1] or covered[y1, x0]):
            cells += shortest_path(covered, (x0, y0), (x1, y1), 8)[1:-1]
        cells.append((x1, y1))
    return _cells(cells)


def _cells(cells):
    return np.asarray(cells, dtype=np.int64).reshape(-1, 2)


#: How many points ahead a leg of ``pulled_points`` may reach: a longer straight is sailed as
#: legs of this many points in a line, which are then merged.
PULL_REACH = 64

#: ``pulled_points`` starts a chain of legs ahead of time every this many points of a loop,
#: and runs it at most two such stretches on.
PULL_STRETCH = 64


def pulled_points(points, legs_ok, tolerance):
    """
    Return the indices of ``points`` kept when a polyline is sailed in longer straight legs.

    From each kept point the next is the farthest of the ``PULL_REACH`` points after it whose
    leg passes within ``tolerance`` of every point it leaves out and is accepted by
    ``legs_ok(starts, ends)`` (a bool per leg).  Where none is, the next point is kept: the
    step to it is the polyline's own.  Kept points in a straight line are then merged, where
    their legs run on in the same direction (``merged_in_line``).

    Each step depends on the one before, and what costs is the call of ``legs_ok``, so the
    steps are made in rounds, one call a round.  Besides the chain from the first point, each
    round also steps chains started ahead, every ``PULL_STRETCH`` points.  The next step from
    a point is the same whichever chain reached it, so where the first chain reaches a point
    another chain went through, it follows that chain's steps: the result is that of one chain
    stepped alone.

    :param points: float (N, 2); the first and last are always kept.
    :returns: int array of increasing indices.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    last = len(points) - 1
    following = {}
    begins = range(PULL_STRETCH, last, PULL_STRETCH)
    ahead = [(begin, begin + 2 * PULL_STRETCH) for begin in begins]
    kept, at = [0], 0
    while True:
        while at in following:
            at = following[at]
            kept.append(at)
        if at >= last:
            break
        # A chain ahead stops where it has met a step made already, or run its stretches.
        ahead = [(head, stop) for head, stop in ahead
                 if head not in following and head < min(stop, last)]
        heads = list(dict.fromkeys([at] + [head for head, _ in ahead]))
        following.update(zip(heads, _next_kept(points, heads, legs_ok, tolerance)))
        ahead = [(following[head], stop) for head, stop in ahead]
    return merged_in_line(points, np.array(kept), legs_ok)


def _next_kept(points, heads, legs_ok, tolerance):
    """Return the point kept after each of ``heads`` (``pulled_points``), one ``legs_ok``."""
    last = len(points) - 1
    heads = np.asarray(heads, dtype=np.int64)
    # Row h, column j: the leg from head h to the point j + 1 after it.
    ends = heads[:, None] + np.arange(1, PULL_REACH + 1)[None, :]
    real = ends <= last
    ends = np.minimum(ends, last)
    legs = points[ends] - points[heads][:, None, :]
    spans = np.hypot(legs[..., 0], legs[..., 1])
    # Every candidate's leg against the points it leaves out: [h, j, i] for i < j.
    offsets = legs[:, None, :-1, :]
    spans_safe = np.maximum(spans, 1e-12)[:, :, None]
    across = np.abs(legs[:, :, None, 0] * offsets[..., 1]
                    - legs[:, :, None, 1] * offsets[..., 0]) / spans_safe
    along = (legs[:, :, None, 0] * offsets[..., 0]
             + legs[:, :, None, 1] * offsets[..., 1]) / spans_safe
    skipped = np.arange(PULL_REACH - 1)[None, :] < np.arange(PULL_REACH)[:, None]
    astray = skipped[None] & ((across > tolerance) | (along < -tolerance)
                              | (along > spans[:, :, None] + tolerance))
    owners, columns = np.nonzero(real & ~astray.any(axis=2) & (spans > 0))
    nexts = heads + 1
    if len(owners):
        candidates = ends[owners, columns]
        good = legs_ok(points[heads[owners]], points[candidates])
        # The farthest good candidate of each head.
        np.maximum.at(nexts, owners[good], candidates[good])
    return nexts.tolist()


def merged_in_line(points, kept, legs_ok):
    """Return ``kept`` without the points between two legs in one line, where ``legs_ok``."""
    if len(kept) <= 2:
        return kept
    legs = np.diff(points[kept], axis=0)
    lengths = np.hypot(legs[:, 0], legs[:, 1])
    cross = legs[:-1, 0] * legs[1:, 1] - legs[:-1, 1] * legs[1:, 0]
    dot = (legs[:-1] * legs[1:]).sum(axis=1)
    in_line = (np.abs(cross) <= 1e-9 * lengths[:-1] * lengths[1:]) & (dot > 0)
    if not in_line.any():
        return kept
    merged = kept[np.r_[True, ~in_line, True]]
    # A merged leg is checked again: the cells the boat counts along it are rounded from its
    # own ends, and need not be those of the legs it joins.
    spans = np.searchsorted(kept, merged)
    joined = np.flatnonzero(np.diff(spans) > 1)
    failed = joined[~legs_ok(points[merged[joined]], points[merged[joined + 1]])]
    if not len(failed):
        return merged
    restored = np.zeros(len(points), dtype=bool)
    restored[merged] = True
    for begin, end in zip(merged[failed], merged[failed + 1]):
        restored[kept[(kept > begin) & (kept < end)]] = True
    return np.flatnonzero(restored)

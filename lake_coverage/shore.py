"""
The surveyed shoreline as land: its segments, and the cells whose centres keep clear of it.

A map made by ``lake-coverage import`` is a raster of a polygon: a cell is water when its centre
is in the water, so a water cell's square may reach past the shoreline.  ``LakeMap.shore`` keeps
the polygon, and with it the clearance is measured from the real shoreline as well as from the
land cells' squares.
"""

import math

import numpy as np
from scipy import ndimage
import shapely


#: Up to this radius, in cells, ``_within`` dilates by a disk; beyond, it takes a distance
#: transform.  It is ``shore_safe``'s radius for a clearance of up to 3 cells.
DILATED_MAX_RADIUS = 4 * math.sqrt(2.0)


def segment_geometries(starts, ends):
    """
    Return shapely geometries from each of ``starts`` to each of ``ends`` (K, 2).

    Each is a LineString, or a Point where its two ends are the same (a pivot's piece, a
    shoreline's repeated vertex).  GEOS takes a line of no length to be invalid
    (libgeos/geos#710): an STRtree's ``dwithin`` query, a prepared predicate, finds nothing
    near one, nor one near what it is given (shapely 2.2.0, GEOS 3.14.1), though
    ``shapely.distance`` measures it.
    """
    starts = np.asarray(starts, dtype=np.float64).reshape(-1, 2)
    ends = np.asarray(ends, dtype=np.float64).reshape(-1, 2)
    pieces = shapely.linestrings(np.stack([starts, ends], axis=1))
    same = (starts == ends).all(axis=1)
    if same.any():
        pieces[same] = shapely.points(starts[same])
    return pieces


def shore_segments(shore):
    """
    Return the shoreline's segments (exteriors and holes) as an array of shapely geometries.

    Each is a LineString, or a Point where a ring repeats a vertex (``segment_geometries``).
    """
    pieces = []
    for polygon in getattr(shore, 'geoms', [shore]):
        for ring in [polygon.exterior, *polygon.interiors]:
            points = np.asarray(ring.coords)[:, :2]
            pieces.append(np.stack([points[:-1], points[1:]], axis=1))
    if not pieces:
        return np.array([], dtype=object)
    pieces = np.concatenate(pieces)
    return segment_geometries(pieces[:, 0], pieces[:, 1])


def shore_safe(safe, shore, clearance_m, resolution):
    """
    Return ``safe`` less the cells whose cross leaves ``shore`` or comes within the clearance.

    A cell's cross is the two lines through its centre to the middles of its sides: a route
    steps to a side neighbour along two half crosses, so its straight runs over the cells kept
    keep the clearance from the shoreline between the centres too, not only at them.  (Diagonal
    steps are measured by ``sailing.clear_corners``, and sailed round where they come closer.)
    Only the cells near the shoreline are measured: every shoreline point lies in a cell
    touched by a sample of the shoreline at a quarter cell or in a neighbour of one, and a cross
    lies in its cell, so a cross within the clearance is within reach of such a cell.

    :param safe: bool [y, x], the cells that keep the clearance from the land cells.
    :param shore: shapely (Multi)Polygon in grid metres.
    :param resolution: the cells' edge, metres: the map's, or the coverage grid's tool width.
    """
    height, width = safe.shape
    dense = shapely.get_coordinates(shapely.segmentize(shore.boundary, resolution / 4.0))
    touched = np.zeros((height + 2, width + 2), dtype=bool)
    cells = np.floor(dense / resolution).astype(np.int64) + 1
    inside = (cells[:, 0] >= 0) & (cells[:, 0] < width + 2) & (cells[:, 1] >= 0) \
        & (cells[:, 1] < height + 2)
    touched[cells[inside, 1], cells[inside, 0]] = True
    touched = ndimage.binary_dilation(touched, np.ones((3, 3), dtype=bool))[1:-1, 1:-1]
    reach = int(math.ceil(clearance_m / resolution)) + 1
    near = _within(touched, reach * math.sqrt(2.0))
    rows, columns = np.nonzero(safe & near)
    if not len(rows):
        return safe
    x, y = (columns + 0.5) * resolution, (rows + 0.5) * resolution
    half = resolution / 2.0
    # The cross of a cell: the two lines through its centre to the middles of its sides.  A
    # step to a side neighbour runs along two half crosses; a diagonal step is checked on its
    # own by ``sailing.clear_corners``.
    arms = np.array([[[-half, 0.0], [half, 0.0]], [[0.0, -half], [0.0, half]]])
    centres = np.column_stack([x, y])
    crosses = shapely.linestrings((centres[:, None, None, :] + arms[None]).reshape(-1, 2, 2))
    tree = shapely.STRtree(shore_segments(shore))
    found, distance = tree.query_nearest(crosses, return_distance=True)
    nearest = np.full(len(crosses), np.inf)
    np.minimum.at(nearest, found[0], distance)
    nearest = nearest.reshape(-1, 2).min(axis=1)
    keep = (nearest >= clearance_m - 1e-9) & shapely.contains_xy(shore, x, y)
    result = safe.copy()
    result[rows[~keep], columns[~keep]] = False
    return result


def _within(cells, radius):
    """
    Return the cells whose centre is within ``radius`` cells of a True cell's centre.

    A small radius dilates by the disk of the cell offsets within it: 0.22 s against 1.34 s for
    the distance transform on a grid of 9.4 million cells at radius 2 sqrt 2.  A large one
    takes the distance transform (a dilation by a square of 2 radius + 1 cells took gigabytes
    for a 500 m margin).  Both compare the same distances with the same radius.
    """
    if radius <= DILATED_MAX_RADIUS:
        reach = int(math.floor(radius))
        dy, dx = np.mgrid[-reach:reach + 1, -reach:reach + 1]
        return ndimage.binary_dilation(cells, np.sqrt(dx * dx + dy * dy) <= radius)
    return ndimage.distance_transform_edt(~cells) <= radius

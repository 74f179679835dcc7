"""
Synthetic lakes from fixed seeds: irregular shorelines, islands, inlets and channels.

Everything is vectorised over the grid; the same seed always gives the same lake.
"""

from lake_coverage.maps import FREE, LakeMap, OCCUPIED
import numpy as np
from scipy import ndimage


def walled_lake(width, height, rocks=()):
    """
    Return a ``width`` x ``height`` m lake of 1 m cells inside a wall one cell thick.

    :param rocks: (x, y) cells of the lake, counted from its lower left water cell, that are
        land.
    """
    occupancy = np.full((height + 2, width + 2), OCCUPIED, dtype=np.int8)
    occupancy[1:-1, 1:-1] = FREE
    for x, y in rocks:
        occupancy[y + 1, x + 1] = OCCUPIED
    return LakeMap(occupancy, 1.0)


def _shoreline_radius(angles, generator, roughness, harmonics):
    """Radius factor (around 1) of a star-shaped shoreline at each angle, random harmonics."""
    radius = np.ones_like(angles)
    for order in range(2, harmonics + 2):
        amplitude = roughness * generator.uniform(0.3, 1.0) / order ** 0.9
        radius += amplitude * np.cos(order * angles + generator.uniform(0, 2 * np.pi))
    return radius


def generate_lake(width, height, seed, islands=6, inlets=1, roughness=0.35, harmonics=12,
                  resolution=1.0):
    """
    Return a LakeMap of a lake with a ragged shore, ``islands`` islands and ``inlets`` inlets.

    :param width, height: grid size in cells.
    :param seed: seed of the random generator; the lake is a pure function of the arguments.
    :param roughness: amplitude of the shoreline's wiggles, relative to the lake's radius.
    :param resolution: metres per cell of the returned map.
    """
    generator = np.random.default_rng(seed)
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    centre_x, centre_y = (width - 1) / 2.0, (height - 1) / 2.0
    semi_x, semi_y = 0.40 * width, 0.40 * height
    normalised_x, normalised_y = (xs - centre_x) / semi_x, (ys - centre_y) / semi_y
    distance = np.hypot(normalised_x, normalised_y)
    angles = np.arctan2(normalised_y, normalised_x)
    water = distance < _shoreline_radius(angles, generator, roughness, harmonics)

    for _ in range(inlets):
        # An inlet: a winding arm from inside the lake out towards the map edge.
        angle = generator.uniform(0, 2 * np.pi)
        steps = np.linspace(0.3, 1.2, 200)
        wobble = 0.25 * np.sin(steps * generator.uniform(4, 8) + generator.uniform(0, 6))
        arm_x = centre_x + steps * semi_x * np.cos(angle + wobble)
        arm_y = centre_y + steps * semi_y * np.sin(angle + wobble)
        half_width = generator.uniform(0.012, 0.025) * min(width, height) + 1.0
        for x, y in zip(arm_x, arm_y):
            water |= np.hypot(xs - x, ys - y) < half_width

    placed = 0
    for _ in range(islands * 20):
        if placed == islands:
            break
        x = generator.uniform(0.15, 0.85) * width
        y = generator.uniform(0.15, 0.85) * height
        radius = generator.uniform(0.02, 0.07) * min(width, height) + 1.0
        island_angles = np.arctan2(ys - y, xs - x)
        island = np.hypot(xs - x, ys - y) < radius * _shoreline_radius(
            island_angles, generator, 0.3, 5)
        # Keep islands inside the lake with open water around them.
        if water[island].all():
            water &= ~island
            placed += 1

    occupancy = np.where(water, FREE, OCCUPIED).astype(np.int8)
    return LakeMap(occupancy, resolution, (0.0, 0.0, 0.0))


#: The packaged demo lake, ``config/maps/demo_lake.yaml``, is this call, saved with save_map.
DEMO_LAKE = {'width': 320, 'height': 220, 'seed': 7, 'islands': 7, 'inlets': 2,
             'resolution': 2.0}


def _value_noise(shape, scale, generator):
    """Smooth random field in [-1, 1] varying over about ``scale`` cells (bilinear upsampling)."""
    height, width = shape
    coarse = generator.uniform(-1.0, 1.0, (height // scale + 2, width // scale + 2))
    ys = np.arange(height) / scale
    xs = np.arange(width) / scale
    return ndimage.map_coordinates(coarse, np.meshgrid(ys, xs, indexing='ij'), order=1)


def _polyline_mask(shape, points):
    """Bool [y, x] grid of the 4-connected cells along a polyline of (x, y) points."""
    height, width = shape
    mask = np.zeros(shape, dtype=bool)
    for (x0, y0), (x1, y1) in zip(points[:-1], points[1:]):
        count = int(2 * (abs(x1 - x0) + abs(y1 - y0))) + 2
        xs = np.rint(np.linspace(x0, x1, count)).astype(np.int64)
        ys = np.rint(np.linspace(y0, y1, count)).astype(np.int64)
        # Keep the line 4-connected: after each x move, stay in the old row for one cell.
        xs = np.repeat(xs, 2)[1:]
        ys = np.repeat(ys, 2)[:-1]
        inside = (xs >= 0) & (xs < width) & (ys >= 0) & (ys < height)
        mask[ys[inside], xs[inside]] = True
    return mask


def _wandering_line(generator, start, angle, length, steps, wander):
    """Points of a random walk from ``start`` heading ``angle``, about ``length`` cells long."""
    headings = angle + np.cumsum(generator.normal(0.0, wander, steps))
    step = length / steps
    xs = start[0] + np.concatenate([[0.0], np.cumsum(step * np.cos(headings))])
    ys = start[1] + np.concatenate([[0.0], np.cumsum(step * np.sin(headings))])
    return list(zip(xs.tolist(), ys.tolist()))


def generate_rough_lake(width, height, seed, islands=5, rocks=0, arms=0, channels=0,
                        roughness=0.3, ragged=0.5, resolution=1.0):
    """
    Return a LakeMap of a lake shaped like real ones: rough at several scales, with islands.

    Everything that touches every cell is vectorised, so a 2000 x 2000 lake takes seconds.

    :param width, height: grid size in cells; an elongated grid gives a long thin lake.
    :param seed: seed of the random generator; the lake is a pure function of the arguments.
    :param islands: islands of 2..7 % of the lake's size, each with open water around it
        (placed where open water allows, so a small lake may get fewer).
    :param rocks: islands of one to a few cells (likewise).
    :param arms: dendritic reservoir arms: branching, tapering inlets running inland.
    :param channels: channels 1, 1, 2 and 3 cells wide in turn; the first and third join a
        side basin to the lake, the second and fourth end blind inland.
    :param roughness: amplitude of the large-scale shoreline wiggles, relative to the radius.
    :param ragged: amplitude of the small-scale (4 to 32 cell) shoreline noise.
    :param resolution: metres per cell of the returned map.
    """
    generator = np.random.default_rng(seed)
    shape = (height, width)
    ys, xs = np.mgrid[0:height, 0:width].astype(np.float64)
    centre_x, centre_y = (width - 1) / 2.0, (height - 1) / 2.0
    semi_x, semi_y = 0.36 * width, 0.36 * height
    distance = np.hypot((xs - centre_x) / semi_x, (ys - centre_y) / semi_y)
    angles = np.arctan2((ys - centre_y) / semi_y, (xs - centre_x) / semi_x)
    # The radius is computed at 4096 angles and interpolated: the same shore, far faster.
    sample_angles = np.linspace(-np.pi, np.pi, 4097)
    radius = np.interp(angles, sample_angles,
                       _shoreline_radius(sample_angles, generator, roughness, 12))
    size = min(width, height)
    noise = np.zeros(shape)
    for scale, weight in ((32, 0.5), (12, 0.3), (4, 0.2)):
        if scale < size:
            noise += weight * _value_noise(shape, scale, generator)
    # Shore noise is measured in cells, so small lakes are as ragged as big ones.
    water = distance + ragged * 6.0 * noise / (0.36 * size) < radius
    water[[0, -1], :] = False
    water[:, [0, -1]] = False

    lake_cells = np.argwhere(water)
    for _ in range(arms):
        # A reservoir arm: a wandering valley from the shore outward, branching twice.
        y, x = lake_cells[generator.integers(len(lake_cells))]
        angle = np.arctan2(y - centre_y, x - centre_x)
        trunk = _wandering_line(generator, (x, y), angle, 0.35 * size, 24, 0.15)
        centre_lines = [(trunk, 0.03 * size + 1.5)]
        for branch in range(2):
            base = trunk[generator.integers(8, 20)]
            turn = generator.choice([-1.0, 1.0]) * generator.uniform(0.5, 1.1)
            centre_lines.append((_wandering_line(generator, base, angle + turn, 0.15 * size,
                                                 12, 0.2), 0.015 * size + 1.0))
        for points, half_width in centre_lines:
            near = ndimage.distance_transform_edt(~_polyline_mask(shape, points))
            water |= near < half_width

    for channel in range(channels):
        # Widths 1, 1, 2, 3 in turn; the first and third join a basin, the others end blind.
        channel_width = (1, 1, 2, 3)[channel % 4]
        y, x = lake_cells[generator.integers(len(lake_cells))]
        angle = np.arctan2(y - centre_y, x - centre_x) + generator.uniform(-0.3, 0.3)
        line = _wandering_line(generator, (x, y), angle, 0.45 * size, 16, 0.1)
        cut = ndimage.binary_dilation(_polyline_mask(shape, line),
                                      np.ones((channel_width, channel_width), dtype=bool))
        water |= cut
        if channel % 4 in (0, 2):
            end_x, end_y = line[-1]
            basin = np.hypot(xs - end_x, ys - end_y) < 0.06 * size + 2.0
            water |= basin

    placed_islands = _place_islands(water, generator, islands, (0.02, 0.07), size)
    placed_rocks = _place_islands(water, generator, rocks, (0.0, 0.004), size)
    water &= ~(placed_islands | placed_rocks)
    water[[0, -1], :] = False
    water[:, [0, -1]] = False
    occupancy = np.where(water, FREE, OCCUPIED).astype(np.int8)
    return LakeMap(occupancy, resolution, (0.0, 0.0, 0.0))


def _place_islands(water, generator, count, radius_range, size):
    """Return a bool grid of ``count`` islands placed on open water, each ringed by water."""
    height, width = water.shape
    islands = np.zeros_like(water)
    # Open water: at least the largest island radius plus a margin from any shore.
    clearance = ndimage.distance_transform_edt(water)
    placed = 0
    for _ in range(count * 30):
        if placed == count:
            break
        radius = generator.uniform(*radius_range) * size + 1.0
        x = int(generator.integers(width))
        y = int(generator.integers(height))
        if clearance[y, x] < radius * 1.4 + 3 or islands[y, x]:
            continue
        low_x, high_x = max(0, int(x - 2 * radius)), min(width, int(x + 2 * radius) + 1)
        low_y, high_y = max(0, int(y - 2 * radius)), min(height, int(y + 2 * radius) + 1)
        window_y, window_x = np.mgrid[low_y:high_y, low_x:high_x]
        around = np.arctan2(window_y - y, window_x - x)
        shape = np.hypot(window_x - x, window_y - y) < radius * _shoreline_radius(
            around, generator, 0.3, 5)
        window = islands[low_y:high_y, low_x:high_x]
        if (window & ndimage.binary_dilation(shape, iterations=2)).any():
            continue
        window |= shape
        placed += 1
    return islands

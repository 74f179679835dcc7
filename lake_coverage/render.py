"""Paper-style route figures (the seed paper's Figures 4-7) as PNG files."""

from lake_coverage.boat_model import pivot_pieces
from lake_coverage.geometry import cell_centres, map_to_grid
from lake_coverage.route import merge_consecutive_duplicates
import matplotlib

matplotlib.use('Agg')

from matplotlib.colors import ListedColormap  # noqa: E402, I100
from matplotlib.patches import Patch  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Category index -> colour: land, unknown, water not visited, visited once, twice, 3+ times.
CATEGORY_COLOURS = ('#000000', '#7f7f7f', '#ffffff', '#c8c8c8', '#3d7bd9', '#d93d3d')
CATEGORY_LABELS = ('obstacle / land', 'unknown', 'water not visited', 'visited once',
                   'visited twice', 'visited 3+ times')


def visit_counts(cells, shape):
    """Return int array [y, x]: how often the route (duplicates merged) enters each cell."""
    route = merge_consecutive_duplicates(cells)
    counts = np.zeros(shape, dtype=np.int64)
    np.add.at(counts, (route[:, 1], route[:, 0]), 1)
    return counts


def cell_categories(occupancy, counts):
    """Map each cell to its colour category (an index into CATEGORY_COLOURS)."""
    categories = np.where(occupancy < 0, 1, 0)
    water = occupancy == 0
    categories[water] = 2 + np.minimum(counts[water], 3)
    return categories


def sailed_in_cells(poses, lake_map):
    """
    Return the sailed path and its pivots in the cell units ``draw_route`` plots.

    :param poses: (N, 3) the sailed path in the map frame (``SailedPath.poses``).
    :param lake_map: the grid the route's cells are on; cell (x, y)'s centre is at (x, y).
    :returns: (points (N, 2), pivots (K, 2)): the path's points, and where it turns on the spot.
    """
    poses = np.asarray(poses, dtype=np.float64).reshape(-1, 3)
    points = map_to_grid(poses[:, :2], lake_map.origin) / lake_map.resolution - 0.5
    return points, points[pivot_pieces(poses)]


def draw_route(lake_map, cells, path, title, counts=None, sailed=None):
    """
    Write a PNG of ``lake_map`` with the route ``cells`` drawn over it.

    Cells are coloured by visit count: the route's own, or ``counts`` (int [y, x]) when given,
    for example what the simulated boat reported.  ``sailed``, the sailed path's poses in the
    map frame, is drawn over the route with its pivots marked.
    """
    if counts is None:
        counts = visit_counts(cells, lake_map.occupancy.shape)
    categories = cell_categories(lake_map.occupancy, counts)
    height, width = categories.shape
    scale = 8.0 / max(width, height)
    figure, axes = plt.subplots(figsize=(max(4.0, width * scale) + 2.6,
                                         max(3.0, height * scale) + 1.2), dpi=120)
    axes.imshow(categories, origin='lower', cmap=ListedColormap(CATEGORY_COLOURS),
                vmin=-0.5, vmax=len(CATEGORY_COLOURS) - 0.5, interpolation='nearest',
                extent=(-0.5, width - 0.5, -0.5, height - 0.5))
    if max(width, height) <= 60:
        axes.set_xticks(np.arange(-0.5, width, 1), minor=True)
        axes.set_yticks(np.arange(-0.5, height, 1), minor=True)
        axes.grid(which='minor', color='#9a9a9a', linewidth=0.4)
        axes.tick_params(which='minor', length=0)
    route = merge_consecutive_duplicates(cells)
    if len(route):
        small = max(width, height) <= 60
        axes.plot(route[:, 0], route[:, 1], color='#e08000', linewidth=1.6 if small else 0.3,
                  alpha=1.0 if small else 0.5, label='route')
        axes.plot(*route[0], marker='o', color='#10a010', markersize=9, linestyle='none',
                  label='start')
        axes.plot(*route[-1], marker='X', color='#a01090', markersize=9, linestyle='none',
                  label='end')
    if sailed is not None and len(sailed):
        points, pivots = sailed_in_cells(sailed, lake_map)
        small = max(width, height) <= 60
        axes.plot(points[:, 0], points[:, 1], color='#1b3a8a', linewidth=1.0 if small else 0.3,
                  label='sailed path')
        if len(pivots):
            axes.plot(pivots[:, 0], pivots[:, 1], marker='o', markerfacecolor='none',
                      markeredgecolor='#c01010', markersize=6 if small else 2,
                      linestyle='none', label=f'pivots ({len(pivots)})')
    present = set(np.unique(categories).tolist())
    handles = [Patch(facecolor=colour, edgecolor='#555555', label=label)
               for index, (colour, label) in enumerate(zip(CATEGORY_COLOURS, CATEGORY_LABELS))
               if index in present]
    line_handles, _ = axes.get_legend_handles_labels()
    axes.legend(handles=line_handles + handles, loc='upper left', bbox_to_anchor=(1.01, 1.0),
                fontsize=8, frameon=False)
    _finish(figure, axes, title, path)


def _finish(figure, axes, title, path):
    """Label the axes in cells, title the figure, write it to ``path`` and free it."""
    axes.set_xlabel('x (cells)')
    axes.set_ylabel('y (cells)')
    axes.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def route_title(route):
    """Return a figure title that states the route's planner and measured figures."""
    metrics = route.metrics
    return (f'{route.planner} ({route.connectivity}-connected) - coverage '
            f'{metrics.coverage:.1%}, repetition {metrics.repetition_rate:.1%}\n'
            f'length {metrics.path_length_m:.1f} m, {metrics.turns} turns, '
            f'{metrics.revisits} revisits / {metrics.distinct_cells} cells')


def draw_cells(lake_map, cell_grid, cells, path, title):
    """
    Write a PNG of a cell decomposition with the route ``cells`` drawn over it.

    Each cell of ``cell_grid`` (int [y, x], -1 outside any cell) gets its own colour; land is
    black and water outside every cell (unreachable) white.
    """
    height, width = cell_grid.shape
    palette = plt.get_cmap('tab20').colors
    image = np.zeros((height, width, 3))
    inside = cell_grid >= 0
    colours = np.array(palette)[cell_grid[inside] % len(palette)]
    image[inside] = colours
    image[~inside & (lake_map.occupancy == 0)] = (1.0, 1.0, 1.0)
    scale = 8.0 / max(width, height)
    figure, axes = plt.subplots(figsize=(max(4.0, width * scale) + 0.6,
                                         max(3.0, height * scale) + 1.0), dpi=120)
    axes.imshow(image, origin='lower', interpolation='nearest',
                extent=(-0.5, width - 0.5, -0.5, height - 0.5))
    route = merge_consecutive_duplicates(cells)
    if len(route):
        axes.plot(route[:, 0], route[:, 1], color='#202020', linewidth=0.6)
        axes.plot(*route[0], marker='o', color='#10a010', markersize=8, linestyle='none')
        axes.plot(*route[-1], marker='X', color='#a01090', markersize=8, linestyle='none')
    _finish(figure, axes, title, path)


def draw_sailed_path(lake_map, sailed, path, title, close_up):
    """
    Write a PNG of the sailed path over the map, beside a close-up of one part of it.

    :param lake_map: the LakeMap the path keeps clear of (drawn in map-frame metres).
    :param sailed: a ``sailing.SailedPath``.
    :param close_up: (x0, y0, x1, y1) in map-frame metres: the window of the right panel, where
        the tool's swath (the tool width across the path) is drawn too.
    """
    height, width = lake_map.occupancy.shape
    resolution = lake_map.resolution
    origin_x, origin_y, _ = lake_map.origin
    extent = (origin_x, origin_x + width * resolution, origin_y, origin_y + height * resolution)
    land = np.where(lake_map.water, 1.0, 0.0)
    figure, (whole, near) = plt.subplots(1, 2, figsize=(12.0, 5.4), dpi=120,
                                         gridspec_kw={'width_ratios': [1.45, 1.0]})
    poses = sailed.poses
    for axes in (whole, near):
        axes.imshow(land, origin='lower', cmap=ListedColormap(['#4a4a4a', '#eef4fb']),
                    vmin=0, vmax=1, interpolation='nearest', extent=extent)
        axes.set_aspect('equal')
    whole.plot(poses[:, 0], poses[:, 1], color='#d05a00', linewidth=0.4)
    x0, y0, x1, y1 = close_up
    whole.add_patch(plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, color='#1060c0',
                                  linewidth=1.2))
    whole.set_title(title, fontsize=9)
    tool = sailed.tool_width_m
    normals = np.column_stack([-np.sin(poses[:, 2]), np.cos(poses[:, 2])]) * tool / 2.0
    for side in (1.0, -1.0):
        edge = poses[:, :2] + side * normals
        near.plot(edge[:, 0], edge[:, 1], color='#6aa84f', linewidth=0.6)
    near.plot(poses[:, 0], poses[:, 1], color='#d05a00', linewidth=1.4, marker='.',
              markersize=3, label='sailed path (poses)')
    near.plot([], [], color='#6aa84f', linewidth=0.6, label='edges of the tool swath')
    near.set_xlim(x0, x1)
    near.set_ylim(y0, y1)
    near.legend(loc='upper left', fontsize=7, frameon=True)
    near.set_title('close-up', fontsize=9)
    for axes in (whole, near):
        axes.set_xlabel('x (m)')
        axes.set_ylabel('y (m)')
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)


def draw_geo_route(shoreline, path_lonlat, waypoints_lonlat, out, title):
    """
    Write a PNG of the route over the surveyed shoreline, in longitude and latitude.

    :param shoreline: shapely (Multi)Polygon of the open water in longitude and latitude, or
        None (then the route alone is drawn).
    :param path_lonlat: (N, 2) the sailed path; ``waypoints_lonlat``: (K, 2) the mission's.
    :param out: a path or a binary file object.
    """
    figure, axes = plt.subplots(figsize=(9.0, 6.5), dpi=120)
    axes.set_facecolor('#8a7f6a')
    if shoreline is not None:
        for polygon in getattr(shoreline, 'geoms', [shoreline]):
            axes.fill(*polygon.exterior.xy, color='#d7e8f7', zorder=1)
            for hole in polygon.interiors:
                axes.fill(*hole.xy, color='#8a7f6a', zorder=2)
                axes.plot(*hole.xy, color='#3c3c3c', linewidth=0.6, zorder=3)
            axes.plot(*polygon.exterior.xy, color='#3c3c3c', linewidth=0.6, zorder=3)
    axes.plot(path_lonlat[:, 0], path_lonlat[:, 1], color='#d05a00', linewidth=0.35, zorder=4,
              label=f'sailed path ({len(path_lonlat)} points)')
    axes.plot(waypoints_lonlat[:, 0], waypoints_lonlat[:, 1], linestyle='none', marker='.',
              markersize=1.5, color='#1060c0', zorder=5,
              label=f'mission waypoints ({len(waypoints_lonlat)})')
    axes.plot(*path_lonlat[0], marker='*', markersize=11, color='#ffd000',
              markeredgecolor='black', zorder=6, label='start (home)')
    # Degrees of longitude shrink with the cosine of the latitude: keep metres square.
    axes.set_aspect(1.0 / np.cos(np.radians(float(np.mean(path_lonlat[:, 1])))))
    axes.set_xlabel('longitude (degrees east)')
    axes.set_ylabel('latitude (degrees north)')
    axes.ticklabel_format(useOffset=False)
    axes.legend(loc='lower right', fontsize=7, frameon=True)
    axes.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(out, format='png')
    plt.close(figure)


#: The layers of a sail's picture: colour and legend label.
SAIL_LAYERS = (('#000000', 'land on the map'), ('#ffffff', 'water'),
               ('#d62728', 'obstacle found'), ('#f4b6b6', 'obstacle not seen'),
               ('#17becf', 'water found (land on the map)'))
#: Visit counts of a sail, drawn at the coverage cells' centres: once, twice, 3+ times.
SAIL_VISIT_COLOURS = ('#c8c8c8', '#3d7bd9', '#8b1a1a')


def draw_sail(lake_map, result, path, title):
    """
    Write a PNG of a sail (``replanning.SailResult``) over its map, in map-frame metres.

    It shows the map's land, the obstacles the boat found and those it never saw (land in the
    truth, water on the map), water found where the map had land, the visit counts at the
    coverage cells' centres, and the boat's track.  The map is drawn unturned (its yaw is
    ignored), which is how maps are made.
    """
    found, water_found = result.sensing.found()
    unseen = (~result.truth_map.water) & lake_map.water & ~found
    layers = np.where(lake_map.water, 1, 0)
    layers[found], layers[unseen], layers[water_found] = 2, 3, 4
    height, width = layers.shape
    resolution = lake_map.resolution
    origin_x, origin_y, _ = lake_map.origin
    extent = (origin_x, origin_x + width * resolution, origin_y, origin_y + height * resolution)
    scale = 8.0 / max(width, height)
    figure, axes = plt.subplots(figsize=(max(4.0, width * scale) + 3.0,
                                         max(3.0, height * scale) + 1.2), dpi=120)
    axes.imshow(layers, origin='lower', extent=extent, interpolation='nearest',
                cmap=ListedColormap([colour for colour, _ in SAIL_LAYERS]), vmin=-0.5,
                vmax=len(SAIL_LAYERS) - 0.5)
    counts = result.visit_counts
    grid_map = result.grid.lake_map
    colours = np.array([matplotlib.colors.to_rgba(c) for c in SAIL_VISIT_COLOURS])
    if abs(grid_map.origin[2] - lake_map.origin[2]) < 1e-12:
        # Coverage cells along the map's axes: an image of them, transparent where unvisited.
        image = np.zeros(counts.shape + (4,))
        visited = counts > 0
        image[visited] = colours[np.minimum(counts[visited], 3) - 1]
        cell = grid_map.resolution
        gx, gy = grid_map.origin[:2]
        axes.imshow(image, origin='lower', interpolation='nearest', zorder=2,
                    extent=(gx, gx + counts.shape[1] * cell, gy, gy + counts.shape[0] * cell))
    else:
        # A turned grid: a dot at each visited cell's centre.
        ys, xs = np.nonzero(counts)
        centres = cell_centres(np.column_stack([xs, ys]), grid_map)
        axes.scatter(centres[:, 0], centres[:, 1], s=2.0, marker='s', linewidths=0,
                     c=colours[np.minimum(counts[ys, xs], 3) - 1], zorder=2)
    track = result.track
    axes.plot(track[:, 0], track[:, 1], color='#e08000', linewidth=0.5, alpha=0.8, zorder=3,
              label='track')
    axes.plot(*track[0, :2], marker='o', color='#10a010', markersize=8, linestyle='none',
              zorder=4, label='start')
    axes.plot(*track[-1, :2], marker='X', color='#a01090', markersize=8, linestyle='none',
              zorder=4, label='end')
    present = set(np.unique(layers).tolist())
    handles = [Patch(facecolor=colour, edgecolor='#555555', label=label)
               for index, (colour, label) in enumerate(SAIL_LAYERS) if index in present]
    handles += [Patch(facecolor=colour, edgecolor='#555555', label=label) for colour, label in
                zip(SAIL_VISIT_COLOURS, ('visited once', 'visited twice', 'visited 3+ times'))]
    line_handles, _ = axes.get_legend_handles_labels()
    axes.legend(handles=line_handles + handles, loc='upper left', bbox_to_anchor=(1.01, 1.0),
                fontsize=8, frameon=False)
    axes.set_xlim(extent[0], extent[1])
    axes.set_ylim(extent[2], extent[3])
    axes.set_aspect('equal')
    axes.set_xlabel('x (m)')
    axes.set_ylabel('y (m)')
    axes.set_title(title, fontsize=9)
    figure.tight_layout()
    figure.savefig(path)
    plt.close(figure)

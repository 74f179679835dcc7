"""Paper-style route figures (the seed paper's Figures 4-7) as PNG files."""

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


def draw_route(lake_map, cells, path, title, counts=None):
    """
    Write a PNG of ``lake_map`` with the route ``cells`` drawn over it.

    Cells are coloured by visit count: the route's own, or ``counts`` (int [y, x]) when given,
    for example what the simulated boat reported.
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
